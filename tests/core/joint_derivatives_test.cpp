// The joint-level derivatives (core/joint_derivatives.hpp) against central
// differences of the joint functions they differentiate (core/joint.hpp), for
// every joint type: the tangent-space convention X_J(θ ⊕ δ) = X_J(θ) Exp(H* δ),
// the universal joint's θ-dependent H* and Ḣ*β, and the Jacobians of θ ⊕ w.
#include "core/joint_derivatives.hpp"

#include <random>
#include <string>

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include "core/joint.hpp"
#include "tests/support/derivatives_test_support.hpp"
#include "tests/support/joint_type_param.hpp"
#include "tests/support/matchers.hpp"

namespace soadyn::test {
namespace {

using LD = long double;
using VecLD = VecX<LD>;

Joint<LD> make_joint(JointType type, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Joint<LD> j;
  j.type = type;
  j.nq = config_size(type);
  j.nv = velocity_size(type);
  j.axis = Vec3<LD>(u(rng), u(rng), u(rng)).normalized();
  j.axis2 = j.axis.cross(Vec3<LD>(u(rng), u(rng), u(rng))).normalized();
  return j;
}

// A configuration (unit quaternions) and a tangent vector of size r_v, entries scaled by `scale`.
void random_state(const Joint<LD>& j, std::mt19937_64& rng, double scale, VecLD& q, VecLD& w) {
  std::uniform_real_distribution<double> u(-1, 1);
  q.resize(j.nq);
  w.resize(j.nv);
  for (int k = 0; k < j.nq; ++k) q[k] = 2 * u(rng);
  const int quat = j.type == JointType::kSpherical ? 0 : j.type == JointType::kFree ? 3 : -1;
  if (quat >= 0) q.segment<4>(quat).normalize();
  for (int k = 0; k < j.nv; ++k) w[k] = scale * u(rng);
}

VecLD plus(const Joint<LD>& j, const VecLD& q, const VecLD& w, LD t = 1) {
  VecLD out(j.nq);
  integrate_configuration(j, q.data(), w.data(), t, out.data());
  return out;
}

VecLD between(const Joint<LD>& j, const VecLD& q0, const VecLD& q1) {
  return joint_difference<LD>(j, q0.data(), q1.data());
}

// Central differences in long double, h = 1e-7: truncation h²/6·|f‴| ~ 1e-15 and
// rounding ε_ld/h ~ 1e-12 for these O(1) functions; the derivatives are
// compared at 1e-9, while a wrong sign, frame or column is O(1).
constexpr LD kH = 1e-7L;
constexpr double kTol = 1e-9;

class JointDerivativesTest : public ::testing::TestWithParam<JointType> {};

TEST_P(JointDerivativesTest, TangentDirectionMovesTheChildFrameByHTimesDelta) {
  std::mt19937_64 rng(11);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Joint<LD> j = make_joint(GetParam(), rng);
    VecLD q, w;
    random_state(j, rng, 1.0, q, w);
    const Transform<LD> X = joint_transform(j, q.data());
    const JointMatrix<LD> H = joint_matrix(j, q.data());
    for (int c = 0; c < j.nv; ++c) {
      VecLD e = VecLD::Zero(j.nv);
      e[c] = 1;
      const Transform<LD> Xp = joint_transform(j, plus(j, q, e, kH).data());
      const Transform<LD> Xm = joint_transform(j, plus(j, q, e, -kH).data());
      // The child-frame twist of X_J along θ ⊕ t e_c at t = 0: [vee(Rᵀ Ṙ); Rᵀ ṗ].
      const Mat3<LD> W = X.R.transpose() * (Xp.R - Xm.R) / (2 * kH);
      const Vec6<LD> twist =
          spatial<LD>(LD(0.5) * Vec3<LD>(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1)),
                      X.R.transpose() * (Xp.p - Xm.p) / (2 * kH));
      EXPECT_TRUE(is_near(twist, H.col(c).eval(), 0, kTol)) << "column " << c;
    }
  }
}

TEST_P(JointDerivativesTest, JointMatrixAndRateTermDerivativesMatchDifferences) {
  std::mt19937_64 rng(12);
  for (int trial = 0; trial < 10; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Joint<LD> j = make_joint(GetParam(), rng);
    VecLD q, v;
    random_state(j, rng, 2.0, q, v);
    JointMatrix<LD> dc_dq, dc_dv;
    joint_rate_term_derivatives(j, q.data(), v.data(), dc_dq, dc_dv);
    for (int c = 0; c < j.nv; ++c) {
      VecLD e = VecLD::Zero(j.nv);
      e[c] = 1;
      const VecLD qp = plus(j, q, e, kH), qm = plus(j, q, e, -kH);
      const JointMatrix<LD> dH =
          (joint_matrix(j, qp.data()) - joint_matrix(j, qm.data())) / (2 * kH);
      EXPECT_TRUE(is_near(joint_matrix_derivative(j, q.data(), c), dH, 0, kTol)) << c;
      const Vec6<LD> dc = (joint_matrix_rate_times_velocity(j, qp.data(), v.data()) -
                           joint_matrix_rate_times_velocity(j, qm.data(), v.data())) /
                          (2 * kH);
      EXPECT_TRUE(is_near(dc_dq.col(c).eval(), dc, 0, kTol)) << c;
      VecLD vp = v, vm = v;
      vp[c] += kH;
      vm[c] -= kH;
      const Vec6<LD> dcv = (joint_matrix_rate_times_velocity(j, q.data(), vp.data()) -
                            joint_matrix_rate_times_velocity(j, q.data(), vm.data())) /
                           (2 * kH);
      EXPECT_TRUE(is_near(dc_dv.col(c).eval(), dcv, 0, kTol)) << c;
    }
    EXPECT_EQ(joint_matrix_varies(j.type), j.type == JointType::kUniversal);
  }
}

// (q ⊕ δ) ⊕ w ≈ q' ⊕ Jq δ and q ⊕ (w + δw) ≈ q' ⊕ Jw δw, at rotations from 0
// through the series' switch (|w| = 1) to 3 rad.
TEST_P(JointDerivativesTest, IntegrateJacobiansMatchDifferences) {
  std::mt19937_64 rng(13);
  for (double scale : {0.0, 1e-6, 0.02, 0.9, 1.1, 3.0}) {
    for (int trial = 0; trial < 6; ++trial) {
      SCOPED_TRACE("scale " + std::to_string(scale) + " trial " + std::to_string(trial));
      const Joint<LD> j = make_joint(GetParam(), rng);
      VecLD q, w;
      random_state(j, rng, scale, q, w);
      if (scale == 0.0) w.setZero();
      SmallMat<LD> Jq, Jw;
      integrate_configuration_jacobians(j, w.data(), Jq, Jw);
      const VecLD q_next = plus(j, q, w);
      MatX<LD> Jq_fd(j.nv, j.nv), Jw_fd(j.nv, j.nv);
      for (int c = 0; c < j.nv; ++c) {
        VecLD e = VecLD::Zero(j.nv);
        e[c] = 1;
        Jq_fd.col(c) = (between(j, q_next, plus(j, plus(j, q, e, kH), w)) -
                        between(j, q_next, plus(j, plus(j, q, e, -kH), w))) /
                       (2 * kH);
        Jw_fd.col(c) = (between(j, q_next, plus(j, q, VecLD(w + kH * e))) -
                        between(j, q_next, plus(j, q, VecLD(w - kH * e)))) /
                       (2 * kH);
      }
      EXPECT_TRUE(is_near(MatX<LD>(Jq), Jq_fd, 0, kTol));
      EXPECT_TRUE(is_near(MatX<LD>(Jw), Jw_fd, 0, kTol));
    }
  }
}

INSTANTIATE_TEST_SUITE_P(AllJointTypes, JointDerivativesTest,
                         ::testing::ValuesIn(all_joint_types()), joint_type_param_name);

// The three precisions evaluate the same series and closed forms.
TEST(JointDerivatives, FloatAndDoubleAgreeWithLongDouble) {
  std::mt19937_64 rng(14);
  for (JointType type : all_joint_types()) {
    for (double scale : {1e-3, 0.5, 2.0}) {
      SCOPED_TRACE(std::string(joint_type_name(type)) + " scale " + std::to_string(scale));
      const Joint<LD> j = make_joint(type, rng);
      VecLD q, w;
      random_state(j, rng, scale, q, w);
      SmallMat<LD> Jq, Jw;
      integrate_configuration_jacobians(j, w.data(), Jq, Jw);
      const VecX<double> wd = w.cast<double>();
      const VecX<float> wf = w.cast<float>();
      SmallMat<double> Jqd, Jwd;
      SmallMat<float> Jqf, Jwf;
      integrate_configuration_jacobians(j.cast<double>(), wd.data(), Jqd, Jwd);
      integrate_configuration_jacobians(j.cast<float>(), wf.data(), Jqf, Jwf);
      // O(1) entries from a few products: ≤ 100 ε of each precision.
      EXPECT_TRUE(is_near(Jwd, Jw, 0, 100 * kEps<double>));
      EXPECT_TRUE(is_near(Jqd, Jq, 0, 100 * kEps<double>));
      EXPECT_TRUE(is_near(Jwf, Jw, 0, 100 * kEps<float>));
      EXPECT_TRUE(is_near(Jqf, Jq, 0, 100 * kEps<float>));
    }
  }
}

}  // namespace
}  // namespace soadyn::test
