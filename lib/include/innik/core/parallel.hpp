// The one thread fan-out of innik: dataset generation and solve_batch run
// their work through parallel_for.
#pragma once

#include <cstdint>
#include <functional>

namespace innik {

// 0 means every core (std::thread::hardware_concurrency(), at least 1);
// otherwise threads itself. Throws std::invalid_argument naming "threads"
// when threads < 0.
int resolve_threads(int threads);

// Runs body(worker, begin, end) over [0, count) in ranges of at most `grain`
// items, on up to resolve_threads(threads) workers: worker 0 is the calling
// thread, the others are started here. Ranges are handed out dynamically, so
// the result must not depend on which worker runs which range (give each
// item its own random stream). worker < the number of workers: index
// per-worker scratch memory with it.
//
// Never terminates the process: a thread that cannot be started leaves its
// share to the workers that did start (at least the caller), and the first
// exception thrown by body stops the handing out of ranges and is rethrown
// here once every worker has finished.
void parallel_for(
    std::int64_t count, int threads, std::int64_t grain,
    const std::function<void(int worker, std::int64_t begin, std::int64_t end)>& body);

}  // namespace innik
