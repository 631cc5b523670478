#include "ftquad/deploy/wire/udp.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <poll.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cmath>
#include <cstring>

#include "ftquad/common/error.h"

namespace ftquad::deploy {

Endpoint resolve(const std::string& host, int port) {
  if (port < 0 || port > 65535) throw InputError("port " + std::to_string(port) + " is outside 0..65535");
  addrinfo hints{};
  hints.ai_family = AF_INET;
  hints.ai_socktype = SOCK_DGRAM;
  addrinfo* found = nullptr;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &found) != 0 || !found)
    throw InputError("cannot resolve host '" + host + "' (IPv4)");
  Endpoint e;
  std::memcpy(&e.addr, found->ai_addr, sizeof(sockaddr_in));
  freeaddrinfo(found);
  e.addr.sin_port = htons(static_cast<uint16_t>(port));
  return e;
}

std::pair<std::string, int> parse_host_port(const std::string& url, const std::string& scheme, int default_port) {
  const std::string form = scheme + (default_port ? "HOST[:PORT]" : "HOST:PORT");
  if (url.rfind(scheme, 0) != 0) throw InputError("robot address '" + url + "' is not " + form);
  const std::string rest = url.substr(scheme.size());
  const auto colon = rest.rfind(':');
  if (colon == std::string::npos && !default_port) throw InputError("robot address '" + url + "' is not " + form);
  const std::string host = rest.substr(0, colon);
  if (host.empty()) throw InputError("robot address '" + url + "' names no host: " + form);
  if (colon == std::string::npos) return {host, default_port};
  const std::string port = rest.substr(colon + 1);
  if (port.empty() || port.find_first_not_of("0123456789") != std::string::npos || port.size() > 5)
    throw InputError("robot address '" + url + "': the port must be a number");
  const int p = std::stoi(port);
  if (p < 1 || p > 65535) throw InputError("robot address '" + url + "': port outside 1..65535");
  return {host, p};
}

Endpoint parse_udp_url(const std::string& url) {
  const auto [host, port] = parse_host_port(url, "udp://");
  return resolve(host, port);
}

UdpSocket::UdpSocket(const std::string& host, int port) {
  const Endpoint local = resolve(host, port);
  fd_ = socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (fd_ < 0) throw InputError(std::string("cannot open a UDP socket: ") + std::strerror(errno));
  if (bind(fd_, reinterpret_cast<const sockaddr*>(&local.addr), sizeof(local.addr)) != 0) {
    const int err = errno;
    close(fd_);
    fd_ = -1;
    if (err == EADDRINUSE) throw InputError("UDP port " + std::to_string(port) + " on " + host + " is in use");
    throw InputError("cannot bind UDP " + host + ":" + std::to_string(port) + ": " + std::strerror(err));
  }
}

UdpSocket::~UdpSocket() {
  if (fd_ >= 0) close(fd_);
}

int UdpSocket::port() const {
  sockaddr_in a{};
  socklen_t len = sizeof(a);
  getsockname(fd_, reinterpret_cast<sockaddr*>(&a), &len);
  return ntohs(a.sin_port);
}

void UdpSocket::send_to(const Endpoint& to, const std::vector<uint8_t>& bytes) const {
  // A lost datagram is what UDP allows; the receiver's staleness rules handle it.
  sendto(fd_, bytes.data(), bytes.size(), MSG_DONTWAIT, reinterpret_cast<const sockaddr*>(&to.addr), sizeof(to.addr));
}

long UdpSocket::receive(uint8_t* buffer, size_t capacity, double timeout_s, Endpoint* from) const {
  pollfd p{fd_, POLLIN, 0};
  if (poll(&p, 1, static_cast<int>(std::ceil(timeout_s * 1000))) <= 0) return -1;
  sockaddr_in src{};
  socklen_t len = sizeof(src);
  const ssize_t n = recvfrom(fd_, buffer, capacity, MSG_TRUNC | MSG_DONTWAIT, reinterpret_cast<sockaddr*>(&src), &len);
  if (n < 0) return -1;
  if (from) from->addr = src;
  return static_cast<long>(n);
}

}  // namespace ftquad::deploy
