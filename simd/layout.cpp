#include "simd/layout.hpp"

#include <cassert>
#include <new>
#include <string>

#include "core/error.hpp"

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

template <typename R, typename S>
void pack(const R* row_major, SoaView<S> out) {
  assert(out.stride >= out.batch || out.rows <= 1);
  for (std::ptrdiff_t b = 0; b < out.batch; ++b)
    for (std::ptrdiff_t j = 0; j < out.rows; ++j)
      out(j, b) = static_cast<S>(row_major[b * out.rows + j]);
}

template <typename S, typename R>
void unpack(SoaConstView<S> in, R* row_major) {
  assert(in.stride >= in.batch || in.rows <= 1);
  for (std::ptrdiff_t b = 0; b < in.batch; ++b)
    for (std::ptrdiff_t j = 0; j < in.rows; ++j)
      row_major[b * in.rows + j] = static_cast<R>(in(j, b));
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
