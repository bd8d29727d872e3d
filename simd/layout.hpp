// Structure-of-arrays layout of a batch of B states of one model.
//
// An SoA array holds `rows` coordinates (nq or nv) for B states: coordinate j
// of state b sits at data[j · stride + b], so the B values of one coordinate
// are contiguous and the kernels load W consecutive states with one vector
// load. stride ≥ B.
//
//   row-major (B, n), batch-first:  x[b · n + j]      (numpy's (B, n), C order)
//   SoA (n, B):                     x[j · stride + b]
//
// SoaBatch<S> owns such an array: 64-byte aligned, stride = B rounded up to
// kPadLanes<S> = 64 / sizeof(S) (8 doubles, 16 floats: a multiple of every
// ISA's lane width W), and after pack() the padding lanes [B, stride) hold a
// copy of the last valid state, so a full W-lane block at the end computes
// finite numbers (zero padding would give D(k) = 0 and infinities).
//
// SoaView / SoaConstView describe caller-owned SoA memory without copying:
// any stride ≥ B, no alignment required, no padding required (the kernels
// stage a partial last block themselves and never touch lanes ≥ B).
#pragma once

#include <cstddef>
#include <memory>
#include <type_traits>

namespace soadyn::simd {

template <typename S>
inline constexpr std::ptrdiff_t kPadLanes = 64 / static_cast<std::ptrdiff_t>(sizeof(S));

// A view of SoA memory: rows × batch values, row j at data + j · stride.
// T is S (writable) or const S.
template <typename T>
struct SoaSpan {
  T* data = nullptr;
  std::ptrdiff_t rows = 0;
  std::ptrdiff_t batch = 0;
  std::ptrdiff_t stride = 0;

  T& operator()(std::ptrdiff_t row, std::ptrdiff_t lane) const { return data[row * stride + lane]; }
  T* row(std::ptrdiff_t r) const { return data + r * stride; }
  // States [first, first + count) of this view.
  SoaSpan lanes(std::ptrdiff_t first, std::ptrdiff_t count) const {
    return {data + first, rows, count, stride};
  }
  template <typename U = T>
  requires(!std::is_const_v<U>) operator SoaSpan<const U>() const {
    return {data, rows, batch, stride};
  }
};

template <typename S>
using SoaView = SoaSpan<S>;
template <typename S>
using SoaConstView = SoaSpan<const S>;

// InputError naming `what` unless `x` has `rows` rows of `batch` states, a
// stride of at least its batch, and data unless it is empty.
template <typename T>
void check_view(const SoaSpan<T>& x, std::ptrdiff_t rows, std::ptrdiff_t batch, const char* what);

// pack and unpack are transposes in 4 × 4 blocks (SSE2 shuffles on x86-64;
// a last block overlapping its predecessor where 4 ∤ rows or 4 ∤ B; the plain
// loop when rows < 4 or B < 4): exact, conversions as static_cast, O(rows · B),
// no allocation. The row-major and the SoA memory must not overlap.
//
// Copies batch-first row-major (B, rows) values into `out` (out.batch = B),
// converting them to S (R is float or double). Writes only lanes [0, B).
template <typename R, typename S>
void pack(const R* row_major, SoaView<S> out);
// Copies `in` into batch-first row-major (B, rows) memory of R.
template <typename S, typename R>
void unpack(SoaConstView<S> in, R* row_major);
// Fills lanes [x.batch, x.batch + count) with copies of lane x.batch − 1 (the
// padding of a partial block; x.stride ≥ x.batch + count).
template <typename S>
void replicate_last_lane(SoaView<S> x, std::ptrdiff_t count);

// An owned, aligned, padded SoA array.
template <typename S>
class SoaBatch {
 public:
  SoaBatch() = default;
  SoaBatch(std::ptrdiff_t rows, std::ptrdiff_t batch);

  std::ptrdiff_t rows() const { return rows_; }
  std::ptrdiff_t batch() const { return batch_; }
  std::ptrdiff_t stride() const { return stride_; }
  S* data() { return data_.get(); }
  const S* data() const { return data_.get(); }
  S& operator()(std::ptrdiff_t row, std::ptrdiff_t lane) { return data_[row * stride_ + lane]; }
  S operator()(std::ptrdiff_t row, std::ptrdiff_t lane) const {
    return data_[row * stride_ + lane];
  }

  SoaView<S> view() { return {data_.get(), rows_, batch_, stride_}; }
  SoaConstView<S> view() const { return {data_.get(), rows_, batch_, stride_}; }
  operator SoaView<S>() { return view(); }
  operator SoaConstView<S>() const { return view(); }

  // pack(row_major) and then the padding lanes replicate lane B − 1.
  void pack_from(const S* row_major);
  void unpack_to(S* row_major) const { unpack(view(), row_major); }
  // Replicates lane B − 1 into the padding lanes [B, stride).
  void replicate_padding();

 private:
  struct AlignedDelete {
    void operator()(S* p) const;
  };
  std::ptrdiff_t rows_ = 0;
  std::ptrdiff_t batch_ = 0;
  std::ptrdiff_t stride_ = 0;
  std::unique_ptr<S[], AlignedDelete> data_;
};

extern template class SoaBatch<float>;
extern template class SoaBatch<double>;

}  // namespace soadyn::simd
