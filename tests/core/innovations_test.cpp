// The innovations factorization 𝔐 = [I + HφK] D [I + HφK]* (Lemma 4) and the
// O(𝔑²) forward dynamics by triangular solves (Sec. IV).
#include "core/innovations.hpp"

#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <string>

#include "core/crba.hpp"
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
    m.push_back(random_mixed_chain(n, 40 + static_cast<std::uint64_t>(n)));
  m.push_back(with_joint_limits(random_mixed_chain(7, 6), JointLimits{.armature = 0.25}));
  return m;
}

// The factor and D for configuration q, and D as a dense block diagonal.
template <typename S>
MatX<S> factor_and_D(const Chain<S>& model, Workspace<S>& ws, const VecX<S>& q) {
  update_joint_frames(model, ws, q);
  articulated_body_inertias(model, ws);
  innovations_factor(model, ws, ws.sized(ws.factor));
  MatX<S> D = MatX<S>::Zero(model.nv(), model.nv());
  for (int i = 0; i < model.n_links(); ++i) {
    const Joint<S>& j = model.link(i).joint;
    D.block(j.iv, j.iv, j.nv, j.nv) = ws.D[i];
  }
  return D;
}

// L D Lᵀ reassociates the sum of Eq. 28 through the Riccati recursion. As for
// any LDLᵀ factorization the natural scale of its rounding is max(|L||D||Lᵀ|),
// not max|𝔐| (the backward-error scale of triangular factorizations): measured
// ≤ 7 n ε of it on chains
// with κ(𝔐) ≤ 3·10⁵; at κ ≈ 6·10⁶ (random12_seed14) the cancellation in
// P⁺ = P − G H P raises it to 400 n ε. The chains here have κ < 10⁵: 64 n ε.
// A wrong K or P⁺ is O(1).
template <typename S>
void expect_factorization(const Chain<double>& model_f64) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
    const VecX<S> q = random_state(model_f64, seed).q.cast<S>();
    MatX<S> m(model.nv(), model.nv());
    crba(model, ws, q, m);
    const MatX<S> D = factor_and_D(model, ws, q);
    const MatX<S>& L = ws.factor;
    const S scale = (L.cwiseAbs() * D.cwiseAbs() * L.transpose().cwiseAbs()).maxCoeff();
    EXPECT_TRUE(is_near((L * D * L.transpose()).eval(), m, 0,
                        64.0 * model.n_links() * kEps<S> * static_cast<double>(scale)));
    // Unit upper triangular in storage order (lower in the paper's numbering).
    EXPECT_TRUE(L.diagonal().isOnes(0));
    EXPECT_TRUE(L.template triangularView<Eigen::StrictlyLower>().toDenseMatrix().isZero(0));
    // D(k) = H P H* positive definite.
    for (int i = 0; i < model.n_links(); ++i)
      EXPECT_EQ(Eigen::LLT<SmallMat<S>>(ws.D[i]).info(), Eigen::Success) << "link " << i;
  }
}

TEST(Innovations, FactorTimesDTimesFactorTransposeIsTheMassMatrix) {
  for (const Chain<double>& model : models()) expect_factorization<double>(model);
}

TEST(Innovations, FactorizationHoldsInFloatAndLongDouble) {
  for (const Chain<double>& model : models()) {
    expect_factorization<float>(model);
    expect_factorization<long double>(model);
  }
}

// For one joint the factor is I and D is 𝔐; for the 2-link pendulum the
// factor's one off-diagonal entry is 𝔐₁₂ / 𝔐₂₂ and D = (𝔐₁₁ − 𝔐₁₂²/𝔐₂₂, 𝔐₂₂),
// the UDUᵀ factorization of the closed-form 𝔐 by hand.
TEST(Innovations, PendulumsFactorByHand) {
  const PlanarParams p;
  const RandomState s = random_state(two_link_pendulum(p), 3, 2.0);
  {
    const Chain<double> model = one_link_pendulum(p);
    Workspace<double> ws(model);
    const MatX<double> D = factor_and_D(model, ws, s.q.head(1).eval());
    EXPECT_EQ(ws.factor, MatX<double>::Identity(1, 1));
    EXPECT_TRUE(is_near(D, one_link_closed_form(p, s.q, s.v).mass_matrix, 1e-14));
  }
  const Chain<double> model = two_link_pendulum(p);
  Workspace<double> ws(model);
  const MatX<double> D = factor_and_D(model, ws, s.q);
  const MatX<double> m = two_link_closed_form(p, s.q, s.v).mass_matrix;
  MatX<double> L(2, 2), D_hand = MatX<double>::Zero(2, 2);
  L << 1, m(0, 1) / m(1, 1), 0, 1;
  D_hand(0, 0) = m(0, 0) - m(0, 1) * m(0, 1) / m(1, 1);
  D_hand(1, 1) = m(1, 1);
  EXPECT_TRUE(is_near(ws.factor, L, 1e-13));
  EXPECT_TRUE(is_near(D, D_hand, 1e-13));
}

// Both solve 𝔐 β̇ = T̄ stably (tests/support/fd_conditioning.hpp).
TEST(Innovations, ForwardDynamicsEqualsAba) {
  expect_direct_solve_agrees_with_aba(models(), innovations_fd<double>);
}

TEST(Innovations, SolveAcceptsAliasedRightHandSide) {
  const Chain<double> model = random_mixed_chain(5, 3);
  Workspace<double> ws(model);
  const RandomState s = random_state(model, 2);
  MatX<double> m(model.nv(), model.nv());
  crba(model, ws, s.q, m);
  factor_and_D(model, ws, s.q);
  VecX<double> x = m * s.u;
  innovations_solve(model, ws, x, x);
  EXPECT_TRUE(is_near(x, s.u, 1e-9));
}

}  // namespace
}  // namespace soadyn::test
