#pragma once
// Writing the pair kernel's packed element records (PairKernelArgs::packed, one 64-byte
// record of x, y, vx, vy, w, dx, dy, dth per element): shared by pack_elements, which
// copies them from the element arrays, and the element kernel, which writes the records
// of the elements it has just moved while their values are still in registers.
#include "engine/pair_kernel.h"

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#endif

namespace decm {

// The record at rec = packed + kPackedStride * k.
inline void store_record(double* __restrict rec, double x, double y, double vx, double vy, double w, double dx,
                         double dy, double dth) {
  rec[0] = x;
  rec[1] = y;
  rec[2] = vx;
  rec[3] = vy;
  rec[4] = w;
  rec[5] = dx;
  rec[6] = dy;
  rec[7] = dth;
}

#if defined(__x86_64__) && defined(__GNUC__)
// Lane i of four values (four elements' x, y, vx, vy or w, dx, dy, dth) into half `half`
// of records i = 0..3 at rec (two 4 x 4 transposes make four records; rec 64-byte aligned).
__attribute__((target("avx2"), always_inline)) inline void store_records4_half(double* __restrict rec, int half,
                                                                               __m256d r0, __m256d r1, __m256d r2,
                                                                               __m256d r3) {
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  double* o = rec + 4 * half;
  _mm256_store_pd(o, _mm256_permute2f128_pd(t0, t2, 0x20));
  _mm256_store_pd(o + kPackedStride, _mm256_permute2f128_pd(t1, t3, 0x20));
  _mm256_store_pd(o + 2 * kPackedStride, _mm256_permute2f128_pd(t0, t2, 0x31));
  _mm256_store_pd(o + 3 * kPackedStride, _mm256_permute2f128_pd(t1, t3, 0x31));
}

// The records of elements k..k+3 at rec = packed + kPackedStride * k from their values.
__attribute__((target("avx2"), always_inline)) inline void store_records4(double* __restrict rec, __m256d x, __m256d y,
                                                                          __m256d vx, __m256d vy, __m256d w, __m256d dx,
                                                                          __m256d dy, __m256d dth) {
  store_records4_half(rec, 0, x, y, vx, vy);
  store_records4_half(rec, 1, w, dx, dy, dth);
}
#endif

}  // namespace decm
