// The static partition every loop over grains uses (one thread, the same grains in every phase), for the
// solver's own files.
#pragma once
#include <cstddef>
#ifdef _OPENMP
#include <omp.h>
#endif

namespace cp::par {

// Contiguous block [lo, hi) of n items for thread t of nt: the same partition for any schedule.
inline void block_of(size_t n, int t, int nt, size_t& lo, size_t& hi) {
  lo = n * (size_t)t / (size_t)nt;
  hi = n * (size_t)(t + 1) / (size_t)nt;
}
inline int thread_id() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}
inline double wtime() {  // monotonic seconds, the same clock on every thread (phase profile)
#ifdef _OPENMP
  return omp_get_wtime();
#else
  return 0;
#endif
}
inline int thread_count() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

}  // namespace cp::par
