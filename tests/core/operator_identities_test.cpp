// The operator identities of the paper, checked on the dense stacked operators
// of core/operators (computed there from their own recursions) and against the
// O(n) code (crba, rnea, aba), on random chains of 1–6 links drawing from
// every joint type (multi-DOF, quaternion and free joints included).
//
// Ordering: the operators are in the paper's order (tip link first); Π maps
// the algorithms' storage-order joint vectors to it (core/operators.hpp).
#include <gtest/gtest.h>

#include <cstdint>
#include <string>
#include <vector>

#include "core/aba.hpp"
#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/operators.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

using MatXd = MatX<double>;
using VecXd = VecX<double>;

// Tolerances. Every operator entry here is a sum of at most ~6n ≤ 36 products
// of chains of ≤ n ≤ 6 factors of size O(1) (masses 0.5–2 kg, lengths ≤ 0.5 m,
// |v| ≤ 1), so two exact-arithmetic-equal expressions differ by a few hundred
// ε ≈ 1e-13 relative to the largest entry. kRtol = 1e-11 leaves a factor ~100
// of margin; a wrong block, sign or transpose shows up at O(1e-2) or more.
constexpr double kRtol = 1e-11;
// Identities that invert 𝔐 or D (Lemma 6, 7 and the aba comparisons) lose a
// further factor of the condition number, κ(𝔐) ≲ 1e4 on these chains
// (free joints carry light links far from their origin): 1e-8 bounds κ ε n²
// with margin and is still far below any modelling error.
constexpr double kRtolInverse = 1e-8;

struct Case {
  std::string label;
  Chain<double> model;
  RandomState state;
};

// Gravity off: the paper's operators hold the velocity terms a, b only.
std::vector<Case> cases() {
  std::vector<Case> out;
  const Vec3<double> no_gravity = Vec3<double>::Zero();
  for (int n = 1; n <= 6; ++n) {
    for (std::uint64_t seed : {1u, 2u, 3u}) {
      const Chain<double> model =
          (seed == 3 ? random_rp_chain(n, seed) : random_mixed_chain(n, seed))
              .with_gravity(no_gravity);
      out.push_back({model.name() + " n=" + std::to_string(n) + " seed=" + std::to_string(seed),
                     model, random_state(model, 100 + seed)});
    }
  }
  return out;
}

MatXd identity(Eigen::Index size) {
  return MatXd::Identity(size, size);
}

// Block (i, j) of a 6n × 6n operator (paper indices, 0-based).
Mat6<double> block(const MatXd& A, int i, int j) {
  return A.block<6, 6>(6 * i, 6 * j);
}

// The storage link of paper block p.
int storage(const StackedOperators<double>& op, int p) {
  return op.n - 1 - p;
}

template <typename Check>
void for_each_case(Check check) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.label);
    check(c.model, c.state, stacked_operators<double>(c.model, c.state.q, c.state.v));
  }
}

TEST(OperatorIdentities, Eq20_PhiIsInverseOfIMinusEphi) {
  for_each_case([](const Chain<double>&, const RandomState&, const StackedOperators<double>& op) {
    const MatXd I = identity(6 * op.n);
    EXPECT_TRUE(is_near(((I - op.E_phi) * op.phi).eval(), I, kRtol, kRtol));
    EXPECT_TRUE(is_near((op.phi * (I - op.E_phi)).eval(), I, kRtol, kRtol));
    // E_φ is nilpotent, so φ = I + E_φ + … + E_φⁿ⁻¹ exactly.
    MatXd power = I;
    MatXd series = I;
    for (int k = 1; k < op.n; ++k) {
      power = power * op.E_phi;
      series += power;
    }
    EXPECT_TRUE(is_near((power * op.E_phi).eval(), MatXd::Zero(6 * op.n, 6 * op.n), 0.0, 0.0));
    EXPECT_TRUE(is_near(series, op.phi, kRtol));
    // Eq. 19: only the first block sub-diagonal of E_φ is nonzero.
    for (int i = 0; i < op.n; ++i)
      for (int j = 0; j < op.n; ++j)
        if (i != j + 1) {
          EXPECT_EQ(block(op.E_phi, i, j).cwiseAbs().maxCoeff(), 0.0) << i << "," << j;
        }
  });
}

TEST(OperatorIdentities, Eq21_MassMatrixIsHphiMphiStarHstar) {
  for_each_case(
      [](const Chain<double>& model, const RandomState& s, const StackedOperators<double>& op) {
        Workspace<double> ws(model);
        MatXd mass_matrix(model.nv(), model.nv());
        crba(model, ws, s.q, mass_matrix);
        const MatXd& Pi = op.joint_permutation;
        const MatXd from_operators = op.H * op.phi * op.M * op.phi.transpose() * op.H.transpose();
        EXPECT_TRUE(is_near((Pi.transpose() * from_operators * Pi).eval(), mass_matrix, kRtol));
      });
}

TEST(OperatorIdentities, Eq21_BiasIsHphi_Mphistar_a_plus_b) {
  for_each_case(
      [](const Chain<double>& model, const RandomState& s, const StackedOperators<double>& op) {
        Workspace<double> ws(model);
        VecXd bias(model.nv());
        rnea(model, ws, s.q, s.v, VecXd::Zero(model.nv()), bias);
        // 𝔆 = H φ (M φ* a + b)
        const VecXd C = op.H * op.phi * (op.M * op.phi.transpose() * op.a + op.b);
        EXPECT_TRUE(is_near((op.joint_permutation.transpose() * C).eval(), bias, kRtol, kRtol));
        // V = φ* H* β equals the recursion's V(k) (Eq. 17a)
        for (int p = 0; p < op.n; ++p)
          EXPECT_TRUE(is_near(op.V.segment<6>(6 * p), ws.V[storage(op, p)], kRtol, kRtol)) << p;
      });
}

TEST(OperatorIdentities, Eq26_Lemma1_MEqualsRMinusEphiREphiStar) {
  for_each_case([](const Chain<double>&, const RandomState&, const StackedOperators<double>& op) {
    EXPECT_TRUE(is_near((op.R - op.E_phi * op.R * op.E_phi.transpose()).eval(), op.M, kRtol));
  });
}

TEST(OperatorIdentities, Eq27_Lemma1_PhiMPhiStarEqualsRPlusPhiTildeRPlusRPhiTildeStar) {
  for_each_case(
      [](const Chain<double>& model, const RandomState& s, const StackedOperators<double>& op) {
        const MatXd phi_tilde = op.phi - identity(6 * op.n);  // Eq. 27: φ̃ = φ − I
        const MatXd rhs = op.R + phi_tilde * op.R + op.R * phi_tilde.transpose();
        EXPECT_TRUE(is_near((op.phi * op.M * op.phi.transpose()).eval(), rhs, kRtol));
        // R(k) agrees with the O(n) composite-body recursion of core/crba.
        Workspace<double> ws(model);
        MatXd mass_matrix(model.nv(), model.nv());
        crba(model, ws, s.q, mass_matrix);
        for (int p = 0; p < op.n; ++p)
          EXPECT_TRUE(is_near(block(op.R, p, p), ws.R[storage(op, p)], kRtol));
      });
}

TEST(OperatorIdentities, Eq41_PplusForms) {
  for_each_case([](const Chain<double>&, const RandomState&, const StackedOperators<double>& op) {
    const MatXd& P = op.P;
    const MatXd& tb = op.tau_bar;
    const MatXd Pplus = P * tb.transpose();
    EXPECT_TRUE(is_near((tb * P).eval(), Pplus, kRtol));
    EXPECT_TRUE(is_near((tb * P * tb.transpose()).eval(), Pplus, kRtol));
    // Eq. 38, 39: τ̄* is the projection with τ̄* H* = 0 and H P τ̄* = 0.
    EXPECT_TRUE(is_near((tb * tb).eval(), tb, kRtol));
    EXPECT_TRUE(is_near((tb.transpose() * op.H.transpose()).eval(), MatXd::Zero(6 * op.n, op.dofs),
                        0.0, kRtol));
    EXPECT_TRUE(is_near((op.H * P * tb.transpose()).eval(), MatXd::Zero(op.dofs, 6 * op.n), 0.0,
                        kRtol * P.cwiseAbs().maxCoeff()));
  });
}

TEST(OperatorIdentities, Eq42_RiccatiForm) {
  for_each_case([](const Chain<double>&, const RandomState&, const StackedOperators<double>& op) {
    // P = E_ψ P E_ψ* + M, i.e. P(k+1) = ψ(k+1, k) P(k) ψ*(k+1, k) + M(k+1)
    EXPECT_TRUE(is_near((op.E_psi * op.P * op.E_psi.transpose() + op.M).eval(), op.P, kRtol));
    // P is symmetric positive definite (stated after Eq. 42).
    EXPECT_TRUE(is_near(op.P.transpose(), op.P, kRtol));
    EXPECT_EQ(Eigen::LLT<MatXd>(op.P).info(), Eigen::Success);
  });
}

// Corrected Eq. 59 (see the paper's README): M = P − E_ψ P E_φ*.
TEST(OperatorIdentities, Eq59_MEqualsPMinusEpsiPEphiStar) {
  for_each_case([](const Chain<double>&, const RandomState&, const StackedOperators<double>& op) {
    EXPECT_TRUE(is_near((op.P - op.E_psi * op.P * op.E_phi.transpose()).eval(), op.M, kRtol));
  });
}

// The O(n) algorithm's articulated-body quantities (Eq. 45) are the diagonal
// blocks of the operators.
TEST(OperatorIdentities, Eq45_ArticulatedBodyQuantitiesMatchAba) {
  for_each_case(
      [](const Chain<double>& model, const RandomState& s, const StackedOperators<double>& op) {
        Workspace<double> ws(model);
        VecXd qdd(model.nv());
        aba(model, ws, s.q, s.v, s.u, qdd);
        const MatXd Dinv = op.D.inverse();
        for (int p = 0, d = 0; p < op.n; ++p) {
          const int i = storage(op, p);
          const int r = model.link(i).joint.nv;
          SCOPED_TRACE("paper link k = " + std::to_string(p + 1));
          EXPECT_TRUE(is_near(block(op.P, p, p), ws.P[i], kRtol));
          EXPECT_TRUE(is_near((block(op.tau_bar, p, p) * block(op.P, p, p)).eval(), ws.Pplus[i],
                              kRtol, kRtol * ws.P[i].cwiseAbs().maxCoeff()));
          EXPECT_TRUE(is_near(op.G.block(6 * p, d, 6, r), ws.G[i], kRtolInverse));
          EXPECT_TRUE(is_near(Dinv.block(d, d, r, r), ws.Dinv[i], kRtolInverse));
          d += r;
        }
      });
}

// Eq. 53 with aba's own quantities (Workspace after aba()) and the link forces
// of Newton–Euler at the accelerations aba found. At rest (a = b = 0) it holds
// as printed, P(k) α(k) = f(k) − z(k), gravity included. In motion, aba's z of
// Eq. 61 has absorbed P(k) a(k), so the same decomposition reads
// P(k) (α(k) − a(k)) = f(k) − z(k).
TEST(OperatorIdentities, Eq53_ForceDecompositionPAlphaEqualsFMinusZ) {
  for (const Case& c : cases()) {
    SCOPED_TRACE(c.label);
    const Chain<double> model = c.model.with_gravity(Vec3<double>(0.3, -1.0, -9.81));
    for (bool at_rest : {true, false}) {
      SCOPED_TRACE(at_rest ? "v = 0" : "v random");
      const VecXd v = at_rest ? VecXd::Zero(model.nv()) : c.state.v;
      Workspace<double> ab(model);
      Workspace<double> ne(model);
      VecXd qdd(model.nv());
      VecXd tau(model.nv());
      aba(model, ab, c.state.q, v, c.state.u, qdd);
      rnea(model, ne, c.state.q, v, qdd, tau);
      EXPECT_TRUE(is_near(tau, c.state.u, kRtolInverse, kRtolInverse));
      for (int i = 0; i < model.n_links(); ++i) {
        const Vec6<double> lhs = ab.P[i] * (ab.alpha[i] - ab.a[i]);
        if (at_rest) {
          EXPECT_EQ(ab.a[i].cwiseAbs().maxCoeff(), 0.0);
        }
        EXPECT_TRUE(is_near(lhs, (ne.f[i] - ab.z[i]).eval(), kRtolInverse,
                            kRtolInverse * ne.f[i].cwiseAbs().maxCoeff()))
            << "storage link " << i;
      }
    }
  }
}

TEST(OperatorIdentities, Lemma3_PsiInverse) {
  for_each_case([](const Chain<double>&, const RandomState&, const StackedOperators<double>& op) {
    // ψ⁻¹ = φ⁻¹ + K H, with φ⁻¹ = I − E_φ (Eq. 20)
    const MatXd I = identity(6 * op.n);
    const MatXd psi_inverse = (I - op.E_phi) + op.K * op.H;
    EXPECT_TRUE(is_near((op.psi * psi_inverse).eval(), I, kRtol, kRtol));
    EXPECT_TRUE(is_near((I - op.E_psi).eval(), psi_inverse, kRtol, kRtol));
  });
}

TEST(OperatorIdentities, Lemma4_InnovationsFactorization) {
  for_each_case(
      [](const Chain<double>& model, const RandomState& s, const StackedOperators<double>& op) {
        Workspace<double> ws(model);
        MatXd mass_matrix(model.nv(), model.nv());
        crba(model, ws, s.q, mass_matrix);
        const MatXd& Pi = op.joint_permutation;
        const MatXd factor = identity(op.dofs) + op.H * op.phi * op.K;
        EXPECT_TRUE(is_near((factor * op.D * factor.transpose()).eval(),
                            (Pi * mass_matrix * Pi.transpose()).eval(), kRtol));
        // [I + HφK] is block lower triangular with identity diagonal blocks: the
        // strict upper part and the diagonal blocks minus I are exactly zero.
        for (int p = 0, d = 0; p < op.n; ++p) {
          const int r = model.link(storage(op, p)).joint.nv;
          EXPECT_EQ(factor.block(d, d, r, op.dofs - d).rightCols(op.dofs - d - r).cwiseAbs().sum(),
                    0.0);
          EXPECT_TRUE(is_near(factor.block(d, d, r, r), identity(r), 0.0, 0.0));
          d += r;
        }
      });
}

TEST(OperatorIdentities, Lemma5_FactorInverse) {
  for_each_case([](const Chain<double>&, const RandomState&, const StackedOperators<double>& op) {
    const MatXd I = identity(op.dofs);
    const MatXd factor = I + op.H * op.phi * op.K;
    const MatXd inverse = I - op.H * op.psi * op.K;  // [I + HφK]⁻¹ = I − HψK
    EXPECT_TRUE(is_near((factor * inverse).eval(), I, kRtol, kRtol));
    EXPECT_TRUE(is_near((inverse * factor).eval(), I, kRtol, kRtol));
  });
}

TEST(OperatorIdentities, Lemma6_MassMatrixInverse) {
  for_each_case(
      [](const Chain<double>& model, const RandomState& s, const StackedOperators<double>& op) {
        Workspace<double> ws(model);
        MatXd mass_matrix(model.nv(), model.nv());
        crba(model, ws, s.q, mass_matrix);
        const MatXd& Pi = op.joint_permutation;
        const MatXd L = identity(op.dofs) - op.H * op.psi * op.K;
        // 𝔐⁻¹ = [I − HψK]* D⁻¹ [I − HψK], in storage order
        const MatXd inverse = Pi.transpose() * L.transpose() * op.D.inverse() * L * Pi;
        EXPECT_TRUE(
            is_near((inverse * mass_matrix).eval(), identity(op.dofs), kRtolInverse, kRtolInverse));
        EXPECT_TRUE(is_near(inverse, mass_matrix.inverse().eval(), kRtolInverse));
      });
}

// Lemma 7, with two transcription slips corrected (derived from Eq. 61):
//   β̇ = [I − HψK]* D⁻¹ [T − Hψ(K T + b + P a)] − K* ψ* a,
// the paper's K T̄ being K T (z = ψ(K T + b + P a) holds T, not T̄) and its
// ψ* K* a being K* ψ* a (only that product has the right shape, 𝔑 × 6n · 6n).
TEST(OperatorIdentities, Lemma7_FullForwardDynamics) {
  for_each_case(
      [](const Chain<double>& model, const RandomState& s, const StackedOperators<double>& op) {
        Workspace<double> ws(model);
        VecXd qdd(model.nv());
        aba(model, ws, s.q, s.v, s.u, qdd);
        const MatXd& Pi = op.joint_permutation;
        const VecXd T = Pi * s.u;
        const MatXd L = identity(op.dofs) - op.H * op.psi * op.K;
        const VecXd z = op.psi * (op.K * T + op.b + op.P * op.a);
        const VecXd beta_dot = L.transpose() * op.D.inverse() * (T - op.H * z) -
                               op.K.transpose() * op.psi.transpose() * op.a;
        EXPECT_TRUE(is_near((Pi.transpose() * beta_dot).eval(), qdd, kRtolInverse, kRtolInverse));
      });
}

// The intermediate quantities of the AB recursion as operator expressions
// (Eq. 56, with the bias terms of Eq. 61): z = ψ(K T + b + P a),
// ε = T − H z, ν = D⁻¹ ε, α = ψ*(H* ν + a) — against aba's workspace.
TEST(OperatorIdentities, Eq61_AbRecursionQuantitiesAreOperatorExpressions) {
  for_each_case(
      [](const Chain<double>& model, const RandomState& s, const StackedOperators<double>& op) {
        Workspace<double> ws(model);
        VecXd qdd(model.nv());
        aba(model, ws, s.q, s.v, s.u, qdd);
        const VecXd T = op.joint_permutation * s.u;
        const VecXd z = op.psi * (op.K * T + op.b + op.P * op.a);
        const VecXd nu = op.D.inverse() * (T - op.H * z);
        const VecXd alpha = op.psi.transpose() * (op.H.transpose() * nu + op.a);
        for (int p = 0, d = 0; p < op.n; ++p) {
          const int i = storage(op, p);
          const int r = model.link(i).joint.nv;
          SCOPED_TRACE("paper link k = " + std::to_string(p + 1));
          EXPECT_TRUE(is_near(op.a.segment<6>(6 * p), ws.a[i], kRtol, kRtol));
          EXPECT_TRUE(is_near(z.segment<6>(6 * p), ws.z[i], kRtol, kRtol));
          EXPECT_TRUE(is_near(nu.segment(d, r), ws.nu[i], kRtolInverse, kRtolInverse));
          EXPECT_TRUE(is_near(alpha.segment<6>(6 * p), ws.alpha[i], kRtolInverse, kRtolInverse));
          d += r;
        }
      });
}

// The operators are instantiated for every scalar; float and long double
// agree with double to their own precision (the innovations factor, Lemma 4).
TEST(OperatorIdentities, FloatAndLongDoubleAgreeWithDouble) {
  const Chain<double> model = random_mixed_chain(4, 7).with_gravity(Vec3<double>::Zero());
  const RandomState s = random_state(model, 8);
  const StackedOperators<double> op = stacked_operators<double>(model, s.q, s.v);
  const MatXd expected = op.H * op.phi * op.K;
  const Chain<float> mf = model.cast<float>();
  const StackedOperators<float> of =
      stacked_operators<float>(mf, s.q.cast<float>(), s.v.cast<float>());
  const Chain<long double> ml = model.cast<long double>();
  const StackedOperators<long double> ol =
      stacked_operators<long double>(ml, s.q.cast<long double>(), s.v.cast<long double>());
  // float: ~1e4 ε_float of the κ-amplified rounding, as for kRtolInverse
  EXPECT_TRUE(is_near((of.H * of.phi * of.K).eval(), expected, 1e-3));
  EXPECT_TRUE(is_near((ol.H * ol.phi * ol.K).eval(), expected, kRtolInverse));
}

TEST(OperatorIdentities, RejectsArmatureAndBadInput) {
  JointLimits limits;
  limits.armature = 0.1;
  const Chain<double> with_armature = with_joint_limits(random_rp_chain(3, 1), limits);
  const RandomState s = random_state(with_armature, 1);
  EXPECT_THROW(stacked_operators<double>(with_armature, s.q, s.v), ModelError);
  const Chain<double> model = random_rp_chain(3, 1);
  EXPECT_THROW(stacked_operators<double>(model, VecXd::Zero(2), s.v), InputError);
}

}  // namespace
}  // namespace soadyn::test
