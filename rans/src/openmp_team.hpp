#pragma once
// The OpenMP team queries, with the serial answers in a build without OpenMP.

#ifdef _OPENMP
#include <omp.h>
#endif

namespace rans::team {

/// Threads a parallel region started here would get.
inline int max_threads() {
#ifdef _OPENMP
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// This thread's number in its team, and the team's size.
inline int thread() {
#ifdef _OPENMP
  return omp_get_thread_num();
#else
  return 0;
#endif
}

inline int size() {
#ifdef _OPENMP
  return omp_get_num_threads();
#else
  return 1;
#endif
}

}  // namespace rans::team
