// The round trip of one cache line between two CPUs (a flag written by one thread, answered by the other),
// in ns: which phase a shared VM is in. On the CI kind's 2 vCPUs it reads ~150 ns in the minutes when
// 2 threads scale 1.8-2x and ~550-650 ns when they scale 1.1-1.4x (bench/README.md).
// Usage: build/bench/line_round_trip [cpu_a cpu_b] [round trips]
#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <thread>

namespace {
alignas(64) std::atomic<int> ping{0};
alignas(64) std::atomic<int> pong{0};

void pin(int cpu) {
  cpu_set_t s;
  CPU_ZERO(&s);
  CPU_SET(cpu, &s);
  pthread_setaffinity_np(pthread_self(), sizeof s, &s);
}
}  // namespace

int main(int argc, char** argv) {
  const int a = argc > 2 ? std::atoi(argv[1]) : 0, b = argc > 2 ? std::atoi(argv[2]) : 1;
  const int n = argc > 3 ? std::atoi(argv[3]) : 200000;
  std::thread echo([&] {
    pin(b);
    for (int i = 1; i <= n; ++i) {
      while (ping.load(std::memory_order_acquire) != i) {
      }
      pong.store(i, std::memory_order_release);
    }
  });
  pin(a);
  const auto t0 = std::chrono::steady_clock::now();
  for (int i = 1; i <= n; ++i) {
    ping.store(i, std::memory_order_release);
    while (pong.load(std::memory_order_acquire) != i) {
    }
  }
  const auto t1 = std::chrono::steady_clock::now();
  echo.join();
  std::printf("round trip %.1f ns (cpus %d and %d, %d round trips)\n",
              std::chrono::duration<double, std::nano>(t1 - t0).count() / n, a, b, n);
  return 0;
}
