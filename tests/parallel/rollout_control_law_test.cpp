// The control law inside the rollout (parallel/control_law.hpp), checked
// against τ computed by hand from the scalar reference algorithms (core/rnea,
// core/aba, core/joint difference_configuration), not by the law's own code.
#include <cmath>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/aba.hpp"
#include "core/error.hpp"
#include "core/joint.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "io/model_file.hpp"
#include "parallel/rollout.hpp"
#include "tests/support/state_batch.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn {
namespace {

Chain<double> panda() {
  return load_model(test::model_path("panda.urdf"));
}

using test::random_state_batch;
using test::StateBatch;

std::string message_of(const Chain<double>& m, const StateBatch& b, int B, const Controls& c,
                       const RolloutOptions& o) {
  try {
    rollout(m, B, b.q.data(), b.v.data(), c, o);
  } catch (const InputError& e) {
    return e.what();
  }
  return "no error";
}

// One semi-implicit step with every term of the law, each in a different
// layout, against v1 = v + dt·aba(q, v, sat(τ) − d∘v) by hand.
TEST(RolloutControlLaw, EveryTermTogetherMatchesTheLawByHand) {
  const Chain<double> m = panda();
  const int B = 5, T = 2, n = 7;
  const StateBatch b = random_state_batch(m, B, 3, 1.0);
  std::vector<double> u_ff(B * T * n), q_ref(B * n), v_ref(n), kp(B * n), kd(n);
  for (size_t i = 0; i < u_ff.size(); ++i) u_ff[i] = 0.5 * std::sin(double(i));
  for (size_t i = 0; i < q_ref.size(); ++i) q_ref[i] = b.q[i] + 0.1 * std::cos(double(i));
  for (size_t i = 0; i < v_ref.size(); ++i) v_ref[i] = 0.2 - 0.05 * double(i);
  for (size_t i = 0; i < kp.size(); ++i) kp[i] = 20.0 + double(i % 11);
  for (size_t i = 0; i < kd.size(); ++i) kd[i] = 2.0 + double(i);
  kp[3 * n + 1] = 2000;  // state 3, joint 1: 2000·0.1 rad ≫ 87 N·m, saturated
  Controls c;
  c.law.u_ff = {u_ff.data(), Signal::Shape::kPerSampleStep};
  c.law.q_ref = {q_ref.data(), Signal::Shape::kPerSample};
  c.law.v_ref = {v_ref.data()};
  c.law.kp = {kp.data(), Signal::Shape::kPerSample};
  c.law.kd = {kd.data()};
  c.law.gravity_compensation = true;
  for (bool simd : {false, true}) {
    SCOPED_TRACE(simd ? "simd" : "reference");
    RolloutOptions o;
    o.dt = 1e-3;
    o.steps = T;  // records after steps 1 and 2; the first is checked
    o.use_simd = simd;
    const RolloutResult r = rollout(m, B, b.q.data(), b.v.data(), c, o);
    Workspace<double> ws(m);
    for (int s = 0; s < B; ++s) {
      const Eigen::Map<const VecX<double>> q(b.q.data() + n * s, n), v(b.v.data() + n * s, n);
      VecX<double> g(n), tau(n), qdd(n);
      rnea(m, ws, q, VecX<double>::Zero(n), VecX<double>::Zero(n), g);
      bool clipped = false;
      for (int j = 0; j < n; ++j) {
        const double t = u_ff[size_t((s * T + 0) * n + j)] +
                         kp[size_t(s * n + j)] * (q_ref[size_t(s * n + j)] - q[j]) +
                         kd[size_t(j)] * (v_ref[size_t(j)] - v[j]) + g[j];
        const double e = m.effort_limit()[j];
        tau[j] = std::clamp(t, -e, e);
        clipped |= tau[j] != t;
      }
      EXPECT_GE(r.saturated_steps[size_t(s)], clipped ? 1 : 0) << "state " << s;
      aba(m, ws, q, v, VecX<double>(tau - m.damping().cwiseProduct(v)), qdd);
      // The batched kernels differ from the scalar ones by rounding (~1e-15
      // relative on β̇ of order 10–100 rad/s² here, times dt).
      for (int j = 0; j < n; ++j)
        EXPECT_NEAR(r.v[size_t(s * T * n + j)], v[j] + o.dt * qdd[j], 1e-12) << s << ", " << j;
    }
    EXPECT_GE(r.saturated_steps[3], 1);
  }
}

// Layouts (n), (B, n) and (B, T, n) of the same values give bitwise the same rollout.
TEST(RolloutControlLaw, SignalLayoutsAreInterchangeable) {
  const Chain<double> m = panda();
  const int B = 3, T = 20, n = 7;
  const StateBatch b = random_state_batch(m, B, 9, 0.5);
  const std::vector<double> ref = {0.1, -0.2, 0.3, -1.5, 0.2, 1.0, 0.4}, gain(n, 30.0);
  std::vector<double> ref_b, ref_bt, gain_b;
  for (int s = 0; s < B; ++s) {
    ref_b.insert(ref_b.end(), ref.begin(), ref.end());
    gain_b.insert(gain_b.end(), gain.begin(), gain.end());
    for (int t = 0; t < T; ++t) ref_bt.insert(ref_bt.end(), ref.begin(), ref.end());
  }
  RolloutOptions o;
  o.steps = T;
  Controls once;
  once.law.q_ref = {ref.data()};
  once.law.kp = {gain.data()};
  once.law.kd = {gain.data()};
  Controls per_sample = once, per_step = once;
  per_sample.law.q_ref = {ref_b.data(), Signal::Shape::kPerSample};
  per_sample.law.kp = {gain_b.data(), Signal::Shape::kPerSample};
  per_step.law.q_ref = {ref_bt.data(), Signal::Shape::kPerSampleStep};
  const RolloutResult a = rollout(m, B, b.q.data(), b.v.data(), once, o);
  EXPECT_EQ(rollout(m, B, b.q.data(), b.v.data(), per_sample, o).q, a.q);
  EXPECT_EQ(rollout(m, B, b.q.data(), b.v.data(), per_step, o).q, a.q);
}

// A huge constant torque is exactly the effort limit when saturated, and
// every step counts; with effort_limit off it is not.
TEST(RolloutControlLaw, EffortLimitClipsAndCountsEveryStep) {
  const Chain<double> m = panda();
  const int B = 2, T = 10, n = 7;
  const StateBatch b = random_state_batch(m, B, 5, 0.5);
  std::vector<double> big(B * T * n, 0.0), at_limit(B * T * n, 0.0);
  for (int t = 0; t < T; ++t) {
    big[size_t(t * n + 0)] = 1e4;
    at_limit[size_t(t * n + 0)] = m.effort_limit()[0];
  }
  RolloutOptions o;
  o.steps = T;
  Controls c;
  c.law.u_ff = {big.data(), Signal::Shape::kPerSampleStep};
  const RolloutResult clipped = rollout(m, B, b.q.data(), b.v.data(), c, o);
  EXPECT_EQ(clipped.saturated_steps, (std::vector<int>{T, 0}));
  Controls limit = c;
  limit.law.u_ff.data = at_limit.data();
  const RolloutResult exact = rollout(m, B, b.q.data(), b.v.data(), limit, o);
  EXPECT_EQ(clipped.q, exact.q);
  EXPECT_EQ(exact.saturated_steps, (std::vector<int>{0, 0}));
  c.law.effort_limit = false;
  const RolloutResult free = rollout(m, B, b.q.data(), b.v.data(), c, o);
  EXPECT_EQ(free.saturated_steps, (std::vector<int>{0, 0}));
  EXPECT_NE(free.q, clipped.q);
}

// Driving joint 0 against its upper limit: "clamp" holds it on the limit at
// rest or moving back, "ignore" lets it through; both count the steps.
TEST(RolloutControlLaw, ClampHoldsTheJointOnItsLimit) {
  const Chain<double> m = panda();
  const int T = 400, n = 7;
  std::vector<double> q0 = {2.8, 0.0, 0.0, -1.5, 0.0, 1.2, 0.0}, v0(n, 0.0);
  v0[0] = 1.0;
  RolloutOptions o;
  o.steps = T;
  const double hi = m.q_upper()[0];
  for (JointLimitMode mode : {JointLimitMode::kIgnore, JointLimitMode::kClamp}) {
    o.joint_limits = mode;
    const RolloutResult r = rollout(m, 1, q0.data(), v0.data(), Controls{}, o);
    double highest = -1e9;
    for (int k = 0; k < r.records; ++k) highest = std::max(highest, r.q[size_t(k * n)]);
    EXPECT_GT(r.limit_violations[0], 0);
    if (mode == JointLimitMode::kClamp) {
      EXPECT_EQ(highest, hi);
      // the velocity into the limit was zeroed where the joint sits on it
      for (int k = 0; k < r.records; ++k)
        if (r.q[size_t(k * n)] == hi) {
          EXPECT_LE(r.v[size_t(k * n)], 0.0) << "record " << k;
        }
    } else {
      EXPECT_GT(highest, hi);
    }
  }
}

// Quaternion joints: Kp ∘ (q_ref ⊖ q) − Kd ∘ v without gravity (a chain of
// spherical joints in zero gravity) settles on the reference rotation.
TEST(RolloutControlLaw, PdPullsSphericalJointsOntoTheReferenceRotation) {
  RandomChainOptions opt;
  opt.n_links = 3;
  opt.types = {JointType::kSpherical};
  const Chain<double> chain = random_chain(opt);
  const Chain<double> m = chain.with_gravity(Vec3<double>::Zero());
  const RandomState start = random_state(m, 1, 0.0), goal = random_state(m, 2, 0.0);
  const std::vector<double> kp(size_t(m.nv()), 5.0), kd(size_t(m.nv()), 2.0);
  Controls c;
  c.law.q_ref = {goal.q.data()};
  c.law.kp = {kp.data()};
  c.law.kd = {kd.data()};
  RolloutOptions o;
  o.dt = 1e-3;
  o.steps = 20000;
  o.record_every = 0;
  const VecX<double> v0 = VecX<double>::Zero(m.nv());
  const RolloutResult r = rollout(m, 1, start.q.data(), v0.data(), c, o);
  ASSERT_EQ(r.failures(), 0);
  double err = 0;
  for (const Link<double>& l : m.links()) {
    double dq[3];
    difference_configuration(l.joint, r.q.data() + l.joint.iq, goal.q.data() + l.joint.iq, dq);
    for (double d : dq) err = std::max(err, std::abs(d));
  }
  EXPECT_LT(err, 1e-3);  // 20 s of a critically-ish damped pull: transients gone
}

// Each thread carries its blocks through all steps: the law, saturation and
// clamping give bitwise the same trajectories and counters for any thread count.
TEST(RolloutControlLaw, ResultsAreBitwiseIdenticalForEveryThreadCount) {
  const Chain<double> m = panda();
  const int B = 203, T = 30, n = 7;  // 203: not a multiple of any block or lane width
  const StateBatch b = random_state_batch(m, B, 17, 1.0);
  std::vector<double> u(B * T * n), kp(B * n, 300.0), kd(n, 5.0);
  for (size_t i = 0; i < u.size(); ++i) u[i] = 40.0 * std::sin(0.7 * double(i));
  Controls c;
  c.law.u_ff = {u.data(), Signal::Shape::kPerSampleStep};
  c.law.q_ref = {b.q.data(), Signal::Shape::kPerSample};
  c.law.kp = {kp.data(), Signal::Shape::kPerSample};
  c.law.kd = {kd.data()};
  c.law.gravity_compensation = true;
  RolloutOptions o;
  o.steps = T;
  o.record_every = 7;
  o.joint_limits = JointLimitMode::kClamp;
  o.record_frames = {m.find_frame("panda_hand")};
  const RolloutResult base = rollout(m, B, b.q.data(), b.v.data(), c, o);
  int saturated = 0;
  for (int s : base.saturated_steps) saturated += s;
  EXPECT_GT(saturated, 0);  // the check covers the clipping too
  for (Backend backend : available_backends())
    for (int threads : {2, 3, 7}) {
      SCOPED_TRACE(std::string(backend_name(backend)) + " threads " + std::to_string(threads));
      o.parallel = {threads, backend};
      const RolloutResult r = rollout(m, B, b.q.data(), b.v.data(), c, o);
      EXPECT_EQ(r.q, base.q);
      EXPECT_EQ(r.v, base.v);
      EXPECT_EQ(r.frame_poses, base.frame_poses);
      EXPECT_EQ(r.saturated_steps, base.saturated_steps);
      EXPECT_EQ(r.limit_violations, base.limit_violations);
      EXPECT_EQ(r.failure, base.failure);
    }
}

TEST(RolloutControlLaw, BadLawsAreRefusedNamingArgumentAndIndex) {
  const Chain<double> m = panda();
  const int B = 2, n = 7;
  const StateBatch b = random_state_batch(m, B, 1, 0.5);
  RolloutOptions o;
  o.steps = 3;
  std::vector<double> q_ref(B * n, 0.0), kp(n, 10.0), kd(B * n, 1.0);
  Controls c;
  c.law.q_ref = {q_ref.data(), Signal::Shape::kPerSample};
  c.law.kp = {kp.data()};
  c.law.kd = {kd.data(), Signal::Shape::kPerSample};
  EXPECT_EQ(message_of(m, b, B, c, o), "no error");
  kp[3] = -1;
  EXPECT_EQ(message_of(m, b, B, c, o), "kp[3] = -1.000000 is negative (gains must be ≥ 0)");
  kp[3] = 10;
  q_ref[n + 2] = std::nan("");
  EXPECT_EQ(message_of(m, b, B, c, o), "q_ref[1, 2] is not finite");
  q_ref[n + 2] = 0;
  kd[n + 6] = std::numeric_limits<double>::infinity();
  EXPECT_EQ(message_of(m, b, B, c, o), "kd[1, 6] is not finite");
  kd[n + 6] = 1;
  Controls no_ref = c;
  no_ref.law.q_ref = {};
  EXPECT_EQ(message_of(m, b, B, no_ref, o), "kp needs q_ref (the configuration it pulls towards)");
  Controls v_only;
  v_only.law.v_ref = {kp.data()};
  EXPECT_EQ(message_of(m, b, B, v_only, o), "v_ref needs kd (the gain that pulls towards it)");
  EXPECT_THROW(parse_joint_limit_mode("wrap"), InputError);
  EXPECT_EQ(parse_joint_limit_mode("clamp"), JointLimitMode::kClamp);
}

}  // namespace
}  // namespace soadyn
