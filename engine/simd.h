#pragma once
// The two value types the kernels are written over, so that one source serves the
// portable loop and the vector loop: double (one element or pair at a time, bool masks)
// and, on x86-64, Vec4 (four in an AVX2 register, Mask4 masks). Every operation is one
// IEEE operation, on each lane what it is on a double (the engine is built with
// -ffp-contract=off: no fused multiply-add), so a lane gives the bits of the scalar code.
//
// How a kernel uses them: a function template over V (the arithmetic, once) is called
// from a driver per type. The Vec4 driver carries target("avx2") and flatten, so that the
// template and every operation below are inlined into it and compiled for AVX2; the
// operations themselves are not always_inline, since GCC refuses to inline an AVX2
// function into the template's own (baseline) body.
//
// Selects replace branches: select(m, a, b) is m ? a : b on every lane. A sum that starts
// at +0 is never -0, so adding select(m, x, +0) gives the bits of adding x where m holds
// and nothing elsewhere.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <cstring>

#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define DECM_SIMD_AVX2 1
#endif

namespace decm::simd {

// ---- one lane: double --------------------------------------------------------------

template <class V>
V splat(double a);
template <class V>
V load(const double* p);
template <>
inline double splat<double>(double a) {
  return a;
}
template <>
inline double load<double>(const double* p) {
  return *p;
}
inline void store(double* p, double v) { *p = v; }
inline double select(bool m, double a, double b) { return m ? a : b; }
inline double sqrt(double a) { return std::sqrt(a); }
inline double abs(double a) { return std::abs(a); }
inline double copysign(double magnitude, double sign) { return std::copysign(magnitude, sign); }
inline double min(double a, double b) { return b < a ? b : a; }  // std::min(a, b)
inline bool any(bool m) { return m; }
// element k's wall mask byte is not zero
inline bool nonzero_u8(const std::uint8_t* p, double) { return *p != 0; }
// the largest of m and v's lanes, std::max's order
inline double max_lanes(double v, double m) { return m < v ? v : m; }
// f(lane, value) for each lane of v
template <class F>
void each_lane(double v, F&& f) {
  f(0, v);
}

// Indexed access (the pair kernel's elements and force slots): Index<V> holds one element
// index per lane.
template <class V>
struct IndexOf;
template <>
struct IndexOf<double> {
  using type = std::size_t;
};
template <class V>
using Index = typename IndexOf<V>::type;
// the lanes' indices from p[0..lanes)
template <class V>
Index<V> load_index(const std::int32_t* p);
template <>
inline std::size_t load_index<double>(const std::int32_t* p) {
  return static_cast<std::size_t>(*p);
}
// base[e] on each lane
inline double gather(const double* base, std::size_t e) { return base[e]; }
// the two values at offset off, off + 1 of the records of `stride` doubles at rec
template <int kStride>
inline void gather_pair(const double* rec, std::size_t e, int off, double& lo, double& hi) {
  lo = rec[kStride * e + off];
  hi = rec[kStride * e + off + 1];
}
// out[e] = v on each lane
inline void scatter(double* out, std::size_t e, double v) { out[e] = v; }

#ifdef DECM_SIMD_AVX2
// ---- four lanes: AVX2 --------------------------------------------------------------

struct Vec4 {
  __m256d v;
};
struct Mask4 {
  __m256d m;  // all ones or all zeros per lane
};

#define DECM_AVX2 [[gnu::target("avx2")]] inline
template <>
DECM_AVX2 Vec4 splat<Vec4>(double a) {
  return {_mm256_set1_pd(a)};
}
template <>
DECM_AVX2 Vec4 load<Vec4>(const double* p) {
  return {_mm256_loadu_pd(p)};
}
DECM_AVX2 void store(double* p, Vec4 v) { _mm256_storeu_pd(p, v.v); }
DECM_AVX2 Vec4 operator+(Vec4 a, Vec4 b) { return {_mm256_add_pd(a.v, b.v)}; }
DECM_AVX2 Vec4 operator-(Vec4 a, Vec4 b) { return {_mm256_sub_pd(a.v, b.v)}; }
DECM_AVX2 Vec4 operator*(Vec4 a, Vec4 b) { return {_mm256_mul_pd(a.v, b.v)}; }
DECM_AVX2 Vec4 operator/(Vec4 a, Vec4 b) { return {_mm256_div_pd(a.v, b.v)}; }
DECM_AVX2 Vec4 operator-(Vec4 a) { return {_mm256_xor_pd(a.v, _mm256_set1_pd(-0.0))}; }  // the sign flipped, as -x
DECM_AVX2 Mask4 operator<(Vec4 a, Vec4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LT_OQ)}; }
DECM_AVX2 Mask4 operator>(Vec4 a, Vec4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GT_OQ)}; }
DECM_AVX2 Mask4 operator<=(Vec4 a, Vec4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_LE_OQ)}; }
DECM_AVX2 Mask4 operator>=(Vec4 a, Vec4 b) { return {_mm256_cmp_pd(a.v, b.v, _CMP_GE_OQ)}; }
DECM_AVX2 Mask4 operator!(Mask4 a) { return {_mm256_xor_pd(a.m, _mm256_castsi256_pd(_mm256_set1_epi64x(-1)))}; }
DECM_AVX2 Mask4 operator|(Mask4 a, Mask4 b) { return {_mm256_or_pd(a.m, b.m)}; }
DECM_AVX2 Vec4 select(Mask4 m, Vec4 a, Vec4 b) { return {_mm256_blendv_pd(b.v, a.v, m.m)}; }
DECM_AVX2 Vec4 sqrt(Vec4 a) { return {_mm256_sqrt_pd(a.v)}; }
DECM_AVX2 Vec4 abs(Vec4 a) { return {_mm256_andnot_pd(_mm256_set1_pd(-0.0), a.v)}; }
DECM_AVX2 Vec4 copysign(Vec4 magnitude, Vec4 sign) {
  const __m256d s = _mm256_set1_pd(-0.0);
  return {_mm256_or_pd(_mm256_andnot_pd(s, magnitude.v), _mm256_and_pd(s, sign.v))};
}
DECM_AVX2 Vec4 min(Vec4 a, Vec4 b) { return {_mm256_min_pd(b.v, a.v)}; }  // b < a ? b : a, as std::min(a, b)
DECM_AVX2 bool any(Mask4 m) { return _mm256_movemask_pd(m.m) != 0; }
DECM_AVX2 Mask4 nonzero_u8(const std::uint8_t* p, Vec4) {
  std::int32_t four;
  std::memcpy(&four, p, sizeof four);
  const __m256i wide = _mm256_cvtepu8_epi64(_mm_cvtsi32_si128(four));
  return !Mask4{_mm256_castsi256_pd(_mm256_cmpeq_epi64(wide, _mm256_setzero_si256()))};
}
DECM_AVX2 double max_lanes(Vec4 v, double m) {
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, v.v);
  for (const double d : lanes) m = m < d ? d : m;
  return m;
}
template <class F>
DECM_AVX2 void each_lane(Vec4 v, F&& f) {
  alignas(32) double lanes[4];
  _mm256_store_pd(lanes, v.v);
  for (int i = 0; i < 4; ++i) f(i, lanes[i]);
}
// Four element indices, kept as integers: each lane is addressed on its own.
struct Index4 {
  std::size_t e[4];
};
template <>
struct IndexOf<Vec4> {
  using type = Index4;
};
template <>
inline Index4 load_index<Vec4>(const std::int32_t* p) {
  return {{static_cast<std::size_t>(p[0]), static_cast<std::size_t>(p[1]), static_cast<std::size_t>(p[2]),
           static_cast<std::size_t>(p[3])}};
}
DECM_AVX2 Vec4 gather(const double* base, const Index4& i) {
  return {_mm256_set_pd(base[i.e[3]], base[i.e[2]], base[i.e[1]], base[i.e[0]])};
}
// Two 16-byte loads into each of two registers, and one shuffle per value: what GCC 12
// makes of four-lane gathers of the same two values is 8 scalar loads and inserts.
// rec 16-byte aligned, off even.
template <int kStride>
DECM_AVX2 void gather_pair(const double* rec, const Index4& i, int off, Vec4& lo, Vec4& hi) {
  const __m256d u0 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(rec + kStride * i.e[0] + off)),
                                          _mm_load_pd(rec + kStride * i.e[2] + off), 1);
  const __m256d u1 = _mm256_insertf128_pd(_mm256_castpd128_pd256(_mm_load_pd(rec + kStride * i.e[1] + off)),
                                          _mm_load_pd(rec + kStride * i.e[3] + off), 1);
  lo = {_mm256_unpacklo_pd(u0, u1)};
  hi = {_mm256_unpackhi_pd(u0, u1)};
}
DECM_AVX2 void scatter(double* out, const Index4& i, Vec4 v) {
  const __m128d l = _mm256_castpd256_pd128(v.v), u = _mm256_extractf128_pd(v.v, 1);
  _mm_store_sd(out + i.e[0], l);
  _mm_storeh_pd(out + i.e[1], l);
  _mm_store_sd(out + i.e[2], u);
  _mm_storeh_pd(out + i.e[3], u);
}
#undef DECM_AVX2
#endif

// The mask type of a value type: bool for double, Mask4 for Vec4.
template <class V>
using Mask = decltype(V{} < V{});
// Lanes of a value type.
template <class V>
constexpr int kLanes = sizeof(V) / sizeof(double);

}  // namespace decm::simd
