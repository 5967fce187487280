#pragma once
// Thread control and reductions whose result does not depend on the number of threads.
//
// Determinism rule of bdem: every per-particle result is computed by exactly one thread in a
// fixed order, and every sum over particles is taken block by block with a block size that does
// not depend on the thread count, then over blocks in index order. A run is therefore identical
// bit for bit at 1, 2 or any number of threads.
#include <cstddef>
#include <vector>

#if defined(_OPENMP)
#include <omp.h>
#endif

namespace bdem {

/// Sets the number of OpenMP threads for later parallel loops (0 = leave the runtime default).
inline void set_threads(int n) {
#if defined(_OPENMP)
  if (n > 0) omp_set_num_threads(n);
#else
  (void)n;
#endif
}

/// Number of threads a parallel loop will use.
inline int max_threads() {
#if defined(_OPENMP)
  return omp_get_max_threads();
#else
  return 1;
#endif
}

/// Sets the thread count for the lifetime of the object and restores the previous count after
/// it (e.g. a test or a stage of a scene that must run on one thread):
///   { bdem::ScopedThreads one(1); run(); }
class ScopedThreads {
 public:
  explicit ScopedThreads(int n) : saved_(max_threads()) { set_threads(n); }
  ~ScopedThreads() { set_threads(saved_); }
  ScopedThreads(const ScopedThreads&) = delete;
  ScopedThreads& operator=(const ScopedThreads&) = delete;

 private:
  int saved_;
};

/// Loops over fewer items run on the calling thread alone (an `if` clause on every parallel
/// loop): below these sizes the fork and join of a parallel region cost more than the loop
/// (tens of microseconds when idle threads sleep, OMP_WAIT_POLICY=PASSIVE). Results do not
/// depend on it, by the determinism rule above.
inline constexpr std::ptrdiff_t parallel_min_heavy = 1024;   ///< items with contact or bond work each
inline constexpr std::ptrdiff_t parallel_min_light = 16384;  ///< streaming updates (integrator, checks)

/// True when a loop over `items` items should run in a parallel region: at least `min_items`
/// (parallel_min_heavy or parallel_min_light) and more than one thread.
inline bool parallel_worth(std::ptrdiff_t items, std::ptrdiff_t min_items) { return items >= min_items && max_threads() > 1; }

/// f(i) for i in [0, n), in a parallel region (static schedule) only when parallel_worth(n,
/// min_items), else plainly on the calling thread. An `if` clause on the pragma is not enough:
/// libgomp enters even a one-thread region (and leaves it with a futex system call), which at a
/// few microseconds per region is a measurable share of a step of a few hundred particles, and
/// bdem's steps have several such loops.
template <class F>
inline void parallel_for(std::ptrdiff_t n, std::ptrdiff_t min_items, F&& f) {
#if defined(_OPENMP)
  if (parallel_worth(n, min_items)) {
#pragma omp parallel for schedule(static)
    for (std::ptrdiff_t i = 0; i < n; ++i) f(i);
    return;
  }
#endif
  for (std::ptrdiff_t i = 0; i < n; ++i) f(i);
}

/// Block size of the deterministic reductions, particles per block.
inline constexpr std::size_t reduction_block = 2048;

/// Sums f(i) for i in [0, n) in a thread-count independent order. T must support += and T{}.
/// `zero` is the additive identity (e.g. Vec3::Zero()).
template <class T, class F>
T deterministic_sum(std::size_t n, const T& zero, F&& f) {
  const std::size_t nb = (n + reduction_block - 1) / reduction_block;
  std::vector<T> partial(nb, zero);
  parallel_for(static_cast<std::ptrdiff_t>(nb), 2, [&](std::ptrdiff_t b) {
    const std::size_t lo = static_cast<std::size_t>(b) * reduction_block;
    const std::size_t hi = lo + reduction_block < n ? lo + reduction_block : n;
    T acc = zero;
    for (std::size_t i = lo; i < hi; ++i) acc += f(i);
    partial[static_cast<std::size_t>(b)] = acc;
  });
  T total = zero;
  for (const T& p : partial) total += p;
  return total;
}

}  // namespace bdem
