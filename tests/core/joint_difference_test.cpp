// θ1 ⊖ θ0 (difference_configuration) inverts θ0 ⊕ dq (integrate_configuration
// with dt = 1) for every joint type of the table: ⊖ after ⊕ gives dq back, and
// ⊕ after ⊖ gives θ1 back (a quaternion up to its sign) — for random states,
// for rotations of 1e-9 rad and within 1e-6 rad of π, and across the sign
// flip of the relative quaternion. The joint-type table itself is checked
// against the layouts it documents.
#include <cmath>
#include <numbers>
#include <random>
#include <string>

#include <gtest/gtest.h>

#include "core/joint.hpp"
#include "tests/support/joint_type_param.hpp"

namespace soadyn {
namespace {

Joint<double> make_joint(JointType type, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  Joint<double> j;
  j.type = type;
  j.nq = joint_traits(type).nq;
  j.nv = joint_traits(type).nv;
  j.axis = Vec3<double>(u(rng), u(rng), u(rng)).normalized();
  j.axis2 = j.axis.cross(Vec3<double>(u(rng), u(rng), u(rng))).normalized();
  return j;
}

VecX<double> random_configuration(const Joint<double>& j, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-2, 2);
  VecX<double> q = VecX<double>::NullaryExpr(j.nq, [&] { return u(rng); });
  if (j.traits().has_quaternion()) q.segment<4>(j.traits().quaternion_at).normalize();
  return q;
}

// A tangent vector whose rotation part (if any) has angle `angle` about a random axis.
VecX<double> tangent_with_rotation(const Joint<double>& j, double angle, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(-1, 1);
  VecX<double> dq = VecX<double>::NullaryExpr(j.nv, [&] { return u(rng); });
  if (j.type == JointType::kSpherical || j.type == JointType::kFree)
    dq.head<3>() = angle * Vec3<double>(u(rng), u(rng), u(rng)).normalized();
  return dq;
}

// q1 and q2 describe the same configuration: equal entries, except that a
// quaternion may have either sign.
double configuration_distance(const Joint<double>& j, const VecX<double>& q1,
                              const VecX<double>& q2) {
  const int at = j.traits().quaternion_at;
  if (at < 0) return (q1 - q2).cwiseAbs().maxCoeff();
  VecX<double> flipped = q2;
  flipped.segment<4>(at) *= -1;
  return std::min((q1 - q2).cwiseAbs().maxCoeff(), (q1 - flipped).cwiseAbs().maxCoeff());
}

VecX<double> plus(const Joint<double>& j, const VecX<double>& q, const VecX<double>& dq) {
  VecX<double> out(j.nq);
  integrate_configuration(j, q.data(), dq.data(), 1.0, out.data());
  return out;
}

VecX<double> minus(const Joint<double>& j, const VecX<double>& q1, const VecX<double>& q0) {
  VecX<double> dq(j.nv);
  difference_configuration(j, q0.data(), q1.data(), dq.data());
  return dq;
}

class JointDifference : public ::testing::TestWithParam<JointType> {};

// The exponential and logarithm maps are well conditioned away from the
// rotation angle π (and the planar joint's whole turns), so both round trips
// hold to a few ε of the O(1) entries: 1e-12 leaves room for the ~20 roundings
// of the SE(3) maps while a wrong sign, frame or Jacobian is O(1e-1).
constexpr double kRoundTripTol = 1e-12;

TEST_P(JointDifference, MinusInvertsPlusOnRandomStates) {
  std::mt19937_64 rng(7);
  for (int trial = 0; trial < 200; ++trial) {
    const Joint<double> j = make_joint(GetParam(), rng);
    const VecX<double> q0 = random_configuration(j, rng);
    const double angle = std::uniform_real_distribution<double>(0, 3.0)(rng);
    const VecX<double> dq = tangent_with_rotation(j, angle, rng);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_LT((minus(j, plus(j, q0, dq), q0) - dq).cwiseAbs().maxCoeff(), kRoundTripTol);
  }
}

TEST_P(JointDifference, PlusOfMinusReachesTheTarget) {
  std::mt19937_64 rng(8);
  for (int trial = 0; trial < 200; ++trial) {
    const Joint<double> j = make_joint(GetParam(), rng);
    const VecX<double> q0 = random_configuration(j, rng);
    const VecX<double> q1 = random_configuration(j, rng);
    SCOPED_TRACE("trial " + std::to_string(trial));
    EXPECT_LT(configuration_distance(j, plus(j, q0, minus(j, q1, q0)), q1), kRoundTripTol);
    // the same configuration differs by nothing
    EXPECT_LT(minus(j, q0, q0).cwiseAbs().maxCoeff(), 1e-15);
  }
}

// Tiny rotations (the small-angle branches of log, exp and the Jacobians, on
// either side of their 0.05 rad switch) and rotations within 1e-6 rad of π:
// there the relative quaternion's w is ~5e-7 and either sign may come out of
// ⊕. ⊕ after ⊖ still lands on θ1 (to 1e-9: near π the rotation axis is
// recovered from a w of 5e-7); ⊖ after ⊕ gives dq, or near and past π the
// same rotation the short way round (angle 2π − |ω| about −ω), whose length
// is checked to be at most π.
TEST_P(JointDifference, TinyAndNearHalfTurnRotations) {
  const JointType type = GetParam();
  std::mt19937_64 rng(9);
  for (double angle : {1e-9, 1e-4, 0.049, 0.051, std::numbers::pi - 1e-6, std::numbers::pi,
                       std::numbers::pi + 1e-6}) {
    for (int trial = 0; trial < 20; ++trial) {
      const Joint<double> j = make_joint(type, rng);
      const VecX<double> q0 = random_configuration(j, rng);
      const VecX<double> dq = tangent_with_rotation(j, angle, rng);
      SCOPED_TRACE("angle " + std::to_string(angle) + ", trial " + std::to_string(trial));
      const VecX<double> q1 = plus(j, q0, dq);
      const VecX<double> back = minus(j, q1, q0);
      EXPECT_LT(configuration_distance(j, plus(j, q0, back), q1), 1e-9);
      if (angle < std::numbers::pi - 1e-3 ||
          !(type == JointType::kSpherical || type == JointType::kFree))
        EXPECT_LT((back - dq).cwiseAbs().maxCoeff(), kRoundTripTol);
      else
        EXPECT_LE(back.head<3>().norm(), std::numbers::pi + 1e-12);
    }
  }
}

INSTANTIATE_TEST_SUITE_P(EveryType, JointDifference, ::testing::ValuesIn(all_joint_types()),
                         test::joint_type_param_name);

// The table's sizes, axes and quaternion positions are the layouts of
// docs/conventions.md, restated here.
TEST(JointTraits, TableMatchesTheDocumentedLayouts) {
  struct Row {
    JointType type;
    int nq, nv, quaternion_at;
    bool axis, axis2;
  };
  const Row rows[] = {
      {JointType::kRevolute, 1, 1, -1, true, false},
      {JointType::kPrismatic, 1, 1, -1, true, false},
      {JointType::kCylindrical, 2, 2, -1, true, false},
      {JointType::kUniversal, 2, 2, -1, true, true},
      {JointType::kSpherical, 4, 3, 0, false, false},
      {JointType::kPlanar, 3, 3, -1, false, false},
      {JointType::kFree, 7, 6, 3, false, false},
  };
  ASSERT_EQ(std::size(rows), kJointTraits.size());
  for (const Row& r : rows) {
    const JointTraits& t = joint_traits(r.type);
    SCOPED_TRACE(std::string(t.name));
    EXPECT_EQ(t.type, r.type);
    EXPECT_EQ(t.nq, r.nq);
    EXPECT_EQ(t.nv, r.nv);
    EXPECT_EQ(t.quaternion_at, r.quaternion_at);
    EXPECT_EQ(t.takes_axis, r.axis);
    EXPECT_EQ(t.takes_axis2, r.axis2);
    JointType parsed{};
    EXPECT_TRUE(parse_joint_type(t.name, parsed));
    EXPECT_EQ(parsed, r.type);
    // translations and angles name distinct entries of θ, none of them the quaternion
    std::vector<int> uses(static_cast<std::size_t>(t.nq), 0);
    for (int k = 0; k < t.translations; ++k)
      ++uses.at(static_cast<std::size_t>(t.translation_at + k));
    for (int a : t.angle_at)
      if (a >= 0) ++uses.at(static_cast<std::size_t>(a));
    if (t.has_quaternion())
      for (int k = 0; k < 4; ++k) ++uses.at(static_cast<std::size_t>(t.quaternion_at + k));
    for (int u : uses) EXPECT_EQ(u, 1);
  }
}

}  // namespace
}  // namespace soadyn
