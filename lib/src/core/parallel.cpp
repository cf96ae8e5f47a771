#include "innik/core/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace innik {

int resolve_threads(int threads) {
  if (threads < 0) {
    throw std::invalid_argument("threads: must be >= 0 (0 = all cores), got " +
                                std::to_string(threads));
  }
  if (threads > 0) return threads;
  return static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
}

void parallel_for(std::int64_t count, int threads, std::int64_t grain,
                  const std::function<void(int, std::int64_t, std::int64_t)>& body) {
  if (count <= 0) return;
  if (grain < 1) throw std::invalid_argument("grain: must be >= 1, got " + std::to_string(grain));
  const std::int64_t ranges = (count + grain - 1) / grain;
  const int workers = static_cast<int>(std::min<std::int64_t>(resolve_threads(threads), ranges));
  std::atomic<std::int64_t> next{0};
  std::mutex failure_mutex;
  std::exception_ptr failure;
  auto work = [&](int worker) noexcept {
    try {
      for (std::int64_t begin; (begin = next.fetch_add(grain)) < count;) {
        body(worker, begin, std::min(begin + grain, count));
      }
    } catch (...) {
      std::lock_guard<std::mutex> lock(failure_mutex);
      if (!failure) failure = std::current_exception();
      next = count;  // the others stop after their current range
    }
  };
  std::vector<std::thread> pool;
  pool.reserve(static_cast<std::size_t>(workers));
  for (int w = 1; w < workers; ++w) {
    try {
      pool.emplace_back(work, w);
    } catch (const std::system_error&) {
      break;  // no more threads (a process or memory limit): run on those started
    }
  }
  work(0);
  for (auto& t : pool) t.join();
  if (failure) std::rethrow_exception(failure);
}

}  // namespace innik
