// World poses and spatial velocities of named frames for B states at once, on
// the SIMD kernels (the frames kernel, simd/kernels/frames_kernel.hpp): one
// base-to-tip pass of the link transforms φ(k+1, k) and of the velocity
// recursion V(k) = φ*(k+1, k) V(k+1) + H*(k) β(k) (Eq. 17a), as the dynamics
// kernels run them, stopping at the most outboard link a frame sits on.
//
//   simd::BatchFrames<double> frames(chain, model, {chain.find_frame("panda_hand")});
//   simd::BatchWorkspace<double> ws(model, frames.staged_rows());
//   simd::SoaBatch<double> poses(7 * frames.size(), B), velocities(6 * frames.size(), B);
//   simd::batch_frames(model, frames, ws, q, v, poses, velocities);
//
// Per frame f and state b:
//   poses(7f + 0 … 2, b)       the frame's origin in the base (world) frame;
//   poses(7f + 3 … 6, b)       its orientation as a unit quaternion (w, x, y, z),
//                              base ← frame, with w ≥ 0 (the rotation of
//                              core frame_pose(…).R; q and −q are the same rotation);
//   velocities(6f + 0 … 5, b)  its spatial velocity [ω; v] (angular first,
//                              docs/conventions.md), both in the frame's own
//                              axes, v the velocity of its origin: φ*(frame) V(link).
// `velocities` may be an empty view (data null): then only poses are computed.
// Results match core forward_kinematics + frame_pose and velocities_and_coriolis
// to rounding (the kernels use other frames and fused multiply-adds).
//
// Cost: per fast revolute link ≈ 60 lane operations and one sin/cos, per frame
// ≈ 110 (the quaternion: one square root, one division); measured 543
// instructions per Panda state and frame on AVX2 in double, 249 on top of the
// AB kernel for batch_aba_frames (simd/README.md, "Frames of named links").
// No allocation.
// Inputs are not checked for finiteness (a NaN lane gives NaN in that lane);
// sizes are (InputError).
#pragma once

#include <vector>

#include "core/chain.hpp"
#include "simd/batch_dynamics.hpp"
#include "simd/batch_frames_table.hpp"

namespace soadyn::simd {

template <typename S>
class BatchFrames {
 public:
  // `frames`: indices into chain.frames() (InputError for one out of range);
  // `model` must be BatchModel<S>(chain).
  BatchFrames(const Chain<double>& chain, const BatchModel<S>& model, std::vector<int> frames);

  int size() const { return static_cast<int>(frames_.size()); }
  const std::vector<int>& indices() const { return indices_; }
  // The staged rows a BatchWorkspace needs for batch_frames and
  // batch_aba_frames: nq + 3 nv + 1 + 13 F.
  int staged_rows() const { return staged_rows_; }
  // The kernel's table for `model` (points into this object and into model).
  FramesKernelModel<S> table(const BatchModel<S>& model) const;

 private:
  std::vector<int> indices_;
  std::vector<FrameConstants<S>> frames_;
  int last_link_ = -1;
  int staged_rows_ = 0;
  S base_R_[9] = {};
};

extern template class BatchFrames<float>;
extern template class BatchFrames<double>;

// poses: 7 F rows; velocities: 6 F rows or an empty view; q: nq rows, v: nv
// rows, all with the same batch. `ws` made with frames.staged_rows().
template <typename S>
void batch_frames(const BatchModel<S>& model, const BatchFrames<S>& frames, BatchWorkspace<S>& ws,
                  SoaIn<S> q, SoaIn<S> v, SoaOut<S> poses, SoaOut<S> velocities,
                  Isa isa = active_isa());

// β̇ = 𝔐⁻¹ (T − 𝔆) and the accuracy check exactly as batch_aba (the same
// bits), and the frames as batch_frames computes them (to rounding: the
// velocities by the AB kernel's form of Eq. 17a), at the same states, read off
// the AB kernel's first base-to-tip pass instead of a pass of their own
// (kernels/aba_frames_kernel.hpp): the frames cost their pose composition and
// quaternions only. qdd: nv rows; check: 1 row, never flagged lanes thrown
// for (the caller redoes them, as with batch_aba's check); the rest as
// batch_frames. `ws` made with frames.staged_rows().
template <typename S>
void batch_aba_frames(const BatchModel<S>& model, const BatchFrames<S>& frames,
                      BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v, SoaIn<S> tau, SoaOut<S> qdd,
                      SoaOut<S> check, SoaOut<S> poses, SoaOut<S> velocities,
                      Isa isa = active_isa());

}  // namespace soadyn::simd
