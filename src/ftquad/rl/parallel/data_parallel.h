#pragma once
// Data-parallel training over PyTorch's c10d with the Gloo backend, as rsl_rl's multi-GPU
// runs and torchrun jobs do it: every rank steps its own envs and keeps its own copy of the
// networks; every minibatch's gradients are averaged over the ranks in one flat bucket, so
// the copies stay bit-identical. The ranks meet at a TCPStore that rank 0 hosts (or
// torchrun's agent). A world of one rank has no store and no group: every call returns its
// input untouched, so a one-rank run computes exactly what it did before data parallelism.
#include <torch/torch.h>

#include <chrono>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

namespace ftquad::rl {

// Where this process stands in the job, from the variables torchrun and Slurm-style
// launchers set: RANK, WORLD_SIZE, LOCAL_RANK, MASTER_ADDR, MASTER_PORT.
struct WorldSpec {
  int rank = 0, world_size = 1, local_rank = 0;
  std::string master_addr = "127.0.0.1";
  int master_port = 29500;
  bool agent_store = false;                   // torchrun's agent hosts the store (TORCHELASTIC_USE_AGENT_STORE)
  int restart = 0;                            // torchrun's TORCHELASTIC_RESTART_COUNT: the store's key prefix
  std::chrono::milliseconds timeout{300000};  // how long a rank waits for the others

  // A world of one when WORLD_SIZE is unset; InputError on malformed or missing variables.
  static WorldSpec from_environment(double timeout_s);
};

// The job cannot go on: a rank died, hung, failed or could not be reached. The message
// names this rank and the cause.
class PeerError : public std::runtime_error {
 public:
  explicit PeerError(const std::string& what) : std::runtime_error(what) {}
};

// Moments of each column over every rank's rows together.
struct Moments {
  torch::Tensor mean, var;  // var: biased (divided by count)
  double count = 0;
};

class DataParallel {
 public:
  explicit DataParallel(const WorldSpec& world = WorldSpec());
  ~DataParallel();
  DataParallel(const DataParallel&) = delete;
  DataParallel& operator=(const DataParallel&) = delete;

  int rank() const { return world_.rank; }
  int world_size() const { return world_.world_size; }
  bool leader() const { return world_.rank == 0; }  // writes metrics, checkpoints, policy.pt

  // In-place sum over ranks.
  void sum(std::vector<double>& values) const;
  bool any(bool flag) const;
  // Each defined gradient of `params` and each of `scalars` averaged over ranks, in one bucket.
  void average_gradients(const std::vector<torch::Tensor>& params, std::vector<double>& scalars) const;
  // Column moments of x [B, dim]; one rank: x.mean(0) and x.var(0, false), as the normalisers use.
  Moments moments(const torch::Tensor& x) const;
  // Mean and standard deviation (Bessel-corrected) of every value; one rank: x.mean(), x.std().
  std::pair<torch::Tensor, torch::Tensor> mean_and_std(const torch::Tensor& x) const;
  // Throws std::logic_error on every rank unless every rank holds the same bits in `tensors`
  // (the networks' copies, checked at each checkpoint).
  void require_identical(const std::vector<torch::Tensor>& tensors, const std::string& what) const;
  // Rank 0's values into every rank's tensors.
  void broadcast(const std::vector<torch::Tensor>& tensors) const;
  // Rank 0's `value` on every rank (through the store; what other ranks pass is ignored).
  std::string share(const std::string& key, const std::string& value) const;
  // Throws InputError on every rank when some rank's `value` differs from rank 0's; the
  // message names `what`, the rank and the first line that differs.
  void require_same(const std::string& what, const std::string& value) const;
  // Leaves this rank's failure where the other ranks' PeerError messages will find it.
  void report_failure(const std::string& message) const noexcept;
  // Seconds spent in collectives so far (waiting for slower ranks included).
  double collective_seconds() const { return collective_s_; }

 private:
  struct Group;
  // Runs one collective; a failure becomes a PeerError naming this rank and the cause.
  void collective(const char* what, std::vector<torch::Tensor>& tensors, bool broadcast) const;
  WorldSpec world_;
  std::unique_ptr<Group> group_;  // null in a world of one
  mutable double collective_s_ = 0;
};

// The world of one rank, for code that trains in one process.
const DataParallel& single_process();

}  // namespace ftquad::rl
