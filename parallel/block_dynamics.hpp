// The dynamics a rollout (and `soadyn bench fd`) needs, evaluated on one block
// of states held in structure-of-arrays form: coordinate j of state s at
// base[j·stride + s] (parallel/batch_tiles.hpp).
//
// Two implementations sit behind this interface: the checked scalar reference
// (forward_dynamics_checked with the AB method, state by state) and the
// batched SIMD kernels, whose flagged lanes (simd/README.md, "Accuracy
// check") are redone on that reference, whose verdict stands. A state whose
// dynamics cannot be computed to the promised accuracy comes out NaN in its
// own lane, with its status (Failure, joint, what) in `status` when given.
#pragma once

#include <cstddef>
#include <memory>

#include "core/chain.hpp"
#include "core/status.hpp"

namespace soadyn {

namespace simd {
template <typename S>
class BatchFrames;
template <typename S>
class BatchWorkspace;
}  // namespace simd

// The frames forward_with_frames computes besides β̇ (layouts of
// simd/batch_frames.hpp, rows of the block's stride): ws is the caller's, made
// with frames.staged_rows(); velocities may be null.
template <typename S>
struct FramesRequest {
  const simd::BatchFrames<S>& frames;
  simd::BatchWorkspace<S>& ws;
  S* poses;
  S* velocities;
};

template <typename S>
class BlockDynamics {
 public:
  virtual ~BlockDynamics() = default;
  // β̇ = 𝔐⁻¹ (T − 𝔆) for `count` states; `thread` < the threads given at
  // construction selects the scratch. status (count entries, or nullptr)
  // receives each state's outcome (ok when computed).
  virtual void forward(const S* q, const S* v, const S* tau, S* qdd, std::size_t count,
                       std::ptrdiff_t stride, int thread, StateStatus* status = nullptr) = 0;
  // forward() that also writes the frames of `request` at the same states,
  // read off the dynamics' own base-to-tip pass (simd::batch_aba_frames).
  // Returns false, having done nothing, when this implementation has no such
  // pass (the reference): then call forward() and compute the frames apart.
  virtual bool forward_with_frames(const S* /*q*/, const S* /*v*/, const S* /*tau*/, S* /*qdd*/,
                                   std::size_t /*count*/, std::ptrdiff_t /*stride*/, int /*thread*/,
                                   StateStatus* /*status*/, const FramesRequest<S>& /*request*/) {
    return false;
  }
  // The gravity torque rnea(q, 0, 0).
  virtual void gravity(const S* q, S* g, std::size_t count, std::ptrdiff_t stride, int thread) = 0;
  // "reference" or the SIMD kernel's ISA name.
  virtual const char* name() const = 0;
};

class PreparedModel;

// The batched SIMD kernels (at the active ISA) when `use_simd`, else the
// checked scalar reference; sized for `threads` concurrent callers. The
// second form prepares the model first (parallel/prepared_model.hpp).
template <typename S>
std::unique_ptr<BlockDynamics<S>> make_block_dynamics(const PreparedModel& model, int threads,
                                                      bool use_simd);
template <typename S>
std::unique_ptr<BlockDynamics<S>> make_block_dynamics(const Chain<double>& model, int threads,
                                                      bool use_simd);

}  // namespace soadyn
