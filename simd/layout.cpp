#include "simd/layout.hpp"

#include <cassert>
#include <new>
#include <string>

#include "core/error.hpp"
#include "simd/isa.hpp"

#if defined(__SSE2__)
#include <emmintrin.h>
#endif
#if defined(__x86_64__) && defined(__GNUC__)
#include <immintrin.h>
#define SOADYN_LAYOUT_AVX 1
#endif

namespace soadyn::simd {

template <typename T>
void check_view(const SoaSpan<T>& x, std::ptrdiff_t rows, std::ptrdiff_t batch, const char* what) {
  const std::string name(what);
  if (x.rows != rows)
    throw InputError(name + " has " + std::to_string(x.rows) + " rows, expected " +
                     std::to_string(rows));
  if (x.batch != batch)
    throw InputError(name + " holds " + std::to_string(x.batch) + " states, expected " +
                     std::to_string(batch));
  if (x.stride < x.batch || (x.data == nullptr && rows > 0 && batch > 0))
    throw InputError(name + ": stride " + std::to_string(x.stride) + " is smaller than the batch " +
                     std::to_string(x.batch) + " or the data pointer is null");
}

namespace {

// b[j · ldb + i] = a[i · lda + j] for a 4 × 4 block, converted as static_cast:
// with SSE2 (every x86-64) unaligned 128-bit loads, unpack / move shuffles and
// cvtpd2ps / cvtps2pd (which round as static_cast does); elsewhere a loop the
// compiler unrolls. At -O3 the double → double loop runs 35 instructions per
// 16 values (callgrind: 2.6 a value for the Panda ∇FD outputs, against 6.2 for
// the element-by-element loop, whose every store jumps a stride).
template <typename From, typename To>
struct Block4 {
  static void transpose(const From* a, std::ptrdiff_t lda, To* b, std::ptrdiff_t ldb) {
    for (int i = 0; i < 4; ++i)
      for (int j = 0; j < 4; ++j) b[j * ldb + i] = static_cast<To>(a[i * lda + j]);
  }
};

#if defined(__SSE2__)
// c[k] = (r0[k], r1[k], r2[k], r3[k]).
inline void transpose4(__m128& r0, __m128& r1, __m128& r2, __m128& r3) {
  const __m128 t0 = _mm_unpacklo_ps(r0, r1), t1 = _mm_unpacklo_ps(r2, r3);
  const __m128 t2 = _mm_unpackhi_ps(r0, r1), t3 = _mm_unpackhi_ps(r2, r3);
  r0 = _mm_movelh_ps(t0, t1);
  r1 = _mm_movehl_ps(t1, t0);
  r2 = _mm_movelh_ps(t2, t3);
  r3 = _mm_movehl_ps(t3, t2);
}
inline __m128 load4(const float* a) {
  return _mm_loadu_ps(a);
}
inline __m128 load4(const double* a) {
  return _mm_movelh_ps(_mm_cvtpd_ps(_mm_loadu_pd(a)), _mm_cvtpd_ps(_mm_loadu_pd(a + 2)));
}
inline void store4(float* b, __m128 x) {
  _mm_storeu_ps(b, x);
}
inline void store4(double* b, __m128 x) {
  _mm_storeu_pd(b, _mm_cvtps_pd(x));
  _mm_storeu_pd(b + 2, _mm_cvtps_pd(_mm_movehl_ps(x, x)));
}

// Any conversion that involves a float: transpose as four floats a row.
template <typename From, typename To>
requires(std::is_same_v<From, float> || std::is_same_v<To, float>) struct Block4<From, To> {
  static void transpose(const From* a, std::ptrdiff_t lda, To* b, std::ptrdiff_t ldb) {
    const From *a0 = a, *a1 = a0 + lda, *a2 = a1 + lda, *a3 = a2 + lda;
    To *b0 = b, *b1 = b0 + ldb, *b2 = b1 + ldb, *b3 = b2 + ldb;
    __m128 r0 = load4(a0), r1 = load4(a1), r2 = load4(a2), r3 = load4(a3);
    transpose4(r0, r1, r2, r3);
    store4(b0, r0);
    store4(b1, r1);
    store4(b2, r2);
    store4(b3, r3);
  }
};

// double → double: four 2 × 2 transposes of pairs.
template <>
struct Block4<double, double> {
  static void transpose(const double* a, std::ptrdiff_t lda, double* b, std::ptrdiff_t ldb) {
    const double *a0 = a, *a1 = a0 + lda, *a2 = a1 + lda, *a3 = a2 + lda;
    double *b0 = b, *b1 = b0 + ldb, *b2 = b1 + ldb, *b3 = b2 + ldb;
    __m128d r0 = _mm_loadu_pd(a0), r1 = _mm_loadu_pd(a1);  // columns 0, 1 of a
    __m128d r2 = _mm_loadu_pd(a2), r3 = _mm_loadu_pd(a3);
    _mm_storeu_pd(b0, _mm_unpacklo_pd(r0, r1));
    _mm_storeu_pd(b0 + 2, _mm_unpacklo_pd(r2, r3));
    _mm_storeu_pd(b1, _mm_unpackhi_pd(r0, r1));
    _mm_storeu_pd(b1 + 2, _mm_unpackhi_pd(r2, r3));
    r0 = _mm_loadu_pd(a0 + 2);  // columns 2, 3
    r1 = _mm_loadu_pd(a1 + 2);
    r2 = _mm_loadu_pd(a2 + 2);
    r3 = _mm_loadu_pd(a3 + 2);
    _mm_storeu_pd(b2, _mm_unpacklo_pd(r0, r1));
    _mm_storeu_pd(b2 + 2, _mm_unpacklo_pd(r2, r3));
    _mm_storeu_pd(b3, _mm_unpackhi_pd(r0, r1));
    _mm_storeu_pd(b3 + 2, _mm_unpackhi_pd(r2, r3));
  }
};
#endif

#if defined(SOADYN_LAYOUT_AVX)
// double → double on a CPU with AVX, selected at run time (this file is built
// for the baseline): one 4 × 4 block is four 256-bit loads, four unpacks,
// four 128-bit lane permutes and four stores — 16 instructions against the
// SSE2 block's 24 — and the blocks of a column run on stepped pointers
// (≈ 22 instructions a block against 35; callgrind). The same blocks as
// for_each_block4, written out (a lambda would not inherit the target). Only
// when the active ISA (simd/isa.hpp, SOADYN_ISA) is AVX2 or AVX-512, so that
// forcing sse2 or scalar keeps the data movement to that ISA too. Values are
// copied, never computed: every path gives the same bits.
__attribute__((target("avx"), always_inline)) inline void block4_avx(const double* a,
                                                                     std::ptrdiff_t lda, double* b,
                                                                     std::ptrdiff_t ldb) {
  const __m256d r0 = _mm256_loadu_pd(a), r1 = _mm256_loadu_pd(a + lda);
  const __m256d r2 = _mm256_loadu_pd(a + 2 * lda), r3 = _mm256_loadu_pd(a + 3 * lda);
  const __m256d t0 = _mm256_unpacklo_pd(r0, r1), t1 = _mm256_unpackhi_pd(r0, r1);
  const __m256d t2 = _mm256_unpacklo_pd(r2, r3), t3 = _mm256_unpackhi_pd(r2, r3);
  _mm256_storeu_pd(b, _mm256_permute2f128_pd(t0, t2, 0x20));
  _mm256_storeu_pd(b + ldb, _mm256_permute2f128_pd(t1, t3, 0x20));
  _mm256_storeu_pd(b + 2 * ldb, _mm256_permute2f128_pd(t0, t2, 0x31));
  _mm256_storeu_pd(b + 3 * ldb, _mm256_permute2f128_pd(t1, t3, 0x31));
}

__attribute__((target("avx"))) void transpose_avx(const double* a, std::ptrdiff_t lda,
                                                  std::ptrdiff_t m, std::ptrdiff_t n, double* b,
                                                  std::ptrdiff_t ldb) {
  for (std::ptrdiff_t j0 = 0; j0 < n; j0 += 4) {
    const std::ptrdiff_t j = j0 + 4 <= n ? j0 : n - 4;
    const double* a_j = a + j;
    double* b_j = b + j * ldb;
    std::ptrdiff_t i = 0;
    for (; i + 4 <= m; i += 4) block4_avx(a_j + i * lda, lda, b_j + i, ldb);
    if (i < m) block4_avx(a_j + (m - 4) * lda, lda, b_j + m - 4, ldb);
  }
}

bool avx_transposes() {
  static const bool avx = [] {
    try {
      const Isa isa = active_isa();
      return isa == Isa::kAvx2 || isa == Isa::kAvx512;
    } catch (const InputError&) {  // a bad SOADYN_ISA: the kernels report it
      return false;
    }
  }();
  return avx;
}
#endif

// Calls f(k) for k = 0, 4, 8, … < n − 3 and, when 4 ∤ n, for k = n − 4 (n ≥ 4):
// the last block overlaps its predecessor and is transposed twice into the
// same values, so there are no scalar edges.
template <typename F>
void for_each_block4(std::ptrdiff_t n, F&& f) {
  std::ptrdiff_t k = 0;
  for (; k + 4 <= n; k += 4) f(k);
  if (k < n) f(n - 4);
}

// b[j · ldb + i] = static_cast<To>(a[i · lda + j]) for i < m, j < n; a and b
// do not overlap. 4 × 4 blocks where m, n ≥ 4, the plain loop otherwise.
template <typename From, typename To>
void transpose(const From* a, std::ptrdiff_t lda, std::ptrdiff_t m, std::ptrdiff_t n, To* b,
               std::ptrdiff_t ldb) {
  if (m < 4 || n < 4) {
    for (std::ptrdiff_t i = 0; i < m; ++i)
      for (std::ptrdiff_t j = 0; j < n; ++j) b[j * ldb + i] = static_cast<To>(a[i * lda + j]);
    return;
  }
#if defined(SOADYN_LAYOUT_AVX)
  if constexpr (std::is_same_v<From, double> && std::is_same_v<To, double>)
    if (avx_transposes()) return transpose_avx(a, lda, m, n, b, ldb);
#endif
  for_each_block4(n, [&](std::ptrdiff_t j) {
    const From* a_j = a + j;
    To* b_j = b + j * ldb;
    for_each_block4(m, [&](std::ptrdiff_t i) {
      Block4<From, To>::transpose(a_j + i * lda, lda, b_j + i, ldb);
    });
  });
}

}  // namespace

// (B, rows) row-major → (rows, B) at out.stride.
template <typename R, typename S>
void pack(const R* row_major, SoaView<S> out) {
  assert(out.stride >= out.batch || out.rows <= 1);
  transpose(row_major, out.rows, out.batch, out.rows, out.data, out.stride);
}

// (rows, B) at in.stride → (B, rows) row-major.
template <typename S, typename R>
void unpack(SoaConstView<S> in, R* row_major) {
  assert(in.stride >= in.batch || in.rows <= 1);
  transpose(in.data, in.stride, in.rows, in.batch, row_major, in.rows);
}

template <typename S>
void replicate_last_lane(SoaView<S> x, std::ptrdiff_t count) {
  assert(count >= 0 && (x.rows <= 1 || x.stride >= x.batch + count));
  if (x.batch == 0) return;
  for (std::ptrdiff_t j = 0; j < x.rows; ++j)
    for (std::ptrdiff_t b = x.batch; b < x.batch + count; ++b) x(j, b) = x(j, x.batch - 1);
}

template <typename S>
void SoaBatch<S>::AlignedDelete::operator()(S* p) const {
  ::operator delete[](p, std::align_val_t{64});
}

template <typename S>
SoaBatch<S>::SoaBatch(std::ptrdiff_t rows, std::ptrdiff_t batch)
    : rows_(rows),
      batch_(batch),
      stride_((batch + kPadLanes<S> - 1) / kPadLanes<S> * kPadLanes<S>) {
  if (rows < 0 || batch < 0) throw InputError("SoaBatch: negative size");
  const auto count = static_cast<std::size_t>(rows_ * stride_);
  data_.reset(static_cast<S*>(::operator new[](count * sizeof(S), std::align_val_t{64})));
  for (std::size_t k = 0; k < count; ++k) data_[static_cast<std::ptrdiff_t>(k)] = S(0);
}

template <typename S>
void SoaBatch<S>::pack_from(const S* row_major) {
  pack(row_major, view());
  replicate_padding();
}

template <typename S>
void SoaBatch<S>::replicate_padding() {
  replicate_last_lane(view(), stride_ - batch_);
}

#define SOADYN_INSTANTIATE(S)                                                               \
  template void pack(const float*, SoaView<S>);                                             \
  template void pack(const double*, SoaView<S>);                                            \
  template void unpack(SoaConstView<S>, float*);                                            \
  template void unpack(SoaConstView<S>, double*);                                           \
  template void replicate_last_lane(SoaView<S>, std::ptrdiff_t);                            \
  template class SoaBatch<S>;                                                               \
  template void check_view(const SoaSpan<S>&, std::ptrdiff_t, std::ptrdiff_t, const char*); \
  template void check_view(const SoaSpan<const S>&, std::ptrdiff_t, std::ptrdiff_t, const char*);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn::simd
