// The frames a rollout records (parallel/rollout_frames.hpp): on every record,
// the poses and velocities of the batched frames kernel against core
// forward_kinematics + frame_pose and velocities_and_coriolis on the recorded
// (q, v), for the SIMD and the reference engines, in double and float; a
// frame on a link, one at an offset from it (panda_hand_tcp) and one on the
// base (panda_link0).
//
// Tolerances: double 1e-13 · (1 + n) absolute (poses, velocities relative to
// 1 + |V|), as tests/simd/frames_test.cpp measures for the kernel (≤ 5e-16 on
// the arms); the reference engine computes exactly what core does, so it is
// compared bit for bit on its own records. Float: the kernel's 1e-6 · (1 + n)
// against core in double on the recorded (float) states.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <cmath>
#include <utility>
#include <vector>

#include "core/kinematics.hpp"
#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "parallel/rollout.hpp"
#include "tests/support/state_batch.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn {
namespace {

struct Expected {
  double worst_pose = 0, worst_velocity = 0;
};

// Worst deviation of the recorded frames from core on the recorded states.
Expected compare_with_core(const Chain<double>& m, const RolloutOptions& o,
                           const RolloutResult& r) {
  const auto F = o.record_frames.size();
  Workspace<double> ws(m);
  Expected e;
  for (int b = 0; b < r.batch; ++b)
    for (int k = 0; k < r.records; ++k) {
      const std::size_t rec = static_cast<std::size_t>(b) * r.records + k;
      const VecX<double> q = Eigen::Map<const VecX<double>>(r.q.data() + rec * r.nq, r.nq);
      const VecX<double> v = Eigen::Map<const VecX<double>>(r.v.data() + rec * r.nv, r.nv);
      forward_kinematics(m, ws, q);
      velocities_and_coriolis(m, ws, q, v);
      for (std::size_t f = 0; f < F; ++f) {
        const int index = o.record_frames[f];
        const Frame<double>& fr = m.frames()[static_cast<std::size_t>(index)];
        const Transform<double> X = frame_pose(m, ws, index);
        Eigen::Quaterniond quat(X.R);
        quat.normalize();
        if (quat.w() < 0) quat.coeffs() = -quat.coeffs();
        const double* pose = r.frame_poses.data() + (rec * F + f) * 7;
        const double* vel = r.frame_velocities.data() + (rec * F + f) * 6;
        const double ref[7] = {X.p.x(), X.p.y(), X.p.z(), quat.w(), quat.x(), quat.y(), quat.z()};
        EXPECT_GE(pose[3], 0.0);
        for (int c = 0; c < 7; ++c)
          e.worst_pose = std::max(e.worst_pose, std::abs(pose[c] - ref[c]));
        const Vec6<double> V = fr.link < 0
                                   ? Vec6<double>::Zero()
                                   : fr.X.motion_to_child(ws.V[static_cast<std::size_t>(fr.link)]);
        for (int c = 0; c < 6; ++c)
          e.worst_velocity = std::max(e.worst_velocity, std::abs(vel[c] - V[c]) / (1 + V.norm()));
      }
    }
  return e;
}

struct PandaRollout {
  Chain<double> m = load_model(test::model_path("panda.urdf"));
  int B = 37;  // not a multiple of a block
  std::vector<double> q, v;
  RolloutOptions o;
  PandaRollout() {
    test::StateBatch start = test::random_state_batch(m, B, 500, 1.0);
    q = std::move(start.q);
    v = std::move(start.v);
    o.steps = 12;
    o.record_every = 5;  // records after steps 5, 10 and 12
    o.record_frames = {m.find_frame("panda_hand"), m.find_frame("panda_hand_tcp"),
                       m.find_frame("panda_link0")};
  }
};

TEST(RolloutFrames, RecordedFramesMatchCoreOnTheRecordedStates) {
  PandaRollout s;
  for (int f : s.o.record_frames) ASSERT_GE(f, 0);
  const double tol = 1e-13 * (1 + s.m.n_links());
  for (bool use_simd : {true, false}) {
    SCOPED_TRACE(use_simd ? "simd" : "reference");
    s.o.use_simd = use_simd;
    const RolloutResult r = rollout(s.m, s.B, s.q.data(), s.v.data(), Controls{}, s.o);
    ASSERT_EQ(r.records, 3);
    ASSERT_EQ(r.frame_poses.size(), std::size_t(s.B) * 3 * 3 * 7);
    ASSERT_EQ(r.frame_velocities.size(), std::size_t(s.B) * 3 * 3 * 6);
    const Expected e = compare_with_core(s.m, s.o, r);
    EXPECT_LE(e.worst_pose, use_simd ? tol : 0.0);
    EXPECT_LE(e.worst_velocity, use_simd ? tol : 0.0);
  }
}

TEST(RolloutFrames, FloatRolloutFramesMatchCore) {
  PandaRollout s;
  s.o.precision = Precision::kF32;
  const RolloutResult r = rollout(s.m, s.B, s.q.data(), s.v.data(), Controls{}, s.o);
  const Expected e = compare_with_core(s.m, s.o, r);
  EXPECT_LE(e.worst_pose, 1e-6 * (1 + s.m.n_links()));
  EXPECT_LE(e.worst_velocity, 1e-6 * (1 + s.m.n_links()));
}

// The base frame does not move; caller-owned buffers without a velocity
// buffer get the same poses and nothing else.
TEST(RolloutFrames, PosesOnlyIntoCallerBuffers) {
  PandaRollout s;
  const RolloutResult full = rollout(s.m, s.B, s.q.data(), s.v.data(), Controls{}, s.o);
  const std::size_t R = 3, F = 3, B = static_cast<std::size_t>(s.B);
  std::vector<double> q(B * R * 7), v(B * R * 7), poses(B * R * F * 7, -1.0);
  std::vector<std::int32_t> failure(B), failed_step(B), limits(B), saturated(B);
  RolloutBuffers out{q.data(),           v.data(),      poses.data(),     failure.data(),
                     failed_step.data(), limits.data(), saturated.data(), nullptr};
  rollout(s.m, s.B, s.q.data(), s.v.data(), Controls{}, s.o, out);
  EXPECT_EQ(poses, full.frame_poses);
  for (std::size_t rec = 0; rec < B * R; ++rec) {
    const double* base = full.frame_velocities.data() + (rec * F + 2) * 6;
    for (int c = 0; c < 6; ++c) EXPECT_EQ(base[c], 0.0);
  }
}

}  // namespace
}  // namespace soadyn
