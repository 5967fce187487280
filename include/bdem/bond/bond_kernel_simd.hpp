#pragma once
// The bond force kernel four bonds at a time in AVX2 registers, chosen at run time.
//
// The build does not assume any instruction set beyond the compiler's default (x86-64: SSE2).
// This kernel is compiled for AVX2 with a function attribute and used only when the processor
// reports AVX2 (simd_level()). It performs the same IEEE operations in the same order as the
// scalar and SSE2 kernels of Simulator::bond_phase (no fused multiply-add: "avx2" alone does not
// enable FMA, so the compiler cannot contract), so every lane gives the same bits; the tests
// compare the three kernels bit for bit on a real specimen.
//
// BDEM_SIMD=scalar|sse2|avx2 in the environment (or bdem::set_simd_level) caps the level, e.g.
// for an A/B benchmark of the kernels in one build.
#include <bdem/core/types.hpp>

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstdio>
#include <cstring>

#if defined(__x86_64__) && (defined(__GNUC__) || defined(__clang__)) && defined(__SSE2__)
#include <immintrin.h>
#define BDEM_HAVE_AVX2_KERNEL 1
#else
#define BDEM_HAVE_AVX2_KERNEL 0
#endif

namespace bdem {

/// Widest vector kernel the bond phase may use (double precision only; other scalar types always
/// run the scalar kernel).
enum class SimdLevel : int { scalar = 0, sse2 = 1, avx2 = 2 };

namespace detail {
inline SimdLevel cpu_simd_level() {
#if BDEM_HAVE_AVX2_KERNEL
  __builtin_cpu_init();
  if (__builtin_cpu_supports("avx2")) return SimdLevel::avx2;
  return SimdLevel::sse2;
#elif defined(__SSE2__)
  return SimdLevel::sse2;
#else
  return SimdLevel::scalar;
#endif
}

inline SimdLevel env_simd_cap() {
  const char* s = std::getenv("BDEM_SIMD");
  if (!s) return SimdLevel::avx2;
  if (std::strcmp(s, "scalar") == 0) return SimdLevel::scalar;
  if (std::strcmp(s, "sse2") == 0) return SimdLevel::sse2;
  if (std::strcmp(s, "avx2") != 0 && s[0] != '\0')
    std::fprintf(stderr, "bdem: warning: BDEM_SIMD='%s' is not one of scalar, sse2, avx2; ignored (no cap)\n", s);
  return SimdLevel::avx2;  // "avx2", empty or unknown: no cap
}

inline SimdLevel& simd_cap() {
  static SimdLevel cap = env_simd_cap();
  return cap;
}
}  // namespace detail

/// The level the kernels use now: the processor's, capped by BDEM_SIMD or set_simd_level.
inline SimdLevel simd_level() {
  static const SimdLevel cpu = detail::cpu_simd_level();
  const SimdLevel cap = detail::simd_cap();
  return static_cast<int>(cap) < static_cast<int>(cpu) ? cap : cpu;
}

/// Caps the kernel level for later steps (results are the same at every level; for tests and
/// benchmarks). SimdLevel::avx2 removes the cap.
inline void set_simd_level(SimdLevel cap) { detail::simd_cap() = cap; }

inline const char* simd_level_name(SimdLevel l) {
  switch (l) {
    case SimdLevel::scalar: return "scalar";
    case SimdLevel::sse2: return "sse2";
    case SimdLevel::avx2: return "avx2";
  }
  return "?";
}

namespace detail {

/// The arrays of the bond phase (see Simulator::bond_phase), double precision.
struct BondKernelArrays {
  const Index* bi;
  const Index* bj;
  const std::uint8_t* alive;
  const double* stiff;
  const double* damp;
  const double* rest_len;  // used when `rest`
  bool rest;
  const Index* slot;
  const Vec3<double>* x;
  const Vec3<double>* v;
  const double* rad;
  Vec3<double>* sf;
  const std::uint8_t* breakable;  // the rest: only when the failure model can break bonds
  const double* comp;
  const double* tens;
  const double* fac;
  std::uint8_t* broken;
};

#if BDEM_HAVE_AVX2_KERNEL
// (x, y, z, 0) of a 3-vector without reading past it (a 32-byte load could leave the array)
__attribute__((target("avx2"), always_inline)) inline __m256d avx2_load3(const double* p) {
  return _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_loadu_pd(p)), _mm_load_sd(p + 2), 1);
}

__attribute__((target("avx2"), always_inline)) inline void avx2_store3(double* p, __m256d r) {
  _mm_storeu_pd(p, _mm256_castpd256_pd128(r));
  _mm_store_sd(p + 2, _mm256_extractf128_pd(r, 1));
}

/// Rows (x, y, z, *) of four vectors to the columns x, y, z.
__attribute__((target("avx2"), always_inline)) inline void avx2_transpose(__m256d r0, __m256d r1, __m256d r2, __m256d r3,
                                                                         __m256d& cx, __m256d& cy, __m256d& cz) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1);  // x0 x1 z0 z1
  const __m256d t1 = _mm256_unpackhi_pd(r0, r1);  // y0 y1 * *
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3);  // x2 x3 z2 z3
  const __m256d t3 = _mm256_unpackhi_pd(r2, r3);  // y2 y3 * *
  cx = _mm256_permute2f128_pd(t0, t2, 0x20);
  cy = _mm256_permute2f128_pd(t1, t3, 0x20);
  cz = _mm256_permute2f128_pd(t0, t2, 0x31);
}

/// Bonds [4 q0, 4 q1): forces at their incidence entries and, with CanBreak, the flags of the
/// bonds over their strength. Returns the number flagged. Lane by lane the same operations as
/// the scalar kernel `one` of Simulator::bond_phase.
template <bool CanBreak>
__attribute__((target("avx2"), noinline)) std::size_t bond_quads_avx2(const BondKernelArrays& a, std::size_t q0,
                                                                      std::size_t q1) {
  const __m256d zero = _mm256_setzero_pd(), unit = _mm256_set1_pd(1.0), sign = _mm256_set1_pd(-0.0);
  std::size_t over_total = 0;
  for (std::size_t q = q0; q < q1; ++q) {
    const std::size_t b = 4 * q;
    const Index i0 = a.bi[b], i1 = a.bi[b + 1], i2 = a.bi[b + 2], i3 = a.bi[b + 3];
    const Index j0 = a.bj[b], j1 = a.bj[b + 1], j2 = a.bj[b + 2], j3 = a.bj[b + 3];
    __m256d dx, dy, dz, wx, wy, wz;
    avx2_transpose(_mm256_sub_pd(avx2_load3(a.x[i0].data()), avx2_load3(a.x[j0].data())),
                   _mm256_sub_pd(avx2_load3(a.x[i1].data()), avx2_load3(a.x[j1].data())),
                   _mm256_sub_pd(avx2_load3(a.x[i2].data()), avx2_load3(a.x[j2].data())),
                   _mm256_sub_pd(avx2_load3(a.x[i3].data()), avx2_load3(a.x[j3].data())), dx, dy, dz);
    avx2_transpose(_mm256_sub_pd(avx2_load3(a.v[i0].data()), avx2_load3(a.v[j0].data())),
                   _mm256_sub_pd(avx2_load3(a.v[i1].data()), avx2_load3(a.v[j1].data())),
                   _mm256_sub_pd(avx2_load3(a.v[i2].data()), avx2_load3(a.v[j2].data())),
                   _mm256_sub_pd(avx2_load3(a.v[i3].data()), avx2_load3(a.v[j3].data())), wx, wy, wz);
    // |d| = sqrt((dx^2 + dy^2) + dz^2), Eigen's order
    const __m256d dist =
        _mm256_sqrt_pd(_mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(dx, dx), _mm256_mul_pd(dy, dy)), _mm256_mul_pd(dz, dz)));
    const __m256d pos = _mm256_cmp_pd(dist, zero, _CMP_GT_OQ);  // else the normal is (0, 0, 1)
    const __m256d nx = _mm256_and_pd(pos, _mm256_div_pd(dx, dist));
    const __m256d ny = _mm256_and_pd(pos, _mm256_div_pd(dy, dist));
    const __m256d nz = _mm256_or_pd(_mm256_and_pd(pos, _mm256_div_pd(dz, dist)), _mm256_andnot_pd(pos, unit));
    const __m256d ref =
        a.rest ? _mm256_loadu_pd(a.rest_len + b)
               : _mm256_add_pd(_mm256_set_pd(a.rad[i3], a.rad[i2], a.rad[i1], a.rad[i0]),
                               _mm256_set_pd(a.rad[j3], a.rad[j2], a.rad[j1], a.rad[j0]));
    const __m256d delta = _mm256_sub_pd(ref, dist);
    const __m256d rate =  // -((wx nx + wy ny) + wz nz)
        _mm256_xor_pd(sign, _mm256_add_pd(_mm256_add_pd(_mm256_mul_pd(wx, nx), _mm256_mul_pd(wy, ny)), _mm256_mul_pd(wz, nz)));
    const __m256d spring = _mm256_mul_pd(_mm256_loadu_pd(a.stiff + b), delta);
    const __m256d mag = _mm256_add_pd(spring, _mm256_mul_pd(_mm256_loadu_pd(a.damp + b), rate));
    const __m256d fx = _mm256_mul_pd(mag, nx), fy = _mm256_mul_pd(mag, ny), fz = _mm256_mul_pd(mag, nz);
    // back to one row (fx, fy, fz, 0) per bond
    const __m256d t0 = _mm256_unpacklo_pd(fx, fy);    // fx0 fy0 fx2 fy2
    const __m256d t1 = _mm256_unpackhi_pd(fx, fy);    // fx1 fy1 fx3 fy3
    const __m256d t2 = _mm256_unpacklo_pd(fz, zero);  // fz0 0 fz2 0
    const __m256d t3 = _mm256_unpackhi_pd(fz, zero);  // fz1 0 fz3 0
    const __m256d row[4] = {_mm256_permute2f128_pd(t0, t2, 0x20), _mm256_permute2f128_pd(t1, t3, 0x20),
                            _mm256_permute2f128_pd(t0, t2, 0x31), _mm256_permute2f128_pd(t1, t3, 0x31)};
    int over_mask = 0;
    if constexpr (CanBreak) {
      // |spring| > (spring > 0 ? comp : tens) x factor
      const __m256d compressed = _mm256_cmp_pd(spring, zero, _CMP_GT_OQ);
      const __m256d lim = _mm256_blendv_pd(_mm256_loadu_pd(a.tens + b), _mm256_loadu_pd(a.comp + b), compressed);
      const __m256d absf = _mm256_andnot_pd(sign, spring);
      over_mask = _mm256_movemask_pd(_mm256_cmp_pd(absf, _mm256_mul_pd(lim, _mm256_loadu_pd(a.fac + b)), _CMP_GT_OQ));
    }
    for (int l = 0; l < 4; ++l) {
      const std::size_t c = b + std::size_t(l);
      double* fi = a.sf[a.slot[2 * c]].data();
      double* fj = a.sf[a.slot[2 * c + 1]].data();
      if (!a.alive[c]) {
        avx2_store3(fi, zero);
        avx2_store3(fj, zero);
        continue;
      }
      avx2_store3(fi, row[l]);                       // on i
      avx2_store3(fj, _mm256_xor_pd(sign, row[l]));  // on j
      if constexpr (CanBreak) {
        const bool over = a.breakable[c] && ((over_mask >> l) & 1);
        a.broken[c] = over ? 1 : 0;
        over_total += over ? 1 : 0;
      }
    }
  }
  return over_total;
}
#endif

}  // namespace detail
}  // namespace bdem
