#pragma once
// parallelFor over [0, n) in chunks on all hardware threads. Work is split by index, so results
// never depend on which thread ran what (each index seeds its own random numbers).
#include <algorithm>
#include <atomic>
#include <thread>
#include <vector>

namespace thermomap::drivers::sim {

template <class F>
void parallelFor(int n, int chunk, F&& body) {
  const int threads = std::max(1, std::min(static_cast<int>(std::thread::hardware_concurrency()), (n + chunk - 1) / chunk));
  std::atomic<int> next{0};
  auto worker = [&] {
    for (int start; (start = next.fetch_add(chunk)) < n;)
      for (int i = start; i < std::min(n, start + chunk); ++i) body(i);
  };
  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();
  for (std::thread& t : pool) t.join();
}

}  // namespace thermomap::drivers::sim
