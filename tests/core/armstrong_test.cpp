// Armstrong's algorithm for spherical-joint chains (Eq. 47–50) against the
// articulated-body algorithm and a hand-solvable single body.
#include "core/armstrong.hpp"

#include <gtest/gtest.h>

#include <Eigen/LU>
#include <string>

#include "core/aba.hpp"
#include "core/error.hpp"
#include "core/random_chain.hpp"
#include "tests/support/fd_conditioning.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

Chain<double> spherical_chain(int n, std::uint64_t seed) {
  RandomChainOptions o;
  o.n_links = n;
  o.seed = seed;
  o.types = {JointType::kSpherical};
  return random_chain(o);
}

// Both are the AB recursion (Eq. 49 identifies their terms) with different
// groupings, both backward stable (tests/support/fd_conditioning.hpp;
// measured ≤ 0.15 n κ ε·amp over 35 spherical chains up to n = 20).
template <typename S>
void expect_equals_aba(const Chain<double>& model_f64) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  ArmstrongWorkspace<S> aws(model);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
    const RandomState s = random_state(model_f64, seed, 2.0);
    const VecX<S> q = s.q.cast<S>(), v = s.v.cast<S>(), tau = s.u.cast<S>();
    VecX<S> expected(model.nv()), actual(model.nv());
    aba(model, ws, q, v, tau, expected);
    armstrong_fd(model, ws, aws, q, v, tau, actual);
    EXPECT_LE(static_cast<double>((actual - expected).norm() / expected.norm()),
              fd_conditioning(model_f64, s.q, s.v, s.u).direct_tolerance(model.nv(), kEps<S>));
  }
}

TEST(Armstrong, EqualsAbaOnRandomSphericalChains) {
  for (int n : {1, 2, 3, 7, 20})
    expect_equals_aba<double>(spherical_chain(n, 60 + static_cast<std::uint64_t>(n)));
}

TEST(Armstrong, EqualsAbaInFloatAndLongDouble) {
  for (int n : {1, 4, 9}) {
    expect_equals_aba<float>(spherical_chain(n, 70 + static_cast<std::uint64_t>(n)));
    expect_equals_aba<long double>(spherical_chain(n, 70 + static_cast<std::uint64_t>(n)));
  }
}

// One body on a ball joint at rest without gravity: Euler's equation about the
// fixed point, 𝒥(O) ω̇ = N, so ω̇ = 𝒥(O)⁻¹ N.
TEST(Armstrong, SingleBodyFollowsEulersEquation) {
  const Chain<double> model = spherical_chain(1, 3).with_gravity(Vec3<double>::Zero());
  Workspace<double> ws(model);
  ArmstrongWorkspace<double> aws(model);
  const RandomState s = random_state(model, 5);
  VecX<double> qdd(3);
  armstrong_fd(model, ws, aws, s.q, VecX<double>::Zero(3), s.u, qdd);
  const VecX<double> expected = model.link(0).inertia.I_origin().inverse() * s.u;
  EXPECT_TRUE(is_near(qdd, expected, 1e-14));
}

TEST(Armstrong, RejectsChainsItDoesNotCover) {
  const RandomState s = random_state(random_mixed_chain(4, 2), 1);
  {
    const Chain<double> model = random_mixed_chain(4, 2);
    Workspace<double> ws(model);
    ArmstrongWorkspace<double> aws(model);
    VecX<double> qdd(model.nv());
    EXPECT_THROW(armstrong_fd(model, ws, aws, s.q, s.v, s.u, qdd), ModelError);
  }
  const Chain<double> model =
      with_joint_limits(spherical_chain(3, 1), JointLimits{.armature = 0.1});
  Workspace<double> ws(model);
  ArmstrongWorkspace<double> aws(model);
  const RandomState t = random_state(model, 1);
  VecX<double> qdd(model.nv());
  try {
    armstrong_fd(model, ws, aws, t.q, t.v, t.u, qdd);
    FAIL() << "no exception";
  } catch (const ModelError& e) {
    EXPECT_NE(std::string(e.what()).find("armature"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace soadyn::test
