#include "ftquad/rl/parallel/data_parallel.h"

#include <torch/csrc/distributed/c10d/PrefixStore.hpp>
#include <torch/csrc/distributed/c10d/ProcessGroupGloo.hpp>
#include <torch/csrc/distributed/c10d/TCPStore.hpp>

#include <cerrno>
#include <climits>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include "ftquad/common/error.h"
#include "ftquad/common/io.h"

namespace ftquad::rl {
namespace {

int int_variable(const char* name, int fallback, bool required) {
  const char* v = std::getenv(name);
  if (!v || !*v) {
    if (required)
      throw InputError(std::string(name) + " is not set: a rank of a data-parallel job (WORLD_SIZE > 1) needs RANK, " +
                       "MASTER_ADDR and MASTER_PORT too");
    return fallback;
  }
  char* end = nullptr;
  errno = 0;
  const long x = std::strtol(v, &end, 10);
  if (*end || errno || x < 0 || x > INT_MAX)
    throw InputError(std::string(name) + " must be a non-negative integer, got '" + v + "'");
  return static_cast<int>(x);
}

// c10's messages carry a C++ backtrace after their first line.
std::string reason(const std::exception& e) {
  const auto* c10 = dynamic_cast<const c10::Error*>(&e);
  std::string s = c10 ? c10->what_without_backtrace() : e.what();
  return s.substr(0, s.find('\n'));
}

std::vector<uint8_t> bytes(const std::string& s) { return {s.begin(), s.end()}; }
std::string text(const std::vector<uint8_t>& b) { return {b.begin(), b.end()}; }

// "'<line of b>' against rank 0's '<line of a>'" for the first line where they differ.
std::string first_difference(const std::string& a, const std::string& b) {
  std::istringstream sa(a), sb(b);
  std::string la, lb;
  for (;;) {
    const bool ga = static_cast<bool>(std::getline(sa, la)), gb = static_cast<bool>(std::getline(sb, lb));
    if (!ga && !gb) return "";
    if (!ga || !gb || la != lb) return "'" + (gb ? lb : "(end)") + "' against rank 0's '" + (ga ? la : "(end)") + "'";
  }
}

// FNV-1a, 64 bits.
uint64_t fnv1a(const char* data, size_t size, uint64_t h = 1469598103934665603ull) {
  for (size_t k = 0; k < size; ++k) h = (h ^ static_cast<uint8_t>(data[k])) * 1099511628211ull;
  return h;
}

// Of the running executable: ranks built from different sources are refused.
std::string executable_fingerprint() {
  const std::string exe = read_file("/proc/self/exe");
  const uint64_t h = fnv1a(exe.data(), exe.size());
  char buf[17];
  std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
  return buf;
}

std::shared_ptr<::gloo::transport::Device> gloo_device(const WorldSpec& w) {
  if (const char* name = std::getenv("GLOO_SOCKET_IFNAME"); name && *name)
    return c10d::ProcessGroupGloo::createDeviceForInterface(name);
  if (w.master_addr == "127.0.0.1" || w.master_addr == "localhost")
    return c10d::ProcessGroupGloo::createDeviceForHostname("127.0.0.1");
  return c10d::ProcessGroupGloo::createDefaultDevice();
}

}  // namespace

WorldSpec WorldSpec::from_environment(double timeout_s) {
  WorldSpec w;
  if (!(timeout_s > 0))
    throw InputError("the data-parallel timeout must be positive, got " + std::to_string(timeout_s));
  w.timeout = std::chrono::milliseconds(static_cast<int64_t>(timeout_s * 1000));
  w.world_size = int_variable("WORLD_SIZE", 1, false);
  if (w.world_size < 1) throw InputError("WORLD_SIZE must be at least 1");
  if (w.world_size == 1) return w;
  w.rank = int_variable("RANK", 0, true);
  if (w.rank >= w.world_size)
    throw InputError("RANK " + std::to_string(w.rank) + " must be below WORLD_SIZE " + std::to_string(w.world_size));
  w.local_rank = int_variable("LOCAL_RANK", w.rank, false);
  const char* addr = std::getenv("MASTER_ADDR");
  if (!addr || !*addr) throw InputError("MASTER_ADDR is not set: the address of rank 0, which hosts the store");
  w.master_addr = addr;
  w.master_port = int_variable("MASTER_PORT", 0, true);
  if (w.master_port < 1 || w.master_port > 65535) throw InputError("MASTER_PORT must be a port (1-65535)");
  const char* agent = std::getenv("TORCHELASTIC_USE_AGENT_STORE");
  w.agent_store = agent && std::string(agent) == "True";
  w.restart = int_variable("TORCHELASTIC_RESTART_COUNT", 0, false);
  return w;
}

struct DataParallel::Group {
  c10::intrusive_ptr<c10d::Store> store;  // ftquad's keys
  c10::intrusive_ptr<c10d::ProcessGroupGloo> pg;
  std::string me;  // "rank R"
};

DataParallel::DataParallel(const WorldSpec& w) : world_(w) {
  if (w.world_size == 1) return;
  group_ = std::make_unique<Group>();
  group_->me = "rank " + std::to_string(w.rank);
  const std::string where = w.master_addr + ":" + std::to_string(w.master_port);
  const std::string within = " within " + std::to_string(w.timeout.count() / 1000) + " s";
  c10d::TCPStoreOptions o;
  o.port = static_cast<uint16_t>(w.master_port);
  o.isServer = w.rank == 0 && !w.agent_store;
  o.numWorkers = w.world_size;
  o.waitWorkers = false;  // the process group's rendezvous waits for every rank
  o.timeout = w.timeout;
  c10::intrusive_ptr<c10d::Store> tcp;
  try {
    tcp = c10::make_intrusive<c10d::TCPStore>(w.master_addr, o);
  } catch (const std::exception& e) {
    throw PeerError(group_->me +
                    (o.isServer ? ": cannot host the store at " + where
                                : ": cannot reach the store at " + where + within +
                                      " (is rank 0 running? see MASTER_ADDR and MASTER_PORT)") +
                    ": " + reason(e));
  }
  // torchrun's agent store outlives restarts: its workers' keys carry the attempt.
  const std::string prefix = w.agent_store ? "/worker/attempt_" + std::to_string(w.restart) + "/" : "";
  group_->store = c10::make_intrusive<c10d::PrefixStore>(prefix + "ftquad", tcp);
  auto options = c10d::ProcessGroupGloo::Options::create(w.timeout);
  options->devices.push_back(gloo_device(w));
  try {
    group_->pg = c10::make_intrusive<c10d::ProcessGroupGloo>(
        c10::make_intrusive<c10d::PrefixStore>(prefix + "gloo", tcp), w.rank, w.world_size, options);
  } catch (const std::exception& e) {
    throw PeerError(group_->me + ": not every one of the " + std::to_string(w.world_size) + " ranks joined at " +
                    where + within + ": " + reason(e));
  }
  require_same("binary", executable_fingerprint());
}

DataParallel::~DataParallel() = default;

void DataParallel::collective(const char* what, std::vector<torch::Tensor>& tensors, bool broadcast) const {
  const auto start = std::chrono::steady_clock::now();
  try {
    (broadcast ? group_->pg->broadcast(tensors) : group_->pg->allreduce(tensors))->wait();
    collective_s_ += std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  } catch (const std::exception& e) {
    const std::string gloo = reason(e);
    std::string cause;
    try {  // a rank that failed by itself said why
      if (group_->store->check({"failed"})) cause = "stopping because " + text(group_->store->get("failed"));
    } catch (const std::exception&) {  // the store's host is gone too
    }
    if (cause.empty())
      cause = gloo.find("Timed out") != std::string::npos
                  ? "no answer from another rank within " + std::to_string(world_.timeout.count() / 1000) +
                        " s (a rank hung or was stopped): " + gloo
                  : "another rank died or closed its connection: " + gloo;
    throw PeerError(group_->me + ": " + what + " failed, " + cause);
  }
}

void DataParallel::sum(std::vector<double>& values) const {
  if (!group_ || values.empty()) return;
  std::vector<torch::Tensor> t{torch::tensor(values, torch::kFloat64)};
  collective("the sum over ranks", t, false);
  const auto a = t[0].accessor<double, 1>();
  for (size_t k = 0; k < values.size(); ++k) values[k] = a[static_cast<int64_t>(k)];
}

bool DataParallel::any(bool flag) const {
  std::vector<double> v{flag ? 1.0 : 0.0};
  sum(v);
  return v[0] > 0;
}

void DataParallel::average_gradients(const std::vector<torch::Tensor>& params, std::vector<double>& scalars) const {
  if (!group_) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  for (const auto& p : params)
    if (p.grad().defined()) parts.push_back(p.grad().flatten());
  parts.push_back(torch::tensor(std::vector<float>(scalars.begin(), scalars.end()), torch::kFloat32));
  std::vector<torch::Tensor> bucket{torch::cat(parts)};
  collective("the gradient allreduce", bucket, false);
  bucket[0].div_(world_.world_size);
  int64_t offset = 0;
  for (const auto& p : params) {
    if (!p.grad().defined()) continue;
    const int64_t n = p.grad().numel();
    p.grad().copy_(bucket[0].narrow(0, offset, n).view_as(p.grad()));
    offset += n;
  }
  for (size_t k = 0; k < scalars.size(); ++k) scalars[k] = bucket[0][offset + static_cast<int64_t>(k)].item<double>();
}

Moments DataParallel::moments(const torch::Tensor& x) const {
  if (!group_) return {x.mean(0), x.var(0, false), static_cast<double>(x.size(0))};
  const auto x64 = x.to(torch::kFloat64);
  std::vector<torch::Tensor> t{
      torch::cat({x64.sum(0), x64.square().sum(0), torch::full({1}, static_cast<double>(x.size(0)), torch::kFloat64)})};
  collective("the moments' allreduce", t, false);
  const int64_t dim = x.size(1);
  const double count = t[0][2 * dim].item<double>();
  const auto mean = t[0].narrow(0, 0, dim) / count;
  const auto var = (t[0].narrow(0, dim, dim) / count - mean.square()).clamp_min(0);
  return {mean.to(x.scalar_type()), var.to(x.scalar_type()), count};
}

std::pair<torch::Tensor, torch::Tensor> DataParallel::mean_and_std(const torch::Tensor& x) const {
  if (!group_) return {x.mean(), x.std()};
  const Moments m = moments(x.reshape({-1, 1}));
  return {m.mean.squeeze(), (m.var * (m.count / (m.count - 1))).sqrt().squeeze()};
}

void DataParallel::require_identical(const std::vector<torch::Tensor>& tensors, const std::string& what) const {
  if (!group_) return;
  uint64_t h = 1469598103934665603ull;
  for (const auto& t : tensors) {
    const auto c = t.detach().contiguous();
    h = fnv1a(static_cast<const char*>(c.data_ptr()), c.nbytes(), h);
  }
  std::vector<double> hashes(world_size(), 0.0);  // 32 bits each: exact in a double sum
  hashes[rank()] = static_cast<double>(h >> 32);
  sum(hashes);
  for (int r = 1; r < world_size(); ++r)
    if (hashes[r] != hashes[0])
      throw std::logic_error(group_->me + ": rank " + std::to_string(r) + "'s " + what + " differ from rank 0's");
}

void DataParallel::broadcast(const std::vector<torch::Tensor>& tensors) const {
  if (!group_ || tensors.empty()) return;
  torch::NoGradGuard no_grad;
  std::vector<torch::Tensor> parts;
  for (const auto& t : tensors) parts.push_back(t.flatten().to(torch::kFloat64));  // float32 round-trips exactly
  std::vector<torch::Tensor> bucket{torch::cat(parts)};
  collective("the broadcast from rank 0", bucket, true);
  int64_t offset = 0;
  for (const auto& t : tensors) {
    t.copy_(bucket[0].narrow(0, offset, t.numel()).view(t.sizes()));
    offset += t.numel();
  }
}

std::string DataParallel::share(const std::string& key, const std::string& value) const {
  if (!group_) return value;
  try {
    if (leader()) {
      group_->store->set("share/" + key, bytes(value));
      return value;
    }
    return text(group_->store->get("share/" + key));
  } catch (const std::exception& e) {
    throw PeerError(group_->me + ": could not get '" + key + "' from rank 0 through the store: " + reason(e));
  }
}

void DataParallel::require_same(const std::string& what, const std::string& value) const {
  if (!group_) return;
  std::string mismatch;
  try {
    group_->store->set("same/" + what + "/" + std::to_string(rank()), bytes(value));
    if (leader()) {
      for (int r = 1; r < world_size() && mismatch.empty(); ++r) {
        const std::string other = text(group_->store->get("same/" + what + "/" + std::to_string(r)));
        if (other != value)
          mismatch =
              "rank " + std::to_string(r) + "'s " + what + " differs from rank 0's: " + first_difference(value, other);
      }
    } else {
      const std::string first = text(group_->store->get("same/" + what + "/0"));
      if (first != value)
        mismatch = group_->me + "'s " + what + " differs from rank 0's: " + first_difference(first, value);
    }
  } catch (const std::exception& e) {
    throw PeerError(group_->me + ": could not compare its " + what + " with rank 0's: " + reason(e));
  }
  if (!mismatch.empty()) throw InputError(mismatch + " (every rank must run the same binary with the same config)");
}

void DataParallel::report_failure(const std::string& message) const noexcept {
  if (!group_) return;
  try {
    group_->store->set("failed", bytes(group_->me + " failed: " + message));
  } catch (...) {  // the store is gone: the other ranks see the lost connection instead
  }
}

const DataParallel& single_process() {
  static const DataParallel one;
  return one;
}

}  // namespace ftquad::rl
