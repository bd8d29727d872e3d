#include "parallel/rollout.hpp"

#include <cmath>
#include <vector>

#include <gtest/gtest.h>

#include "core/aba.hpp"
#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "tests/support/state_batch.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn {
namespace {

Chain<double> panda() {
  return load_model(test::model_path("panda.urdf"));
}

// A Panda without joint damping: the energy tests need a conservative system.
Chain<double> undamped(const Chain<double>& m) {
  ChainBuilder<double> b(m.name());
  for (const Link<double>& l : m.links())
    b.add_link(l.name, l.joint_name, l.joint.type, l.X_tree, l.inertia, l.joint.axis);
  return b.gravity(m.gravity()).build();
}

using test::random_state_batch;
using test::StateBatch;

// Total energy ½ vᵀ𝔐v + Σ m g·(−c) of one state, from the reference algorithms.
double energy(const Chain<double>& m, const VecX<double>& q, const VecX<double>& v) {
  Workspace<double> ws(m);
  MatX<double> M(m.nv(), m.nv());
  crba(m, ws, q, M);
  forward_kinematics(m, ws, q);
  double potential = 0;
  for (int i = 0; i < m.n_links(); ++i) {
    const Vec3<double> c = ws.X_world[i].point_to_parent(m.link(i).inertia.com);
    potential -= m.link(i).inertia.mass * m.gravity().dot(c);
  }
  return 0.5 * v.dot(M * v) + potential;
}

double energy_drift(const Chain<double>& m, const StateBatch& b, Integrator integ, double dt,
                    int steps) {
  RolloutOptions o;
  o.dt = dt;
  o.steps = steps;
  o.integrator = integ;
  o.record_every = 0;
  const RolloutResult r = rollout(m, 1, b.q.data(), b.v.data(), Controls{}, o);
  const double e0 = energy(m, Eigen::Map<const VecX<double>>(b.q.data(), m.nq()),
                           Eigen::Map<const VecX<double>>(b.v.data(), m.nv()));
  const double e1 = energy(m, Eigen::Map<const VecX<double>>(r.q.data(), m.nq()),
                           Eigen::Map<const VecX<double>>(r.v.data(), m.nv()));
  return std::abs(e1 - e0);
}

TEST(Rollout, Rk4EnergyDriftShrinksLikeDtToTheFourth) {
  const Chain<double> m = undamped(panda());
  const StateBatch b = random_state_batch(m, 1, 5, 1.0);
  // Same horizon (0.5 s) at dt and dt/2: a fourth-order method's error falls ~16×.
  const double coarse = energy_drift(m, b, Integrator::kRk4, 2e-3, 250);
  const double fine = energy_drift(m, b, Integrator::kRk4, 1e-3, 500);
  SCOPED_TRACE("drift at 2e-3: " + std::to_string(coarse) + ", at 1e-3: " + std::to_string(fine));
  EXPECT_LT(coarse, 1e-4);
  EXPECT_GT(coarse / fine, 8.0);
}

// A rod pendulum (1 kg, 1 m) swinging about y under gravity: periodic, so a
// symplectic integrator's energy error must stay bounded while explicit
// Euler's grows.
Chain<double> pendulum() {
  RigidInertia<double> rod{1.0, Vec3<double>(0, 0, -0.5),
                           Vec3<double>(1.0 / 12, 1.0 / 12, 1e-4).asDiagonal()};
  return ChainBuilder<double>("pendulum")
      .add_link("rod", "hinge", JointType::kRevolute, Transform<double>{}, rod,
                Vec3<double>::UnitY())
      .build();
}

// Largest |E(t) − E(0)| over the first and the second half of the records.
std::pair<double, double> energy_error_halves(const Chain<double>& m, Integrator integ, double dt,
                                              int steps) {
  const std::vector<double> q0 = {1.0}, v0 = {0.0};
  RolloutOptions o;
  o.dt = dt;
  o.steps = steps;
  o.integrator = integ;
  o.record_every = 10;
  const RolloutResult r = rollout(m, 1, q0.data(), v0.data(), Controls{}, o);
  const double e0 = energy(m, VecX<double>::Constant(1, 1.0), VecX<double>::Zero(1));
  double first = 0, second = 0;
  for (int k = 0; k < r.records; ++k) {
    const double e = std::abs(
        energy(m, VecX<double>::Constant(1, r.q[k]), VecX<double>::Constant(1, r.v[k])) - e0);
    (2 * k < r.records ? first : second) = std::max(2 * k < r.records ? first : second, e);
  }
  return {first, second};
}

TEST(Rollout, SemiImplicitEulerEnergyStaysBoundedOverTenThousandSteps) {
  const Chain<double> m = pendulum();
  // 10⁴ steps of 1 ms: about five periods.
  const auto [si_first, si_second] =
      energy_error_halves(m, Integrator::kSemiImplicitEuler, 1e-3, 10000);
  SCOPED_TRACE("semi-implicit: " + std::to_string(si_first) + " then " + std::to_string(si_second));
  // Bounded oscillation of amplitude O(dt): E(0) ≈ 2.66 J here.
  EXPECT_LT(si_second, 1e-2);
  EXPECT_LT(si_second, 1.5 * si_first);
  // Explicit Euler gains energy every period.
  const auto [ee_first, ee_second] =
      energy_error_halves(m, Integrator::kExplicitEuler, 1e-3, 10000);
  SCOPED_TRACE("explicit: " + std::to_string(ee_first) + " then " + std::to_string(ee_second));
  EXPECT_GT(ee_second, 1.5 * ee_first);
  EXPECT_GT(ee_second, 10 * si_second);
}

TEST(Rollout, OneSemiImplicitStepMatchesTheReferenceByHand) {
  const Chain<double> m = panda();
  const StateBatch b = random_state_batch(m, 3, 21, 1.0);
  std::vector<double> tau(3 * 1 * 7);
  for (size_t i = 0; i < tau.size(); ++i) tau[i] = 0.1 * double(i % 7) - 0.2;
  RolloutOptions o;
  o.dt = 1e-3;
  o.steps = 1;
  o.use_simd = false;
  Controls c;
  c.law.u_ff = {tau.data(), Signal::Shape::kPerSampleStep};
  const RolloutResult r = rollout(m, 3, b.q.data(), b.v.data(), c, o);
  Workspace<double> ws(m);
  for (int i = 0; i < 3; ++i) {
    const Eigen::Map<const VecX<double>> q(b.q.data() + 7 * i, 7), v(b.v.data() + 7 * i, 7);
    const VecX<double> t =
        Eigen::Map<const VecX<double>>(tau.data() + 7 * i, 7) - m.damping().cwiseProduct(v);
    VecX<double> qdd(7);
    aba(m, ws, q, v, t, qdd);
    const VecX<double> v1 = v + o.dt * qdd;
    const VecX<double> q1 = q + o.dt * v1;
    for (int j = 0; j < 7; ++j) {
      EXPECT_NEAR(r.v[7 * i + j], v1[j], 1e-14 * (1 + std::abs(v1[j])));
      EXPECT_NEAR(r.q[7 * i + j], q1[j], 1e-14 * (1 + std::abs(q1[j])));
    }
  }
}

TEST(Rollout, ResultsAreBitwiseIdenticalForEveryThreadCountAndBackend) {
  const Chain<double> m = panda();
  const int B = 203;  // not a multiple of any block or lane width
  const StateBatch b = random_state_batch(m, B, 100, 1.0);
  RolloutOptions o;
  o.steps = 20;
  o.integrator = Integrator::kRk4;
  o.record_every = 5;
  o.record_frames = {m.find_frame("panda_hand")};
  const RolloutResult base = rollout(m, B, b.q.data(), b.v.data(), Controls{}, o);
  for (Backend backend : available_backends()) {
    for (int threads : {1, 2, 3, 7}) {
      SCOPED_TRACE(std::string(backend_name(backend)) + " threads " + std::to_string(threads));
      o.parallel = {threads, backend};
      const RolloutResult r = rollout(m, B, b.q.data(), b.v.data(), Controls{}, o);
      EXPECT_EQ(r.q, base.q);
      EXPECT_EQ(r.v, base.v);
      EXPECT_EQ(r.frame_poses, base.frame_poses);
      EXPECT_EQ(r.frame_velocities, base.frame_velocities);
    }
  }
}

TEST(Rollout, PdControllerWithGravityCompensationHoldsASetpoint) {
  const Chain<double> m = panda();
  const std::vector<double> q_ref = {0.3, -0.5, 0.2, -1.8, 0.1, 1.4, 0.6};
  // Gains per joint, from stiff shoulder to light wrist; kd·dt / inertia stays
  // well below 2 so the explicit damping is stable at dt = 1 ms.
  const std::vector<double> kp = {400, 400, 400, 400, 100, 100, 50};
  const std::vector<double> kd = {40, 40, 40, 40, 5, 5, 2};
  std::vector<double> q0 = {0.0, 0.0, 0.0, -1.5, 0.0, 1.2, 0.0}, v0(7, 0.0);
  RolloutOptions o;
  o.dt = 1e-3;
  o.steps = 3000;
  o.record_every = 0;
  Controls c;
  c.law.q_ref = {q_ref.data()};
  c.law.kp = {kp.data()};
  c.law.kd = {kd.data()};
  c.law.gravity_compensation = true;
  const RolloutResult r = rollout(m, 1, q0.data(), v0.data(), c, o);
  for (int j = 0; j < 7; ++j)
    EXPECT_NEAR(r.q[static_cast<size_t>(j)], q_ref[static_cast<size_t>(j)], 2e-3) << "joint " << j;
  // Without gravity compensation the arm sags away from the setpoint.
  c.law.gravity_compensation = false;
  const RolloutResult sag = rollout(m, 1, q0.data(), v0.data(), c, o);
  double err = 0;
  for (int j = 0; j < 7; ++j)
    err = std::max(err, std::abs(sag.q[static_cast<size_t>(j)] - q_ref[static_cast<size_t>(j)]));
  EXPECT_GT(err, 1e-2);
}

TEST(Rollout, ADivergingTrajectoryIsFlaggedAndTheOthersAreUnaffected) {
  const Chain<double> m = panda();
  const int B = 5, T = 200;
  const StateBatch b = random_state_batch(m, B, 7, 0.5);
  std::vector<double> tau(static_cast<size_t>(B * T * 7), 0.0);
  for (int t = 0; t < T; ++t)
    tau[static_cast<size_t>((2 * T + t) * 7 + 6)] = 1e9;  // trajectory 2, last joint
  RolloutOptions o;
  o.steps = T;
  o.record_every = 0;
  Controls c;
  c.law.u_ff = {tau.data(), Signal::Shape::kPerSampleStep};
  c.law.effort_limit = false;  // the 1e9 N·m must reach the dynamics
  const RolloutResult r = rollout(m, B, b.q.data(), b.v.data(), c, o);
  EXPECT_EQ(r.failures(), 1);
  EXPECT_NE(r.failure[2], Failure::kNone);
  EXPECT_GT(r.failed_step[2], 0);
  EXPECT_LE(r.failed_step[2], T);
  // The same batch without the bad torque gives the same other trajectories, bitwise.
  std::fill(tau.begin(), tau.end(), 0.0);
  const RolloutResult clean = rollout(m, B, b.q.data(), b.v.data(), c, o);
  for (int i : {0, 1, 3, 4})
    for (int j = 0; j < 7; ++j)
      EXPECT_EQ(r.q[static_cast<size_t>(7 * i + j)], clean.q[static_cast<size_t>(7 * i + j)]);
  // Its recorded state is its last finite one.
  for (int j = 0; j < 7; ++j) EXPECT_TRUE(std::isfinite(r.q[static_cast<size_t>(14 + j)]));
}

TEST(Rollout, RecordEveryKeepsTheRequestedStepsAndTheFinalStateAgrees) {
  const Chain<double> m = panda();
  const StateBatch b = random_state_batch(m, 4, 3, 1.0);
  RolloutOptions o;
  o.steps = 10;
  o.record_every = 3;
  const RolloutResult every3 = rollout(m, 4, b.q.data(), b.v.data(), Controls{}, o);
  // ⌈10/3⌉ = 4 records: every third step and the final one.
  EXPECT_EQ(every3.recorded_steps, (std::vector<int>{3, 6, 9, 10}));
  o.record_every = 1;
  const RolloutResult every1 = rollout(m, 4, b.q.data(), b.v.data(), Controls{}, o);
  ASSERT_EQ(every1.records, 10);
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 7; ++j)
      for (int k = 0; k < 4; ++k)
        EXPECT_EQ(every3.q[static_cast<size_t>((i * 4 + k) * 7 + j)],
                  every1.q[static_cast<size_t>((i * 10 + every3.recorded_steps[k] - 1) * 7 + j)]);
  o.record_every = 0;
  const RolloutResult last = rollout(m, 4, b.q.data(), b.v.data(), Controls{}, o);
  EXPECT_EQ(last.recorded_steps, (std::vector<int>{10}));
  for (int i = 0; i < 4; ++i)
    for (int j = 0; j < 7; ++j)
      EXPECT_EQ(last.q[static_cast<size_t>(i * 7 + j)],
                every1.q[static_cast<size_t>((i * 10 + 9) * 7 + j)]);
}

TEST(Rollout, TheCallbackSeesTheWholeBatchEveryStep) {
  const Chain<double> m = panda();
  const StateBatch b = random_state_batch(m, 6, 11, 0.2);
  int calls = 0;
  Controls c;
  c.callback = [&](const BatchView& view) {
    EXPECT_EQ(view.step, calls);
    EXPECT_EQ(view.batch, 6);
    for (int i = 0; i < view.batch * view.nv; ++i) view.tau[i] = -10.0 * view.v[i];
    ++calls;
  };
  RolloutOptions o;
  o.steps = 50;
  const RolloutResult r = rollout(m, 6, b.q.data(), b.v.data(), c, o);
  EXPECT_EQ(calls, 50);
  EXPECT_EQ(r.failures(), 0);
}

TEST(Rollout, Float32FollowsFloat64OnAShortHorizon) {
  const Chain<double> m = panda();
  const StateBatch b = random_state_batch(m, 8, 31, 1.0);
  RolloutOptions o;
  o.steps = 100;
  o.record_every = 0;
  const RolloutResult r64 = rollout(m, 8, b.q.data(), b.v.data(), Controls{}, o);
  o.precision = Precision::kF32;
  const RolloutResult r32 = rollout(m, 8, b.q.data(), b.v.data(), Controls{}, o);
  // float's 6e-8 unit roundoff, amplified by 100 steps of a chaotic arm, stays
  // far below 1e-3 rad over 0.1 s.
  for (size_t i = 0; i < r64.q.size(); ++i) EXPECT_NEAR(r32.q[i], r64.q[i], 1e-3);
}

TEST(Rollout, SimdAndReferencePathsAgreeStepByStep) {
  const Chain<double> m = panda();
  const int B = 37;
  const StateBatch b = random_state_batch(m, B, 41, 1.0);
  for (Integrator integ : {Integrator::kSemiImplicitEuler, Integrator::kRk4}) {
    SCOPED_TRACE(std::string(integrator_name(integ)));
    RolloutOptions o;
    o.steps = 50;
    o.integrator = integ;
    o.use_simd = false;
    const RolloutResult ref = rollout(m, B, b.q.data(), b.v.data(), Controls{}, o);
    o.use_simd = true;
    const RolloutResult fast = rollout(m, B, b.q.data(), b.v.data(), Controls{}, o);
    EXPECT_STRNE(fast.engine, "reference");
    // The kernels differ from the reference only by rounding (other frames,
    // FMA): ~1e-15 per step, grown by 50 steps of a chaotic arm — 1e-11 is
    // three orders of magnitude of margin.
    for (size_t i = 0; i < ref.q.size(); ++i) {
      ASSERT_NEAR(fast.q[i], ref.q[i], 1e-11 * (1 + std::abs(ref.q[i]))) << "entry " << i;
      ASSERT_NEAR(fast.v[i], ref.v[i], 1e-11 * (1 + std::abs(ref.v[i]))) << "entry " << i;
    }
  }
}

TEST(Rollout, BadArgumentsGetClearErrors) {
  const Chain<double> m = panda();
  const StateBatch b = random_state_batch(m, 2, 1, 1.0);
  RolloutOptions o;
  o.dt = 0;
  EXPECT_THROW(rollout(m, 2, b.q.data(), b.v.data(), Controls{}, o), InputError);
  o.dt = std::nan("");
  EXPECT_THROW(rollout(m, 2, b.q.data(), b.v.data(), Controls{}, o), InputError);
  o.dt = 1e-3;
  o.steps = 0;
  EXPECT_THROW(rollout(m, 2, b.q.data(), b.v.data(), Controls{}, o), InputError);
  o.steps = 1;
  EXPECT_THROW(rollout(m, 0, b.q.data(), b.v.data(), Controls{}, o), InputError);
  o.record_every = 2;  // more than the steps: no step would be the k-th
  EXPECT_THROW(rollout(m, 2, b.q.data(), b.v.data(), Controls{}, o), InputError);
  o.record_every = 1;
  std::vector<double> q = b.q;
  q[3] = std::numeric_limits<double>::infinity();
  try {
    rollout(m, 2, q.data(), b.v.data(), Controls{}, o);
    FAIL() << "expected an error";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "q0[0, 3] is not finite");
  }
}

}  // namespace
}  // namespace soadyn
