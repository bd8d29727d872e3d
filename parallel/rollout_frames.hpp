// The frames a rollout records: for one block of states in SoA form (stride
// block_size, parallel/batch_tiles.hpp), the world pose (position, unit
// quaternion (w, x, y, z) with w ≥ 0) and the spatial velocity [ω; v] in the
// frame's own axes of each requested frame (layouts: simd/batch_frames.hpp).
//
// With the SIMD kernels a record's frames are read off the dynamics that
// the next step runs anyway: under every integrator a step first evaluates
// β̇ at its starting state — the state the previous step recorded — and the
// AB kernel's frames variant (simd::batch_aba_frames; request() is what
// BlockStepper::step hands to BlockDynamics::forward_with_frames) takes the
// poses from the link transforms of its base-to-tip pass (cos θ, sin θ in
// its records) and the velocities from its V(k) of Eq. 17a; β̇ comes out bit
// for bit as without frames. A frozen (failed) trajectory is evaluated at
// its frozen state, which is what it records. Only a record that no later
// step evaluates — the last one, or the pending ones of a rollout that stops
// (an exception, cancellation: from the recorded q, v) — takes compute(),
// one call of the batched frames kernel (simd/batch_frames.hpp) per block.
// On the Panda with one frame recorded every step this costs +15 %
// instructions over the same rollout without frames, against +26 % for a
// frames kernel call per record (simd/README.md, "Frames of named links").
// Without the kernels (use_simd = false): compute() on every record, core
// forward_kinematics, frame_pose and velocities_and_coriolis state by
// state, the reference.
//
// Scratch per thread, allocated when constructed.
#pragma once

#include <cstddef>
#include <memory>
#include <vector>

#include "core/chain.hpp"
#include "parallel/block_dynamics.hpp"
#include "parallel/prepared_model.hpp"

namespace soadyn {

template <typename S>
class RolloutFrames {
 public:
  RolloutFrames(const PreparedModel& model, std::vector<int> frames, std::size_t block_size,
                int threads, bool use_simd);
  ~RolloutFrames();
  RolloutFrames(RolloutFrames&&) noexcept;

  int size() const { return n_frames_; }
  // Whether the frames can be read off the dynamics' pass (the SIMD kernels,
  // and at least one frame): request() is then usable.
  bool from_dynamics() const;
  // Computes the frames of the block (q: nq × block_size, v: nv × block_size)
  // into thread `thread`'s rows; with_velocities = false skips the velocities.
  void compute(const S* q, const S* v, int thread, bool with_velocities);
  // The request that makes a step's first dynamics evaluation
  // (BlockStepper::step, BlockDynamics::forward_with_frames) write the frames
  // of the block's state at its start into thread `thread`'s rows.
  FramesRequest<S> request(int thread, bool with_velocities);
  // After compute(): thread `thread`'s rows, SoA with stride block_size —
  // component k (0 … 6) of frame f's pose in block slot s at
  // poses(thread)[(7 f + k) · block_size + s], its velocity's (0 … 5) at
  // velocities(thread)[(6 f + k) · block_size + s].
  const S* poses(int thread) const { return rows(thread).poses.data(); }
  const S* velocities(int thread) const { return rows(thread).velocities.data(); }

 private:
  struct Rows {
    std::vector<S> poses, velocities;  // 7 F × block_size, 6 F × block_size
  };
  struct Engine;  // the kernels' or the reference's state
  const Rows& rows(int thread) const { return rows_[static_cast<std::size_t>(thread)]; }

  int n_frames_;
  std::size_t block_size_;
  std::vector<Rows> rows_;
  std::unique_ptr<Engine> engine_;
};

extern template class RolloutFrames<float>;
extern template class RolloutFrames<double>;

}  // namespace soadyn
