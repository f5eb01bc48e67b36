// Helpers of the tests that run the coupled step on several OpenMP threads: set the thread count
// (a no-op without OpenMP), and put it back to one when a test case ends, whatever happens.
#pragma once

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace threads_test {

inline void set_threads(int t) {
#if defined(_OPENMP)
  omp_set_num_threads(t);
#else
  (void)t;
#endif
}

struct ThreadsGuard {
  ThreadsGuard() = default;
  ThreadsGuard(const ThreadsGuard&) = delete;
  ThreadsGuard& operator=(const ThreadsGuard&) = delete;
  ~ThreadsGuard() { set_threads(1); }
};

} // namespace threads_test
