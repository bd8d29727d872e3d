// Joints: the joint matrix H*(k), its rate term Ḣ*(k)β(k), the configuration
// update q ⊕ v·dt and the joint transform X_J(θ) must describe one and the same
// motion, for every joint type. Checked by differentiating X_J numerically
// along the path t ↦ q ⊕ v·t.
#include <array>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/joint.hpp"
#include "tests/support/joint_type_param.hpp"
#include "tests/support/matchers.hpp"

namespace soadyn::test {
namespace {

// Every row of the joint-type table (core/joint_traits.hpp): a new type is tested here.
const std::array<JointType, kJointTypeCount> kAllTypes = all_joint_types();

Joint<double> make_joint(JointType type, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Joint<double> j;
  j.type = type;
  j.nq = config_size(type);
  j.nv = velocity_size(type);
  j.axis = Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
  j.axis2 = j.axis.cross(Eigen::Vector3d(u(rng), u(rng), u(rng))).normalized();
  return j;
}

// A random configuration (unit quaternions where the joint has one) and velocity.
void random_joint_state(const Joint<double>& j, std::mt19937_64& rng, Eigen::VectorXd& q,
                        Eigen::VectorXd& v) {
  std::uniform_real_distribution<double> u(-1, 1);
  q.resize(j.nq);
  v.resize(j.nv);
  for (int k = 0; k < j.nq; ++k) q[k] = 2 * u(rng);
  const int quat = j.traits().quaternion_at;
  if (quat >= 0) q.segment<4>(quat).normalize();
  for (int k = 0; k < j.nv; ++k) v[k] = 2 * u(rng);
}

Transform<double> transform_at(const Joint<double>& j, const Eigen::VectorXd& q,
                               const Eigen::VectorXd& v, double t) {
  Eigen::VectorXd qt(j.nq);
  integrate_configuration(j, q.data(), v.data(), t, qt.data());
  return joint_transform(j, qt.data());
}

Eigen::Vector3d vee(const Eigen::Matrix3d& W) {
  return 0.5 * Eigen::Vector3d(W(2, 1) - W(1, 2), W(0, 2) - W(2, 0), W(1, 0) - W(0, 1));
}

// Central differences with h = 1e-5: truncation ≈ h²/6·|third derivative| ≈ 1e-10
// for the O(1) rates here, rounding ≈ ε/h ≈ 2e-11; 1e-8 bounds both with margin,
// while a wrong column, frame or sign in H* is O(1).
constexpr double kH = 1e-5;
constexpr double kFdTol = 1e-8;

class JointTypeTest : public ::testing::TestWithParam<JointType> {};

// ΔV = H*(k) β(k) is the velocity of the child frame relative to the joint
// frame, in the child frame: ω = vee(Rᵀ Ṙ), v = Rᵀ ṗ.
TEST_P(JointTypeTest, JointMatrixIsTheDerivativeOfTheJointTransform) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Joint<double> j = make_joint(GetParam(), rng);
    Eigen::VectorXd q, v;
    random_joint_state(j, rng, q, v);
    const Transform<double> X0 = joint_transform(j, q.data());
    const Transform<double> Xp = transform_at(j, q, v, kH);
    const Transform<double> Xm = transform_at(j, q, v, -kH);
    Vec6<double> expected;
    expected << vee(X0.R.transpose() * (Xp.R - Xm.R) / (2 * kH)),
        X0.R.transpose() * (Xp.p - Xm.p) / (2 * kH);
    const JointMatrix<double> H = joint_matrix(j, q.data());
    ASSERT_EQ(H.cols(), j.nv);
    EXPECT_TRUE(is_near(H * v, expected, 0, kFdTol));
  }
}

TEST_P(JointTypeTest, RateTermIsTheDerivativeOfTheJointMatrix) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Joint<double> j = make_joint(GetParam(), rng);
    Eigen::VectorXd q, v, qp(j.nq), qm(j.nq);
    random_joint_state(j, rng, q, v);
    integrate_configuration(j, q.data(), v.data(), kH, qp.data());
    integrate_configuration(j, q.data(), v.data(), -kH, qm.data());
    const Vec6<double> expected =
        (joint_matrix(j, qp.data()) - joint_matrix(j, qm.data())) * v / (2 * kH);
    EXPECT_TRUE(
        is_near(joint_matrix_rate_times_velocity(j, q.data(), v.data()), expected, 0, kFdTol));
  }
}

// Constant-velocity motion is a one-parameter group: (q ⊕ v t1) ⊕ v t2 = q ⊕ v (t1 + t2).
// Both sides are a few exact exponentials: rounding only, 1e-12 ≈ 4500 ε.
TEST_P(JointTypeTest, IntegrationComposes) {
  std::mt19937_64 rng(9);
  for (int trial = 0; trial < 20; ++trial) {
    SCOPED_TRACE("trial " + std::to_string(trial));
    const Joint<double> j = make_joint(GetParam(), rng);
    Eigen::VectorXd q, v, q1(j.nq), q2(j.nq);
    random_joint_state(j, rng, q, v);
    integrate_configuration(j, q.data(), v.data(), 0.3, q1.data());
    integrate_configuration(j, q1.data(), v.data(), 0.5, q2.data());
    const Transform<double> two_steps = joint_transform(j, q2.data());
    const Transform<double> one_step = transform_at(j, q, v, 0.8);
    EXPECT_TRUE(is_near(two_steps.R, one_step.R, 0, 1e-12));
    EXPECT_TRUE(is_near(two_steps.p, one_step.p, 0, 1e-12));
    const int quat = j.type == JointType::kSpherical ? 0 : j.type == JointType::kFree ? 3 : -1;
    if (quat >= 0) {
      EXPECT_NEAR(q2.segment<4>(quat).norm(), 1.0, 1e-15);
    }
  }
}

TEST_P(JointTypeTest, NeutralConfigurationIsTheIdentity) {
  std::mt19937_64 rng(10);
  const Joint<double> j = make_joint(GetParam(), rng);
  Eigen::VectorXd q = Eigen::VectorXd::Constant(j.nq, 5.0);
  neutral_configuration(j, q.data());
  const Transform<double> X = joint_transform(j, q.data());
  EXPECT_TRUE(is_near(X.R, Eigen::Matrix3d::Identity(), 0, 0));
  EXPECT_TRUE(is_near(X.p, Eigen::Vector3d::Zero(), 0, 0));
}

TEST_P(JointTypeTest, NameRoundTrips) {
  JointType parsed = JointType::kFree;
  ASSERT_TRUE(parse_joint_type(joint_type_name(GetParam()), parsed));
  EXPECT_EQ(parsed, GetParam());
}

INSTANTIATE_TEST_SUITE_P(AllTypes, JointTypeTest, ::testing::ValuesIn(kAllTypes),
                         joint_type_param_name);

TEST(Joint, SizesFollowTheDocumentedLayouts) {
  const std::vector<std::pair<int, int>> sizes = {{1, 1}, {1, 1}, {2, 2}, {2, 2},
                                                  {4, 3}, {3, 3}, {7, 6}};
  ASSERT_EQ(sizes.size(), kAllTypes.size());
  for (size_t k = 0; k < kAllTypes.size(); ++k) {
    SCOPED_TRACE(std::string(joint_type_name(kAllTypes[k])));
    EXPECT_EQ(config_size(kAllTypes[k]), sizes[k].first);
    EXPECT_EQ(velocity_size(kAllTypes[k]), sizes[k].second);
  }
  JointType t;
  EXPECT_FALSE(parse_joint_type("ball", t));
}

// Hand-checked layouts: a quarter turn about z carries x to y; the free joint
// stores (p, w, x, y, z) and takes (ω, v) in the child frame.
TEST(Joint, ExplicitLayouts) {
  Joint<double> rev;
  const double quarter = std::numbers::pi / 2;
  EXPECT_TRUE(is_near(joint_transform(rev, &quarter).R * Eigen::Vector3d::UnitX(),
                      Eigen::Vector3d::UnitY(), 0, 1e-15));

  Joint<double> free_joint;
  free_joint.type = JointType::kFree;
  free_joint.nq = 7;
  free_joint.nv = 6;
  const double s = std::sqrt(0.5);
  const double q[7] = {1, 2, 3, s, 0, 0, s};  // 90° about z, (w, x, y, z)
  const Transform<double> X = joint_transform(free_joint, q);
  EXPECT_TRUE(is_near(X.p, Eigen::Vector3d(1, 2, 3), 0, 0));
  EXPECT_TRUE(is_near(X.R * Eigen::Vector3d::UnitX(), Eigen::Vector3d::UnitY(), 0, 1e-15));
  // A body-frame linear velocity along the child's x moves the origin along the parent's y.
  const double v[6] = {0, 0, 0, 1, 0, 0};
  double q_next[7];
  integrate_configuration(free_joint, q, v, 0.5, q_next);
  EXPECT_TRUE(is_near(Eigen::Vector3d(q_next[0], q_next[1], q_next[2]), Eigen::Vector3d(1, 2.5, 3),
                      0, 1e-15));

  Joint<double> planar;
  planar.type = JointType::kPlanar;
  planar.nq = 3;
  planar.nv = 3;
  const double qp[3] = {0, 0, quarter};
  const double vp[3] = {0, 1, 0};  // (ω_z, v_x, v_y): child-frame x is parent y
  double qp_next[3];
  integrate_configuration(planar, qp, vp, 0.25, qp_next);
  EXPECT_NEAR(qp_next[0], 0, 1e-15);
  EXPECT_NEAR(qp_next[1], 0.25, 1e-15);
  EXPECT_NEAR(qp_next[2], quarter, 0);
}

}  // namespace
}  // namespace soadyn::test
