// The frames a rollout records: for one block of states in SoA form (stride
// block_size, parallel/batch_tiles.hpp), the world pose (position, unit
// quaternion (w, x, y, z) with w ≥ 0) and the spatial velocity [ω; v] in the
// frame's own axes of each requested frame (layouts: simd/batch_frames.hpp).
//
// With the SIMD kernels it is one call of the batched frames kernel per block
// (simd/batch_frames.hpp: the link transforms and the velocity recursion of
// Eq. 17a, as the dynamics kernels run them), not a scalar pass per state.
// The frames are a kernel family of their own rather than an output of the
// step's ABA kernel: a record is taken after the integrator has moved q and
// v, so the step's kernel never sees the recorded state (that would be the
// next step's kernel, and the last record would need a pass anyway), and
// under RK4 it runs on stage states. The separate pass costs about 30 % of
// one ABA kernel call per Panda state, +22 % instructions on a rollout that
// records one frame every step (simd/README.md, "Frames of named links").
// Without the kernels (use_simd = false): core forward_kinematics,
// frame_pose and velocities_and_coriolis state by state, the reference.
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
