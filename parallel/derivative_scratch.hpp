// The per-thread scratch of the batched derivatives (parallel/batch_derivatives.hpp)
// and the pool that keeps it between calls.
//
// DerivativeScratch<S> is what one thread needs to run the ∇FD or ∇ID
// kernels (simd/batch_derivatives.hpp) over tiles of tile_states(nv) states:
// the SIMD workspace (fd_derivatives_staged_rows rows, which cover the ∇ID
// kernel's), the SoA fields of one tile — q (nq rows), v, the third input
// (τ or q̈) and the vector output (nv rows each), three nv² matrices and the
// two check rows, each with stride tile — in one 64-byte-aligned buffer, and
// the scalar reference's workspace for the lanes a call redoes, made the
// first time one is. The buffer is not zero-filled: pack writes the lanes
// [0, count) of the inputs, the kernels write those lanes of every output
// before anything reads them and touch no lane ≥ count, so a scratch reused
// from an earlier call of any batch size gives the same bits as a fresh one
// (tests/parallel/batch_derivatives_test.cpp).
//
// DerivativeScratchPool<S> (parallel/object_pool.hpp) hands scratch out for
// the length of one call: each thread of a call leases one and uses it alone,
// so any number of calls on one model may run at once (Python releases the
// GIL). After the first calls nothing is allocated but the per-call
// bookkeeping (one lease slot and one report per thread). A PreparedModel
// keeps one pool per precision, sized for that model only.
#pragma once

#include <cstddef>
#include <memory>
#include <optional>
#include <vector>

#include "core/chain.hpp"
#include "core/derivatives_workspace.hpp"
#include "parallel/object_pool.hpp"
#include "simd/batch_dynamics.hpp"

namespace soadyn {

// States per tile: kTileStates (64), fewer for models whose nv² matrices would
// make a thread's tiles large (about 8 MB of doubles for the three at most;
// at least 16 states, a multiple of every lane width).
std::size_t derivative_tile_states(int nv);

template <typename S>
class DerivativeScratch {
 public:
  // The tile's fields, in order.
  enum Field { kQ, kV, kIn, kOut, kD1, kD2, kD3, kCheck, kFields };

  DerivativeScratch(const Chain<S>& model, const simd::BatchModel<S>& kernels);

  std::size_t tile() const { return tile_; }
  simd::BatchWorkspace<S>& ws() { return ws_; }
  // The first `count` lanes (≤ tile()) of field f.
  simd::SoaView<S> view(Field f, std::ptrdiff_t count) {
    return {data_.get() + offset_[f], rows_[f], count, static_cast<std::ptrdiff_t>(tile_)};
  }
  // One flag per lane of a tile (batch_fd_derivatives's redo test).
  S* lane_flags() { return lane_flags_.data(); }

  // The scalar reference's workspace and one state's outputs, made on first use.
  struct Reference {
    explicit Reference(const Chain<S>& model) : ws(model), out(model) {}
    DerivativesWorkspace<S> ws;
    FdDerivatives<S> out;
  };
  Reference& reference(const Chain<S>& model) {
    if (!reference_) reference_.emplace(model);
    return *reference_;
  }

 private:
  struct AlignedDelete {
    void operator()(S* p) const;
  };
  simd::BatchWorkspace<S> ws_;
  std::size_t tile_;
  std::ptrdiff_t rows_[kFields];
  std::size_t offset_[kFields];
  std::unique_ptr<S[], AlignedDelete> data_;
  std::vector<S> lane_flags_;
  std::optional<Reference> reference_;
};

// The scratch of a PreparedModel's calls (PreparedModel::derivative_scratch)
// or of one call on a bare Chain; every lease of one pool names the same model.
template <typename S>
using DerivativeScratchPool = ObjectPool<DerivativeScratch<S>>;

template <typename S>
typename DerivativeScratchPool<S>::Lease lease_scratch(DerivativeScratchPool<S>& pool,
                                                       const Chain<S>& model,
                                                       const simd::BatchModel<S>& kernels) {
  return pool.lease([&] { return std::make_unique<DerivativeScratch<S>>(model, kernels); });
}

extern template class DerivativeScratch<float>;
extern template class DerivativeScratch<double>;

}  // namespace soadyn
