// Running one job on a few threads (the calling one included) with exceptions carried back.
#pragma once

#include <atomic>
#include <exception>
#include <thread>
#include <vector>

namespace optimaltin {

// Calls work(w, stop) for w = 0 .. threads - 1, worker 0 on the calling thread (so only it may
// report progress), and returns when all have finished. When one throws (e.g. Canceled from a
// progress tick), `stop` is set so the others can return early, and the first worker's exception
// in worker order is rethrown after all have joined.
template <class Work>
void run_on_threads(unsigned threads, Work&& work) {
  if (threads <= 1) {
    std::atomic<bool> stop{false};
    work(0u, stop);
    return;
  }
  std::atomic<bool> stop{false};
  std::vector<std::exception_ptr> errors(threads);
  auto guarded = [&](unsigned w) {
    try {
      work(w, stop);
    } catch (...) {
      errors[w] = std::current_exception();
      stop = true;
    }
  };
  std::vector<std::thread> pool;
  for (unsigned w = 1; w < threads; ++w) pool.emplace_back(guarded, w);
  guarded(0);
  for (std::thread& th : pool) th.join();
  for (std::exception_ptr& e : errors)
    if (e) std::rethrow_exception(e);
}

}  // namespace optimaltin
