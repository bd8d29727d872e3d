// Analytical derivatives of forward dynamics (core/forward_dynamics_derivatives.hpp)
// against central differences of the AB algorithm (core/aba.hpp) in long
// double, the identities ∂β̇/∂x = −𝔐⁻¹ ∂T/∂x and 𝔐⁻¹ 𝔐 = I with 𝔐 from the CRB
// method and 𝔐⁻¹ from Lemma 6, and the failure cases.
#include "core/forward_dynamics_derivatives.hpp"

#include <string>

#include <gtest/gtest.h>

#include "core/aba.hpp"
#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/inverse_dynamics_derivatives.hpp"
#include "core/minv.hpp"
#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "tests/support/derivatives_test_support.hpp"
#include "tests/support/fd_conditioning.hpp"
#include "tests/support/joint_type_param.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

using LD = long double;

template <typename S>
FdDerivatives<S> derivatives(const Chain<S>& model, const VecX<S>& q, const VecX<S>& v,
                             const VecX<S>& tau) {
  DerivativesWorkspace<S> ws(model);
  FdDerivatives<S> out(model);
  forward_dynamics_derivatives(model, ws, q, v, tau, out);
  return out;
}

template <typename S>
VecX<S> fd(const Chain<S>& model, const VecX<S>& q, const VecX<S>& v, const VecX<S>& tau) {
  Workspace<S> ws(model);
  VecX<S> qdd(model.nv());
  aba(model, ws, q, v, tau, qdd);
  return qdd;
}

// Central differences of aba in long double with h = 1e-5: truncation
// h²/6·|β̇‴| is ≤ 2e-9 of max|∂β̇| on these models (measured), and rounding is
// κ ε_ld |β̇| / h, since the solve amplifies ε_ld by κ(𝔐) (h = 1e-7 would make
// it 1e-6 at κ = 5e5). The double analytical result is within 2e-11 of the
// long double one (measured, κ ≤ 2e6). Bound: 1e-8 relative plus
// 10 κ ε_ld |β̇|∞ / h absolute; a missing term is ≥ 1e-3.
constexpr LD kH = 1e-5L;

struct Tolerance {
  double rtol, atol;
};

Tolerance tolerance(const Chain<double>& model, const VecX<double>& q, const VecX<double>& qdd) {
  return {1e-8, 10.0 * mass_matrix_condition_number(model, q) * kEps<LD> *
                    qdd.cwiseAbs().maxCoeff() / static_cast<double>(kH)};
}

TEST(ForwardDynamicsDerivatives, MatchCentralDifferencesInLongDouble) {
  for (const Chain<double>& model : derivatives_test_models()) {
    const Chain<LD> model_ld = model.cast<LD>();
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed, 2.0);
      const VecX<LD> q = s.q.cast<LD>(), v = s.v.cast<LD>(), tau = s.u.cast<LD>();
      const MatX<LD> dq = tangent_difference<LD>(
          model_ld, q, kH, [&](const VecX<LD>& x) { return fd(model_ld, x, v, tau); });
      const MatX<LD> dv =
          vector_difference<LD>(v, kH, [&](const VecX<LD>& x) { return fd(model_ld, q, x, tau); });
      const MatX<LD> dtau =
          vector_difference<LD>(tau, kH, [&](const VecX<LD>& x) { return fd(model_ld, q, v, x); });
      const FdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      const Tolerance tol = tolerance(model, s.q, d.qdd);
      EXPECT_TRUE(is_near(d.dqdd_dq, dq, tol.rtol, tol.atol));
      EXPECT_TRUE(is_near(d.dqdd_dv, dv, tol.rtol, tol.atol));
      EXPECT_TRUE(is_near(d.dqdd_dtau, dtau, tol.rtol, tol.atol));
      EXPECT_TRUE(is_near(d.qdd, fd(model, s.q, s.v, s.u), 64.0 * model.nv() * kEps<double>));
    }
  }
}

// ∂β̇/∂T · 𝔐 = I with 𝔐 from the CRB method, and ∂β̇/∂x = −𝔐⁻¹ ∂T/∂x with 𝔐⁻¹ from
// Lemma 6 (core/minv.hpp; the code under test factors its own 𝔐): 8 n κ ε.
TEST(ForwardDynamicsDerivatives, SatisfyTheInverseDynamicsIdentities) {
  for (const Chain<double>& model : derivatives_test_models()) {
    Workspace<double> ws(model);
    DerivativesWorkspace<double> dws(model);
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed, 2.0);
      const FdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      MatX<double> mass(model.nv(), model.nv());
      crba(model, ws, s.q, mass);
      const double tol = 8.0 * model.nv() * mass_matrix_condition_number(model, s.q) * kEps<double>;
      const MatX<double> I = MatX<double>::Identity(model.nv(), model.nv());
      EXPECT_TRUE(is_near((d.dqdd_dtau * mass).eval(), I, 0, tol));
      IdDerivatives<double> id(model);
      inverse_dynamics_derivatives(model, dws, s.q, s.v, d.qdd, id);
      MatX<double> minv(model.nv(), model.nv());
      mass_matrix_inverse(model, ws, s.q, minv);
      EXPECT_TRUE(is_near(d.dqdd_dtau, minv, tol));
      EXPECT_EQ(d.dqdd_dtau, d.dqdd_dtau.transpose());
      EXPECT_TRUE(is_near(d.dqdd_dq, MatX<double>(-minv * id.dtau_dq), tol));
      EXPECT_TRUE(is_near(d.dqdd_dv, MatX<double>(-minv * id.dtau_dv), tol));
    }
  }
}

class FdDerivativesJointType : public ::testing::TestWithParam<JointType> {};

TEST_P(FdDerivativesJointType, MatchCentralDifferences) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    RandomChainOptions o;
    o.n_links = 5;
    o.seed = 80 + seed;
    o.types = {GetParam()};
    const Chain<double> model = random_chain(o);
    const Chain<LD> model_ld = model.cast<LD>();
    SCOPED_TRACE(model.name());
    const RandomState s = random_state(model, seed, 2.0);
    const VecX<LD> q = s.q.cast<LD>(), v = s.v.cast<LD>(), tau = s.u.cast<LD>();
    const FdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
    const Tolerance tol = tolerance(model, s.q, d.qdd);
    EXPECT_TRUE(
        is_near(d.dqdd_dq,
                tangent_difference<LD>(model_ld, q, kH,
                                       [&](const VecX<LD>& x) { return fd(model_ld, x, v, tau); }),
                tol.rtol, tol.atol));
    EXPECT_TRUE(is_near(
        d.dqdd_dv,
        vector_difference<LD>(v, kH, [&](const VecX<LD>& x) { return fd(model_ld, q, x, tau); }),
        tol.rtol, tol.atol));
  }
}

INSTANTIATE_TEST_SUITE_P(AllJointTypes, FdDerivativesJointType,
                         ::testing::ValuesIn(all_joint_types()), joint_type_param_name);

// 64 and 256 links: every 8th column against differences, the whole matrices
// against the identities.
TEST(ForwardDynamicsDerivatives, HoldOnChainsTo256Links) {
  for (int n : {64, 256}) {
    for (const Chain<double>& model : {random_rp_chain(n, 3), random_mixed_chain(n, 4)}) {
      SCOPED_TRACE(model.name());
      const RandomState s = random_state(model, 9);
      const FdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      const Chain<LD> model_ld = model.cast<LD>();
      const VecX<LD> q = s.q.cast<LD>(), v = s.v.cast<LD>(), tau = s.u.cast<LD>();
      const Tolerance tol = tolerance(model, s.q, d.qdd);
      for (int c = 0; c < model.nv(); c += 8) {
        const VecX<LD> dq = (fd(model_ld, perturbed_configuration(model_ld, q, c, kH), v, tau) -
                             fd(model_ld, perturbed_configuration(model_ld, q, c, -kH), v, tau)) /
                            (2 * kH);
        EXPECT_TRUE(is_near(d.dqdd_dq.col(c), dq, tol.rtol, tol.atol)) << "column " << c;
      }
      Workspace<double> ws(model);
      MatX<double> mass(model.nv(), model.nv());
      crba(model, ws, s.q, mass);
      const MatX<double> I = MatX<double>::Identity(model.nv(), model.nv());
      EXPECT_TRUE(
          is_near((d.dqdd_dtau * mass).eval(), I, 0,
                  8.0 * model.nv() * mass_matrix_condition_number(model, s.q) * kEps<double>));
    }
  }
}

// The accuracy targets. f64 within 1e-10 of long double (matrix
// max-norm) on the bundled robots: measured ≤ 2e-14 on the arms and the
// humanoid, 3e-13 on the spherical chain (κ(𝔐) ~ 3e4).
TEST(ForwardDynamicsDerivatives, DoubleIsWithin1e10OfLongDoubleOnTheBundledRobots) {
  std::vector<Chain<double>> robots = bundled_arms();
  for (const char* file : {"humanoid_arm.json", "spherical_chain.json"})
    robots.push_back(load_model(model_path(file)));
  for (const Chain<double>& model : robots) {
    for (std::uint64_t seed = 1; seed <= 5; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed);
      const FdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      const FdDerivatives<LD> l = derivatives(model.cast<LD>(), VecX<LD>(s.q.cast<LD>()),
                                              VecX<LD>(s.v.cast<LD>()), VecX<LD>(s.u.cast<LD>()));
      EXPECT_TRUE(is_near(d.dqdd_dq, l.dqdd_dq, 1e-10));
      EXPECT_TRUE(is_near(d.dqdd_dv, l.dqdd_dv, 1e-10));
      EXPECT_TRUE(is_near(d.dqdd_dtau, l.dqdd_dtau, 1e-10));
    }
  }
}

// f32 within 1e-3 of f64 on the arms is the target; measured ≤ 6e-6 over 20
// states (ε_f grown by κ(𝔐) ≲ 10³), so the bound is 5e-5.
TEST(ForwardDynamicsDerivatives, FloatAgreesWithDoubleOnArms) {
  std::vector<Chain<double>> arms = bundled_arms();
  arms.push_back(load_model(model_path("humanoid_arm.json")));
  for (const Chain<double>& model : arms) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed);
      const FdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      const FdDerivatives<float> f =
          derivatives(model.cast<float>(), VecX<float>(s.q.cast<float>()),
                      VecX<float>(s.v.cast<float>()), VecX<float>(s.u.cast<float>()));
      EXPECT_TRUE(is_near(f.dqdd_dq, d.dqdd_dq, 5e-5));
      EXPECT_TRUE(is_near(f.dqdd_dv, d.dqdd_dv, 5e-5));
      EXPECT_TRUE(is_near(f.dqdd_dtau, d.dqdd_dtau, 5e-5));
    }
  }
}

// A tip link with neither mass nor inertia has D(k) = 0: the state fails
// naming the joint, with NaN outputs from the checked form — never numbers.
TEST(ForwardDynamicsDerivatives, SingularJointInertiaIsReportedNamingTheJoint) {
  const Chain<double> model = massless_tip_chain();
  const RandomState s = random_state(model, 1);
  DerivativesWorkspace<double> ws(model);
  FdDerivatives<double> out(model);
  try {
    forward_dynamics_derivatives(model, ws, s.q, s.v, s.u, out);
    ADD_FAILURE() << "no NumericalError";
  } catch (const NumericalError& e) {
    EXPECT_TRUE(contains(e.what(), "joint 'j1'"));
  }
  const StateStatus st = forward_dynamics_derivatives_checked(model, ws, s.q, s.v, s.u, out);
  EXPECT_EQ(st.kind, Failure::kTinyJointInertia);
  EXPECT_TRUE(contains(st.detail, "joint 'j1'"));
  EXPECT_TRUE(out.dqdd_dq.array().isNaN().all());
  EXPECT_TRUE(out.dqdd_dtau.array().isNaN().all());
  EXPECT_TRUE(out.qdd.array().isNaN().all());
}

// Valid input whose accelerations overflow: kNonFinite, NaN outputs, no exception.
TEST(ForwardDynamicsDerivatives, OverflowingStateIsNonFinite) {
  const Chain<double> model = bundled_arms()[0];
  DerivativesWorkspace<double> ws(model);
  FdDerivatives<double> out(model);
  RandomState s = random_state(model, 1);
  s.v[0] = 1e200;
  const StateStatus st = forward_dynamics_derivatives_checked(model, ws, s.q, s.v, s.u, out);
  EXPECT_EQ(st.kind, Failure::kNonFinite);
  EXPECT_TRUE(out.dqdd_dv.array().isNaN().all());
  EXPECT_THROW(forward_dynamics_derivatives(model, ws, s.q, s.v, s.u, out), NumericalError);
}

TEST(ForwardDynamicsDerivatives, RejectBadInputNamingTheArgument) {
  const Chain<double> model = load_model(model_path("spherical_chain.json"));
  DerivativesWorkspace<double> ws(model);
  FdDerivatives<double> out(model);
  const RandomState s = random_state(model, 1);
  auto message = [&](const VecX<double>& q, const VecX<double>& v, const VecX<double>& tau) {
    try {
      forward_dynamics_derivatives_checked(model, ws, q, v, tau, out);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_TRUE(contains(message(s.q, s.v, VecX<double>::Zero(2)), "tau has 2 entries"));
  VecX<double> bad = s.v;
  bad[0] = std::numeric_limits<double>::infinity();
  EXPECT_TRUE(contains(message(s.q, bad, s.u), "v[0] is not a finite number"));
  VecX<double> q = s.q;
  q.segment<4>(4) *= 1.01;  // the second ball joint
  EXPECT_TRUE(contains(message(q, s.v, s.u), "joint 'ball2'"));
  FdDerivatives<double> small(model);
  small.qdd.resize(1);
  EXPECT_THROW(forward_dynamics_derivatives(model, ws, s.q, s.v, s.u, small), InputError);
}

}  // namespace
}  // namespace soadyn::test
