#include "fivebar/workspace/parallel.hpp"

#include <algorithm>
#include <atomic>
#include <exception>
#include <mutex>
#include <thread>
#include <vector>

namespace fivebar::workspace {

void parallel_rows(int rows, unsigned threads, const std::function<void(int row)>& body,
                   const ProgressCallback& progress) {
  if (rows <= 0) return;
  if (threads == 0) threads = std::max(1u, std::thread::hardware_concurrency());
  threads = std::min<unsigned>(threads, static_cast<unsigned>(rows));
  std::atomic<int> next{0};
  std::atomic<int> done{0};
  std::exception_ptr failure;
  std::mutex failure_mutex;
  const auto work = [&](bool report) {
    for (int row = next++; row < rows; row = next++) {
      try {
        body(row);
      } catch (...) {
        const std::lock_guard lock(failure_mutex);
        if (!failure) failure = std::current_exception();
        next = rows;
      }
      const int finished = ++done;
      if (report && progress) progress(static_cast<double>(finished) / rows);
    }
  };
  {
    std::vector<std::jthread> workers;
    for (unsigned i = 1; i < threads; ++i) workers.emplace_back(work, false);
    work(true);
  }
  if (failure) std::rethrow_exception(failure);
  if (progress) progress(1.0);
}

}  // namespace fivebar::workspace
