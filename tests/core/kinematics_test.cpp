// Forward kinematics, link velocities, accelerations and joint forces of
// core/kinematics + core/rnea against the independent Featherstone reference;
// frames of merged URDF links; input checks.
#include <numbers>
#include <string>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "io/model_file.hpp"
#include "tests/support/featherstone_reference.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

namespace fs = featherstone;

// Poses, velocities and link forces are a few products per link with no solve:
// rounding grows linearly along the chain, ≲ c·N·ε relative (N ≤ 32 here) —
// 1e-12 ≈ 4500 ε is a bound with margin; a wrong frame or sign is O(1).
constexpr double kRtol = 1e-12;

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m = bundled_arms();
  m.push_back(random_rp_chain(7, 11));
  m.push_back(random_rp_chain(32, 12));
  return m;
}

TEST(Kinematics, ForwardKinematicsMatchesReference) {
  for (const Chain<double>& model : models()) {
    Workspace<double> ws(model);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed);
      forward_kinematics(model, ws, s.q);
      const auto poses = fs::link_poses(model, s.q);
      for (int i = 0; i < model.n_links(); ++i) {
        SCOPED_TRACE("link " + std::to_string(i));
        EXPECT_TRUE(is_near(ws.X_world[i].R, poses[i].first, kRtol));
        EXPECT_TRUE(is_near(ws.X_world[i].p, poses[i].second, kRtol, kRtol));
      }
    }
  }
}

// V(k) is the Plücker velocity of the reference; the paper's conventional
// acceleration α(k) = [ω̇; v̇(O_k)] is Featherstone's spatial acceleration plus
// [0; ω × v(O_k)]; f(k), the force across joint k at O_k, is the same quantity.
TEST(Kinematics, VelocitiesAccelerationsAndForcesMatchReference) {
  for (const Chain<double>& model : models()) {
    Workspace<double> ws(model);
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed, 2.0);
      Eigen::VectorXd tau(model.nv());
      rnea(model, ws, s.q, s.v, s.u, tau);
      const fs::NewtonEuler<double> ref = fs::newton_euler(model, s.q, s.v, s.u, model.gravity());
      for (int i = 0; i < model.n_links(); ++i) {
        SCOPED_TRACE("link " + std::to_string(i));
        EXPECT_TRUE(is_near(ws.V[i], ref.v[i], kRtol, kRtol));
        Vec6<double> conventional = ref.a[i];
        conventional.tail<3>() += ref.v[i].head<3>().cross(ref.v[i].tail<3>());
        EXPECT_TRUE(is_near(ws.alpha[i], conventional, kRtol, kRtol));
        EXPECT_TRUE(is_near(ws.f[i], ref.f[i], kRtol, kRtol));
      }
    }
  }
}

// At q = 0 the Panda's tool centre point sits above the base at
// x = a7 = 0.088 and z = d1 + d3 + d5 − d_flange − d_tcp
//   = 0.333 + 0.316 + 0.384 − 0.107 − 0.1034 = 0.8226 (URDF joint origins),
// pointing down (z_tcp = −z_base) and turned by the hand's −45° about z.
TEST(Kinematics, PandaToolFrameAtZeroConfiguration) {
  const Chain<double> panda = load_model(model_path("panda.urdf"));
  Workspace<double> ws(panda);
  forward_kinematics(panda, ws, panda.neutral_configuration());
  const int tcp = panda.find_frame("panda_hand_tcp");
  ASSERT_GE(tcp, 0);
  const Transform<double> X = frame_pose(panda, ws, tcp);
  EXPECT_TRUE(is_near(X.p, Eigen::Vector3d(0.088, 0, 0.8226), 0, 1e-12));
  EXPECT_TRUE(is_near(X.R.col(2), Eigen::Vector3d(0, 0, -1), 0, 1e-12));
  // Flange x axis is base x; the hand turns it by −45° about the (downward) tool z.
  const double c = std::cos(std::numbers::pi / 4);
  EXPECT_TRUE(is_near(X.R.col(0), Eigen::Vector3d(c, c, 0), 0, 1e-12));
  // The base link is a frame of the base itself.
  const int base = panda.find_frame("panda_link0");
  ASSERT_GE(base, 0);
  EXPECT_EQ(panda.frames()[static_cast<size_t>(base)].link, -1);
  EXPECT_TRUE(is_near(frame_pose(panda, ws, base).p, Eigen::Vector3d::Zero(), 0, 0));
}

TEST(Kinematics, WrongSizesAndNonFiniteInputsAreInputErrors) {
  const Chain<double> model = random_rp_chain(3, 5);
  Workspace<double> ws(model);
  const Eigen::VectorXd ok = Eigen::VectorXd::Zero(3);
  Eigen::VectorXd tau(3);
  try {
    rnea(model, ws, Eigen::VectorXd::Zero(2), ok, ok, tau);
    ADD_FAILURE() << "no InputError for a short q";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "q has 2 entries, expected 3");
  }
  Eigen::VectorXd v = ok;
  v[2] = std::numeric_limits<double>::quiet_NaN();
  try {
    rnea(model, ws, ok, v, ok, tau);
    ADD_FAILURE() << "no InputError for a NaN in v";
  } catch (const InputError& e) {
    EXPECT_STREQ(e.what(), "v[2] is not a finite number");
  }
  Eigen::VectorXd short_tau(2);
  EXPECT_THROW(rnea(model, ws, ok, ok, ok, short_tau), InputError);
}

}  // namespace
}  // namespace soadyn::test
