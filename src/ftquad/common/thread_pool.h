#pragma once
// A fixed pool of worker threads for one parallel loop at a time. The calling thread takes
// part as worker 0, so `threads` = 1 runs everything inline with no synchronisation.
#include <algorithm>
#include <condition_variable>
#include <functional>
#include <mutex>
#include <thread>
#include <vector>

namespace ftquad {

// A requested thread count, with 0 meaning every core.
inline int resolve_threads(int requested) {
  return requested > 0 ? requested : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

class ThreadPool {
 public:
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return threads_; }

  // Splits [0, n) into `size()` contiguous chunks and calls fn(begin, end, worker) for each,
  // returning once all are done. Exceptions from workers are rethrown here.
  void parallel_for(int n, const std::function<void(int, int, int)>& fn);

 private:
  void worker_loop(int worker);
  void run_chunk(int worker);

  int threads_;
  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_cv_, done_cv_;
  const std::function<void(int, int, int)>* job_ = nullptr;
  int job_n_ = 0;
  long generation_ = 0;
  int pending_ = 0;
  bool stop_ = false;
  std::exception_ptr error_;
};

}  // namespace ftquad
