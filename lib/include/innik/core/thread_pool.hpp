// A fixed team of threads for data-parallel work: run(f) calls f(0..size-1)
// once each, f(0) on the calling thread, and returns when all are done.
// Started once, reused for every call (a training step makes several), and
// allocation-free per call. Not reentrant: one run() at a time.
#pragma once

#include <condition_variable>
#include <cstdint>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace innik {

class ThreadPool {
 public:
  // threads >= 1 (the caller counts as one); throws std::invalid_argument.
  explicit ThreadPool(int threads);
  ~ThreadPool();
  ThreadPool(const ThreadPool&) = delete;
  ThreadPool& operator=(const ThreadPool&) = delete;

  int size() const { return static_cast<int>(workers_.size()) + 1; }

  // f(int) for every index; the first exception thrown by any of them is
  // rethrown here once all have finished.
  template <typename F>
  void run(F& f) {
    run_erased([](void* ctx, int i) { (*static_cast<F*>(ctx))(i); }, &f);
  }

 private:
  using Task = void (*)(void*, int);
  void run_erased(Task task, void* ctx);
  void work(int index);

  std::vector<std::thread> workers_;
  std::mutex mutex_;
  std::condition_variable start_, done_;
  Task task_ = nullptr;
  void* ctx_ = nullptr;
  std::uint64_t generation_ = 0;
  int pending_ = 0;
  bool quit_ = false;
  std::exception_ptr error_;
};

}  // namespace innik
