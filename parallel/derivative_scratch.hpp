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
// DerivativeScratchPool<S> hands scratch out for the length of one call and
// takes it back: a thread of a call leases one, uses it alone and the lease
// returns it to the pool when it ends; the pool makes a new one when none is
// idle. Leasing locks the pool's mutex once a thread a call, so any number of
// calls on one model may run at once (Python releases the GIL) and each
// owns the scratch it leased. After the first calls nothing is allocated
// but the per-call bookkeeping (one lease slot and one report per thread).
// A PreparedModel keeps one pool per precision (PreparedModel::derivative_scratch),
// and the pool's scratch is sized for that model only.
#pragma once

#include <cstddef>
#include <memory>
#include <mutex>
#include <optional>
#include <vector>

#include "core/chain.hpp"
#include "core/derivatives_workspace.hpp"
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

template <typename S>
class DerivativeScratchPool {
 public:
  // A scratch for as long as the lease lives; back to the pool when it ends.
  class Lease {
   public:
    Lease(Lease&& other) noexcept = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease();
    DerivativeScratch<S>& operator*() const { return *scratch_; }

   private:
    friend class DerivativeScratchPool;
    Lease(DerivativeScratchPool* pool, std::unique_ptr<DerivativeScratch<S>> scratch)
        : pool_(pool), scratch_(std::move(scratch)) {}
    DerivativeScratchPool* pool_;
    std::unique_ptr<DerivativeScratch<S>> scratch_;
  };

  // An idle scratch, or a new one for `model` (whose kernels' table is `kernels`):
  // every lease of one pool must name the same model.
  Lease lease(const Chain<S>& model, const simd::BatchModel<S>& kernels);

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<DerivativeScratch<S>>> idle_;
};

extern template class DerivativeScratch<float>;
extern template class DerivativeScratch<double>;
extern template class DerivativeScratchPool<float>;
extern template class DerivativeScratchPool<double>;

}  // namespace soadyn
