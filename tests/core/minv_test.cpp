// The inverse factor [I − HψK] = [I + HφK]⁻¹ (Lemma 5), 𝔐⁻¹ in O(𝔑²)
// (Lemma 6) and the forward dynamics β̇ = 𝔐⁻¹ T̄.
#include "core/minv.hpp"

#include <gtest/gtest.h>

#include <string>

#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/innovations.hpp"
#include "core/kinematics.hpp"
#include "core/random_chain.hpp"
#include "tests/support/fd_conditioning.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/planar_pendulum.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m = bundled_arms();
  for (int n : {1, 2, 6, 12})
    m.push_back(random_mixed_chain(n, 50 + static_cast<std::uint64_t>(n)));
  m.push_back(with_joint_limits(random_mixed_chain(7, 8), JointLimits{.armature = 0.15}));
  return m;
}

// 𝔐 · 𝔐⁻¹ = I: a backward-stable inverse X = (𝔐 + E)⁻¹ with ‖E‖ ≲ c n ε ‖𝔐‖
// gives ‖𝔐 X − I‖ ≲ c n ε κ(𝔐) (measured ≤ 1.0 n κ ε over 78 chains up to
// n = 128, κ up to 6·10⁶). Bound: 8 n κ ε.
template <typename S>
void expect_inverse(const Chain<double>& model_f64) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
    const VecX<double> q64 = random_state(model_f64, seed).q;
    const VecX<S> q = q64.cast<S>();
    MatX<S> m(model.nv(), model.nv()), minv(model.nv(), model.nv());
    crba(model, ws, q, m);
    mass_matrix_inverse(model, ws, q, minv);
    const double kappa = mass_matrix_condition_number(model_f64, q64);
    const MatX<S> I = MatX<S>::Identity(model.nv(), model.nv());
    EXPECT_TRUE(is_near((m * minv).eval(), I, 0, 8.0 * model.nv() * kappa * kEps<S>));
    EXPECT_EQ(minv, minv.transpose());  // mirrored block by block
  }
}

TEST(Minv, MassMatrixTimesInverseIsIdentity) {
  for (const Chain<double>& model : models()) expect_inverse<double>(model);
}

TEST(Minv, InverseHoldsInFloatAndLongDouble) {
  // Float only on the better-conditioned chains: 8 n κ ε_f reaches O(1) at κ ~ 10⁵.
  for (const Chain<double>& model : bundled_arms()) expect_inverse<float>(model);
  for (const Chain<double>& model : models()) expect_inverse<long double>(model);
}

// Lemma 5: [I − HψK] [I + HφK] = I; Lemma 6 with the factors multiplied out
// densely (O(𝔑³), test only) equals the O(𝔑²) expansion. Measured over 78
// chains up to n = 128: ≤ 2.5 n ε of max|[I + HφK]| and ≤ 3.6 n ε of
// max|𝔐⁻¹| respectively. Bound 64 n ε; a wrong ψ, ϒ or Z is O(1).
TEST(Minv, FactorsMatchLemmasFiveAndSix) {
  for (const Chain<double>& model : models()) {
    SCOPED_TRACE(model.name());
    Workspace<double> ws(model);
    const RandomState s = random_state(model, 4);
    const int nv = model.nv();
    MatX<double> minv(nv, nv), A(nv, nv);
    mass_matrix_inverse(model, ws, s.q, minv);  // leaves D, G current
    innovations_factor(model, ws, ws.sized(ws.factor));
    inverse_innovations_factor(model, ws, A);
    const double tol = 64.0 * model.n_links() * kEps<double>;
    const MatX<double> I = MatX<double>::Identity(nv, nv);
    EXPECT_TRUE(is_near((A * ws.factor).eval(), I, 0, tol * ws.factor.cwiseAbs().maxCoeff()));
    MatX<double> Dinv = MatX<double>::Zero(nv, nv);
    for (int i = 0; i < model.n_links(); ++i) {
      const Joint<double>& j = model.link(i).joint;
      Dinv.block(j.iv, j.iv, j.nv, j.nv) = ws.Dinv[i];
    }
    EXPECT_TRUE(is_near((A.transpose() * Dinv * A).eval(), minv, tol));
  }
}

// The 2-link pendulum: 𝔐⁻¹ of the closed-form 2 × 2 𝔐 by Cramer's rule.
TEST(Minv, TwoLinkPendulumMatchesTheClosedForm) {
  const PlanarParams p;
  const Chain<double> model = two_link_pendulum(p);
  Workspace<double> ws(model);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const RandomState s = random_state(model, seed, 2.0);
    const MatX<double> m = two_link_closed_form(p, s.q, s.v).mass_matrix;
    const double det = m(0, 0) * m(1, 1) - m(0, 1) * m(1, 0);
    MatX<double> expected(2, 2);
    expected << m(1, 1) / det, -m(0, 1) / det, -m(1, 0) / det, m(0, 0) / det;
    MatX<double> minv(2, 2);
    mass_matrix_inverse(model, ws, s.q, minv);
    EXPECT_TRUE(is_near(minv, expected, 1e-12));  // κ ≲ 50: ~50·10 ε
  }
}

// Both stable solves of 𝔐 β̇ = T̄ (tests/support/fd_conditioning.hpp).
TEST(Minv, ForwardDynamicsEqualsAba) {
  expect_direct_solve_agrees_with_aba(models(), minv_fd<double>);
}

TEST(Minv, WrongShapesAreInputErrors) {
  const Chain<double> model = random_mixed_chain(3, 1);
  Workspace<double> ws(model);
  MatX<double> minv(model.nv(), model.nv() + 1);
  EXPECT_THROW(mass_matrix_inverse(model, ws, model.neutral_configuration(), minv), InputError);
}

}  // namespace
}  // namespace soadyn::test
