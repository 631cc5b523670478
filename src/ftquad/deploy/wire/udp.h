#pragma once
// A UDP socket on IPv4 with the few calls the robot protocol needs, and udp://HOST:PORT.
#include <netinet/in.h>

#include <cstdint>
#include <string>
#include <utility>
#include <vector>

namespace ftquad::deploy {

struct Endpoint {
  sockaddr_in addr{};
  bool operator==(const Endpoint& o) const {
    return addr.sin_addr.s_addr == o.addr.sin_addr.s_addr && addr.sin_port == o.addr.sin_port;
  }
  bool operator!=(const Endpoint& o) const { return !(*this == o); }
};

// HOST (name or dotted quad) and PORT -> endpoint; InputError when it does not resolve.
Endpoint resolve(const std::string& host, int port);
// "SCHEME://HOST:PORT" -> host and port, `default_port` where the port is left out (0: the
// port is required); InputError naming what is wrong. `scheme` includes "://".
std::pair<std::string, int> parse_host_port(const std::string& url, const std::string& scheme, int default_port = 0);
// "udp://HOST:PORT" -> endpoint; InputError naming what is wrong.
Endpoint parse_udp_url(const std::string& url);

class UdpSocket {
 public:
  // Binds host:port (port 0: any free port); InputError when the port is in use.
  UdpSocket(const std::string& host, int port);
  ~UdpSocket();
  UdpSocket(const UdpSocket&) = delete;
  UdpSocket& operator=(const UdpSocket&) = delete;

  int port() const;
  void send_to(const Endpoint& to, const std::vector<uint8_t>& bytes) const;
  // Waits up to timeout_s (0: just looks) for one datagram. Returns its full size (which
  // may exceed `capacity`: the rest is cut off), or -1 when none came.
  long receive(uint8_t* buffer, size_t capacity, double timeout_s, Endpoint* from = nullptr) const;

 private:
  int fd_ = -1;
};

}  // namespace ftquad::deploy
