// The frames a rollout records (parallel/rollout_frames.hpp): on every record,
// the poses and velocities (read off the next step's AB pass, or for the last
// record by the frames kernel) against core forward_kinematics + frame_pose and
// velocities_and_coriolis on the recorded (q, v), for the SIMD and the
// reference engines, in double and float; a frame on a link, one at an offset
// from it (panda_hand_tcp) and one on the base (panda_link0). Under every
// integrator and record_every 1 and > 1 (and the same frames against the
// records before and after, which they must not match: the record is taken
// from the right state), for failed (frozen) trajectories, with a callback,
// on every joint type, and for rollouts stopped by cancellation or an
// exception. Recording frames leaves the trajectories bit for bit unchanged.
//
// Tolerances: double 1e-13 · (1 + n) absolute (poses, velocities relative to
// 1 + |V|), as tests/simd/frames_test.cpp measures for the kernel (≤ 5e-16 on
// the arms); the reference engine computes exactly what core does, so it is
// compared bit for bit on its own records. Float: the kernel's 1e-6 · (1 + n)
// against core in double on the recorded (float) states.
#include <gtest/gtest.h>

#include <Eigen/Geometry>
#include <atomic>
#include <cmath>
#include <stdexcept>
#include <string>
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

// Worst deviation of the recorded frames from core on the recorded states
// (with `shift`: on the states of the record `shift` places later, which
// frames taken from the right state do not match).
Expected compare_with_core(const Chain<double>& m, const RolloutOptions& o, const RolloutResult& r,
                           int shift = 0) {
  const auto F = o.record_frames.size();
  Workspace<double> ws(m);
  Expected e;
  for (int b = 0; b < r.batch; ++b)
    for (int k = std::max(0, -shift); k < r.records && k + shift < r.records; ++k) {
      const std::size_t rec = static_cast<std::size_t>(b) * r.records + k;
      const std::size_t at = rec + static_cast<std::size_t>(shift);
      const VecX<double> q = Eigen::Map<const VecX<double>>(r.q.data() + at * r.nq, r.nq);
      const VecX<double> v = Eigen::Map<const VecX<double>>(r.v.data() + at * r.nv, r.nv);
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
        if (std::isnan(pose[0])) e.worst_pose = INFINITY;  // never written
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

// The SIMD engine's frames come from the step after each record (the AB
// kernel's pass at the recorded state), the last record's from the frames
// kernel: under every integrator (each evaluates the dynamics at the step's
// starting state first) and for record_every 1 and 4 they match core on the
// recorded state, and not on the records before or after it.
TEST(RolloutFrames, FramesAreOfTheRecordedStateUnderEveryIntegrator) {
  PandaRollout s;
  const double tol = 1e-13 * (1 + s.m.n_links());
  for (Integrator integrator :
       {Integrator::kSemiImplicitEuler, Integrator::kRk4, Integrator::kExplicitEuler})
    for (int every : {1, 4}) {
      SCOPED_TRACE(std::string(integrator_name(integrator)) + " record_every " +
                   std::to_string(every));
      s.o.integrator = integrator;
      s.o.record_every = every;
      const RolloutResult r = rollout(s.m, s.B, s.q.data(), s.v.data(), Controls{}, s.o);
      const Expected e = compare_with_core(s.m, s.o, r);
      EXPECT_LE(e.worst_pose, tol);
      EXPECT_LE(e.worst_velocity, tol);
      // one step of 1 ms at these speeds moves the hand by ~1e-4 m
      for (int shift : {-1, 1}) {
        const Expected off = compare_with_core(s.m, s.o, r, shift);
        EXPECT_GT(off.worst_pose, 1e-6) << "shift " << shift;
      }
    }
}

// Recording frames changes no trajectory by a bit (the AB kernel's frames
// variant computes β̇ with the same instructions).
TEST(RolloutFrames, FramesLeaveTheTrajectoriesBitForBitUnchanged) {
  PandaRollout s;
  for (Precision precision : {Precision::kF64, Precision::kF32})
    for (Integrator integrator : {Integrator::kSemiImplicitEuler, Integrator::kRk4}) {
      SCOPED_TRACE(std::string(integrator_name(integrator)) +
                   (precision == Precision::kF32 ? " f32" : " f64"));
      s.o.precision = precision;
      s.o.integrator = integrator;
      s.o.record_every = 1;
      RolloutOptions plain = s.o;
      plain.record_frames.clear();
      const RolloutResult framed = rollout(s.m, s.B, s.q.data(), s.v.data(), Controls{}, s.o);
      const RolloutResult bare = rollout(s.m, s.B, s.q.data(), s.v.data(), Controls{}, plain);
      EXPECT_EQ(framed.q, bare.q);
      EXPECT_EQ(framed.v, bare.v);
    }
}

// A trajectory that fails is frozen at its last good state, which its later
// records repeat: their frames are that state's. Divergence (|q|∞ over the
// limit, stepping block by block) and a non-finite τ from a callback
// (stepping step by step), on both engines.
TEST(RolloutFrames, FailedTrajectoriesRecordTheFramesOfTheirFrozenState) {
  PandaRollout s;
  s.o.record_every = 1;
  s.o.divergence_limit =
      3.3;  // above π and 1 (the random |q|, |v|) by more than 12 steps move them
  for (int b = 0; b < s.B; b += 4) {
    s.q[static_cast<std::size_t>(7 * b + 6)] = 3.29;  // joint 7 crosses 3.3 after ~4 steps
    s.v[static_cast<std::size_t>(7 * b + 6)] = 2.5;
  }
  const double tol = 1e-13 * (1 + s.m.n_links());
  for (bool with_callback : {false, true}) {
    Controls c;
    if (with_callback)
      c.callback = [](const BatchView& view) {
        if (view.step != 6) return;
        for (int b = 1; b < view.batch; b += 5) view.tau[7 * b] = std::nan("");
      };
    for (bool use_simd : {true, false}) {
      SCOPED_TRACE(std::string(use_simd ? "simd" : "reference") +
                   (with_callback ? " callback" : ""));
      s.o.use_simd = use_simd;
      const RolloutResult r = rollout(s.m, s.B, s.q.data(), s.v.data(), c, s.o);
      int frozen = 0;
      for (int b = 0; b < s.B; ++b) {
        const auto fb = static_cast<std::size_t>(b);
        if (r.failure[fb] == Failure::kNone) continue;
        ASSERT_GT(r.failed_step[fb], 1) << "state " << b << " kind " << int(r.failure[fb]);
        ASSERT_LT(r.failed_step[fb], s.o.steps);
        ++frozen;
        // the records from the failing step on repeat the state before it
        const auto last_good = static_cast<std::size_t>(r.failed_step[fb] - 2);
        const std::size_t row = fb * static_cast<std::size_t>(r.records);
        for (std::size_t k = last_good + 1; k < static_cast<std::size_t>(r.records); ++k)
          for (int j = 0; j < 7; ++j)
            ASSERT_EQ(r.q[(row + k) * 7 + static_cast<std::size_t>(j)],
                      r.q[(row + last_good) * 7 + static_cast<std::size_t>(j)]);
      }
      EXPECT_GE(frozen, with_callback ? s.B / 4 + s.B / 5 - 1 : s.B / 4);
      const Expected e = compare_with_core(s.m, s.o, r);
      EXPECT_LE(e.worst_pose, use_simd ? tol : 0.0);
      EXPECT_LE(e.worst_velocity, use_simd ? tol : 0.0);
    }
  }
}

// The general links' path (multi-DOF joints, quaternion configurations): a
// frame on the base, one on the cylindrical link, one on the free-flying tip.
TEST(RolloutFrames, EveryJointTypeRecordsItsFrames) {
  const Chain<double> base = load_model(test::data_path("every_joint.json"));
  ChainBuilder<double> builder(base.name());
  for (const Link<double>& l : base.links())
    builder.add_link(l.name, l.joint_name, l.joint.type, l.X_tree, l.inertia, l.joint.axis,
                     JointLimits{}, l.joint.axis2);
  for (const Frame<double>& f : base.frames()) builder.add_frame(f.name, f.link, f.X);
  Transform<double> offset;
  offset.R = Eigen::AngleAxisd(0.7, Vec3<double>(1, 2, 3).normalized()).toRotationMatrix();
  offset.p = Vec3<double>(0.1, -0.2, 0.05);
  builder.add_frame("tip_marker", base.n_links() - 1, offset);
  builder.gravity(base.gravity());
  const Chain<double> m = builder.build();
  const int B = 23;
  test::StateBatch start = test::random_state_batch(m, B, 900, 1.0);
  RolloutOptions o;
  o.steps = 9;
  o.record_every = 2;
  o.integrator = Integrator::kRk4;
  o.record_frames = {m.find_frame("table"), m.find_frame("drill_tip"), m.find_frame("tip_marker")};
  for (int f : o.record_frames) ASSERT_GE(f, 0);
  const double tol = 1e-13 * (1 + m.n_links());
  for (bool use_simd : {true, false}) {
    SCOPED_TRACE(use_simd ? "simd" : "reference");
    o.use_simd = use_simd;
    const RolloutResult r = rollout(m, B, start.q.data(), start.v.data(), Controls{}, o);
    EXPECT_EQ(r.failures(), 0);
    const Expected e = compare_with_core(m, o, r);
    EXPECT_LE(e.worst_pose, use_simd ? tol : 0.0);
    EXPECT_LE(e.worst_velocity, use_simd ? tol : 0.0);
  }
}

// A rollout that stops — cancelled (block by block, on 1 and 2 threads) or by
// a callback's exception (step by step) — leaves every record it took with
// its frames (those still to come from a next step are computed from the
// record) and the records it did not take untouched.
TEST(RolloutFrames, StoppedRolloutsKeepTheFramesOfEveryRecordTaken) {
  PandaRollout s;
  s.o.steps = 10;
  s.o.record_every = 1;
  const std::size_t R = 10, F = 3, B = static_cast<std::size_t>(s.B);
  const double tol = 1e-13 * (1 + s.m.n_links());
  for (int variant = 0; variant < 3; ++variant) {
    SCOPED_TRACE(variant == 2 ? "callback throws"
                              : "cancelled, threads " + std::to_string(variant + 1));
    std::atomic<bool> cancel{false};
    RolloutOptions o = s.o;
    Controls c;
    if (variant < 2) {
      o.parallel.threads = variant + 1;
      o.cancel = &cancel;
      o.progress = [&cancel](int steps) {
        if (steps == 3) cancel = true;
      };
    } else {
      c.callback = [](const BatchView& view) {
        if (view.step == 4) throw std::runtime_error("stop");
      };
    }
    const double nan = std::nan("");
    std::vector<double> q(B * R * 7, nan), v(B * R * 7, nan), poses(B * R * F * 7, nan),
        velocities(B * R * F * 6, nan);
    std::vector<std::int32_t> failure(B), failed_step(B), limits(B), saturated(B);
    const RolloutBuffers out{q.data(),         v.data(),           poses.data(),
                             failure.data(),   failed_step.data(), limits.data(),
                             saturated.data(), velocities.data()};
    EXPECT_ANY_THROW(rollout(s.m, s.B, s.q.data(), s.v.data(), c, o, out));
    // every record taken has its frames; one not taken has none
    std::size_t taken = 0;
    for (std::size_t rec = 0; rec < B * R; ++rec) {
      const bool has_state = !std::isnan(q[rec * 7]);
      taken += has_state;
      for (std::size_t k = 0; k < F * 7; ++k)
        ASSERT_EQ(std::isnan(poses[rec * F * 7 + k]), !has_state) << "record " << rec;
    }
    EXPECT_GT(taken, 0u);
    EXPECT_LT(taken, B * R);
    // and those frames are the recorded state's
    Workspace<double> ws(s.m);
    double worst = 0;
    for (std::size_t rec = 0; rec < B * R; ++rec) {
      if (std::isnan(q[rec * 7])) continue;
      const VecX<double> qr = Eigen::Map<const VecX<double>>(q.data() + rec * 7, 7);
      const VecX<double> vr = Eigen::Map<const VecX<double>>(v.data() + rec * 7, 7);
      forward_kinematics(s.m, ws, qr);
      velocities_and_coriolis(s.m, ws, qr, vr);
      for (std::size_t f = 0; f < F; ++f) {
        const int index = s.o.record_frames[f];
        const Transform<double> X = frame_pose(s.m, ws, index);
        for (int k = 0; k < 3; ++k)
          worst = std::max(
              worst, std::abs(poses[(rec * F + f) * 7 + static_cast<std::size_t>(k)] - X.p[k]));
        const Frame<double>& fr = s.m.frames()[static_cast<std::size_t>(index)];
        const Vec6<double> V = fr.link < 0
                                   ? Vec6<double>::Zero()
                                   : fr.X.motion_to_child(ws.V[static_cast<std::size_t>(fr.link)]);
        for (int k = 0; k < 6; ++k)
          worst = std::max(
              worst, std::abs(velocities[(rec * F + f) * 6 + static_cast<std::size_t>(k)] - V[k]) /
                         (1 + V.norm()));
      }
    }
    EXPECT_LE(worst, tol);
  }
}

}  // namespace
}  // namespace soadyn
