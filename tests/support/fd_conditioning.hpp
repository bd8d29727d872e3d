// How accurately a forward dynamics solve can agree with another one: the
// conditioning of 𝔐 β̇ = T̄ = T − 𝔆 at a state, for tolerances of the
// cross-method tests (tests/core/{forward_dynamics,cg_fd,innovations,minv,
// armstrong}_test.cpp) and of the derivative tests that solve with 𝔐.
//
// A backward-stable solve (ABA, Cholesky, the innovations or 𝔐⁻¹ routes)
// returns β̇ with ‖Δβ̇‖/‖β̇‖ ≲ c n κ ε relative to the exact β̇ of its computed
// T̄; forming T̄ = T − 𝔆 itself loses the factor (‖T‖ + ‖𝔆‖) / ‖T̄‖ when the
// two nearly cancel. Over 600+ random states of chains of every joint type
// (n ≤ 128, κ ≤ 6·10⁶) two such solves were never more than 2.3 n κ ε·amp
// apart, so 8 n κ ε·amp is a safe bound; a wrong term is O(1).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include <Eigen/Eigenvalues>

#include "core/aba.hpp"
#include "core/crba.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "tests/support/matchers.hpp"

namespace soadyn::test {

struct FdConditioning {
  double kappa;          // κ₂(𝔐)
  double amplification;  // (‖T‖ + ‖𝔆‖) / ‖T − 𝔆‖
  // Bound on ‖β̇ − β̇_ref‖₂ / ‖β̇_ref‖₂ between two backward-stable solves in
  // arithmetic of unit roundoff eps.
  double direct_tolerance(int nv, double eps) const {
    return 8.0 * nv * kappa * eps * amplification;
  }
};

// κ₂(𝔐(θ)) = λ_max / λ_min of the CRB mass matrix.
inline double mass_matrix_condition_number(const Chain<double>& model, const VecX<double>& q) {
  Workspace<double> ws(model);
  MatX<double> m(model.nv(), model.nv());
  crba(model, ws, q, m);
  const Eigen::SelfAdjointEigenSolver<MatX<double>> eig(m);
  return eig.eigenvalues().maxCoeff() / eig.eigenvalues().minCoeff();
}

inline FdConditioning fd_conditioning(const Chain<double>& model, const VecX<double>& q,
                                      const VecX<double>& v, const VecX<double>& tau) {
  Workspace<double> ws(model);
  VecX<double> bias(model.nv());
  bias_force(model, ws, q, v, bias);
  return {mass_matrix_condition_number(model, q), (tau.norm() + bias.norm()) / (tau - bias).norm()};
}

// A direct forward dynamics `solve(model, ws, q, v, tau, qdd)` (aba's
// arguments) against ABA on the random states of seeds 1 to 3 of each model:
// both solve 𝔐 β̇ = T̄ stably, so ‖β̇ − β̇_aba‖₂ / ‖β̇_aba‖₂ ≤ direct_tolerance.
template <typename Solve>
void expect_direct_solve_agrees_with_aba(const std::vector<Chain<double>>& models, Solve solve) {
  for (const Chain<double>& model : models) {
    Workspace<double> ws(model);
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed);
      VecX<double> expected(model.nv()), actual(model.nv());
      aba(model, ws, s.q, s.v, s.u, expected);
      solve(model, ws, s.q, s.v, s.u, actual);
      EXPECT_LE((actual - expected).norm() / expected.norm(),
                fd_conditioning(model, s.q, s.v, s.u).direct_tolerance(model.nv(), kEps<double>));
    }
  }
}

}  // namespace soadyn::test
