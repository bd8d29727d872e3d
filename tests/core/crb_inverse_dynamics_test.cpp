// The CRB-based inverse dynamics (Lemma 2, Eq. 29) against Newton–Euler
// (Eq. 17), the closed-form pendulum and the CRB mass matrix; the
// independence of its two passes.
#include "core/crb_inverse_dynamics.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <thread>

#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/planar_pendulum.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

// T = H f with f summed over at most n links in both algorithms, in different
// orders (R α + y against φ f(k−1) + M α + b): rounding of a few n ε of the
// largest joint force (measured ≤ 1.6 n ε over 78 chains up to n = 128).
// 64 n ε leaves a wide margin; any missing term (a, b, gravity, armature) is
// O(1e-2) or more.
template <typename S>
double id_rtol(const Chain<S>& model) {
  return 64.0 * model.n_links() * kEps<S>;
}

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m = bundled_arms();
  for (int n : {1, 2, 6, 12})
    m.push_back(random_mixed_chain(n, 20 + static_cast<std::uint64_t>(n)));
  m.push_back(with_joint_limits(random_mixed_chain(7, 5), JointLimits{.armature = 0.3}));
  return m;
}

template <typename S>
void expect_equals_rnea(const Chain<double>& model_f64) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
    const RandomState s = random_state(model_f64, seed, 2.0);
    const VecX<S> q = s.q.cast<S>(), v = s.v.cast<S>(), qdd = s.u.cast<S>();
    VecX<S> expected(model.nv()), actual(model.nv());
    rnea(model, ws, q, v, qdd, expected);
    crb_inverse_dynamics(model, ws, q, v, qdd, actual);
    EXPECT_TRUE(is_near(actual, expected, id_rtol(model)));
  }
}

TEST(CrbInverseDynamics, EqualsRnea) {
  for (const Chain<double>& model : models()) expect_equals_rnea<double>(model);
}

TEST(CrbInverseDynamics, EqualsRneaInFloatAndLongDouble) {
  for (const Chain<double>& model : models()) {
    expect_equals_rnea<float>(model);
    expect_equals_rnea<long double>(model);
  }
}

TEST(CrbInverseDynamics, TwoLinkPendulumMatchesLagrange) {
  const PlanarParams p;
  const Chain<double> model = two_link_pendulum(p);
  Workspace<double> ws(model);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const RandomState s = random_state(model, seed, 2.0);
    VecX<double> tau(2);
    crb_inverse_dynamics(model, ws, s.q, s.v, s.u, tau);
    // O(10) flops per entry on numbers of size 1–20: 1e-12 relative is ample.
    EXPECT_TRUE(is_near(tau, two_link_closed_form(p, s.q, s.v).tau(s.u), 1e-12, 1e-13));
  }
}

// crb_mass_times(p) = 𝔐 p with 𝔐 from the CRB method (Eq. 28).
TEST(CrbInverseDynamics, MassTimesIsTheMassMatrixProduct) {
  for (const Chain<double>& model : models()) {
    SCOPED_TRACE(model.name());
    Workspace<double> ws(model);
    const RandomState s = random_state(model, 4);
    MatX<double> m(model.nv(), model.nv());
    crba(model, ws, s.q, m);  // also leaves ws.X, ws.H and ws.R current
    VecX<double> out(model.nv());
    crb_mass_times(model, ws, s.u, out);
    EXPECT_TRUE(is_near(out, m * s.u, id_rtol(model)));
    VecX<double> e = VecX<double>::Zero(model.nv());
    for (int c = 0; c < model.nv(); ++c) {
      e[c] = 1;
      crb_mass_times(model, ws, e, out);
      EXPECT_TRUE(is_near(out, m.col(c), id_rtol(model))) << "column " << c;
      e[c] = 0;
    }
  }
}

// The y pass reads no α and the α pass no y: poisoning the other's output
// changes nothing, either order gives the same bits, and two threads on one
// workspace give the same bits as one.
TEST(CrbInverseDynamics, TheTwoPassesAreIndependent) {
  const Chain<double> model = random_mixed_chain(9, 7);
  Workspace<double> ws(model);
  const RandomState s = random_state(model, 3);
  update_joint_frames(model, ws, s.q);
  velocities_and_coriolis(model, ws, s.q, s.v);
  composite_inertias(model, ws);
  VecX<double> expected(model.nv()), actual(model.nv());
  for (BiasTerms terms : {BiasTerms::kExclude, BiasTerms::kInclude}) {
    SCOPED_TRACE(terms == BiasTerms::kInclude ? "with bias" : "at rest");
    crb_correction_tip_to_base(model, ws, s.u, terms);
    crb_acceleration_base_to_tip(model, ws, s.u, terms);
    crb_joint_forces(model, ws, s.u, expected);

    const Vec6<double> nan = Vec6<double>::Constant(std::numeric_limits<double>::quiet_NaN());
    for (Vec6<double>& x : ws.y) x = nan;
    for (Vec6<double>& x : ws.alpha) x = nan;
    crb_acceleration_base_to_tip(model, ws, s.u, terms);  // α first, with y poisoned
    for (const Vec6<double>& x : ws.y) EXPECT_TRUE(x.hasNaN());
    crb_correction_tip_to_base(model, ws, s.u, terms);
    crb_joint_forces(model, ws, s.u, actual);
    EXPECT_EQ(actual, expected);

    for (Vec6<double>& x : ws.y) x = nan;
    for (Vec6<double>& x : ws.alpha) x = nan;
    std::thread y_pass([&] { crb_correction_tip_to_base(model, ws, s.u, terms); });
    std::thread alpha_pass([&] { crb_acceleration_base_to_tip(model, ws, s.u, terms); });
    y_pass.join();
    alpha_pass.join();
    crb_joint_forces(model, ws, s.u, actual);
    EXPECT_EQ(actual, expected);
  }
}

TEST(CrbInverseDynamics, WrongSizesAndNonFiniteInputsAreInputErrors) {
  const Chain<double> model = random_mixed_chain(3, 2);
  Workspace<double> ws(model);
  const RandomState s = random_state(model, 1);
  VecX<double> tau(model.nv());
  VecX<double> bad = s.u;
  bad[0] = std::numeric_limits<double>::infinity();
  EXPECT_THROW(crb_inverse_dynamics(model, ws, s.q, s.v, bad, tau), InputError);
  EXPECT_THROW(crb_inverse_dynamics(model, ws, s.q, s.v.head(1), s.u, tau), InputError);
  VecX<double> short_tau(model.nv() - 1);
  EXPECT_THROW(crb_inverse_dynamics(model, ws, s.q, s.v, s.u, short_tau), InputError);
}

}  // namespace
}  // namespace soadyn::test
