#include "parallel/derivative_scratch.hpp"

#include <algorithm>
#include <new>

#include "parallel/batch_tiles.hpp"
#include "simd/batch_derivatives.hpp"

namespace soadyn {

std::size_t derivative_tile_states(int nv) {
  const auto per_state = 3 * static_cast<std::size_t>(nv) * static_cast<std::size_t>(nv);
  const std::size_t fit = (std::size_t{1} << 20) / std::max<std::size_t>(per_state, 1);
  return std::clamp<std::size_t>(fit / 16 * 16, 16, kTileStates);
}

template <typename S>
void DerivativeScratch<S>::AlignedDelete::operator()(S* p) const {
  ::operator delete[](p, std::align_val_t{64});
}

template <typename S>
DerivativeScratch<S>::DerivativeScratch(const Chain<S>& model, const simd::BatchModel<S>& kernels)
    : ws_(kernels, simd::fd_derivatives_staged_rows(kernels)),
      tile_(derivative_tile_states(model.nv())),
      rows_{model.nq(),
            model.nv(),
            model.nv(),
            model.nv(),
            model.nv() * model.nv(),
            model.nv() * model.nv(),
            model.nv() * model.nv(),
            2},
      offset_{},
      lane_flags_(tile_) {
  // tile_ is a multiple of 16, so every field starts 64-byte aligned
  std::size_t size = 0;
  for (int f = 0; f < kFields; ++f) {
    offset_[f] = size;
    size += static_cast<std::size_t>(rows_[f]) * tile_;
  }
  data_.reset(static_cast<S*>(::operator new[](size * sizeof(S), std::align_val_t{64})));
}

template class DerivativeScratch<float>;
template class DerivativeScratch<double>;

}  // namespace soadyn
