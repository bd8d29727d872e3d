// The linearisation of one rollout step (core/step_derivatives.hpp) against
// central differences, in long double and the tangent spaces, of the step
// written out independently here from parallel/integrators.hpp's equations
// (AB forward dynamics, damping −d ⊙ β, θ ⊕ with integrate_configuration).
#include "core/step_derivatives.hpp"

#include <algorithm>
#include <string>

#include <gtest/gtest.h>

#include "core/aba.hpp"
#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "tests/support/derivatives_test_support.hpp"
#include "tests/support/fd_conditioning.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

using LD = long double;

enum class Scheme { kSemiImplicitEuler, kExplicitEuler, kRk4 };

std::string scheme_name(Scheme s) {
  switch (s) {
    case Scheme::kSemiImplicitEuler: return "semi-implicit";
    case Scheme::kExplicitEuler: return "euler";
    case Scheme::kRk4: return "rk4";
  }
  return "?";
}

template <typename S>
StateStatus linearise(Scheme scheme, const Chain<S>& model, DerivativesWorkspace<S>& ws,
                      const VecX<S>& q, const VecX<S>& v, const VecX<S>& tau, S dt,
                      StepDerivatives<S>& out) {
  switch (scheme) {
    case Scheme::kSemiImplicitEuler:
      return semi_implicit_euler_derivatives_checked(model, ws, q, v, tau, dt, out);
    case Scheme::kExplicitEuler:
      return explicit_euler_derivatives_checked(model, ws, q, v, tau, dt, out);
    case Scheme::kRk4: return rk4_derivatives_checked(model, ws, q, v, tau, dt, out);
  }
  return {};
}

// The step itself, independently of the code under test.
template <typename S>
struct Stepper {
  const Chain<S>& model;
  VecX<S> tau;
  S dt;

  // β̇ = FD(θ, β, T − d ⊙ β)
  VecX<S> acceleration(const VecX<S>& q, const VecX<S>& v) const {
    Workspace<S> ws(model);
    VecX<S> qdd(model.nv());
    aba(model, ws, q, v, VecX<S>(tau - model.damping().cwiseProduct(v)), qdd);
    return qdd;
  }
  // θ ⊕ c w
  VecX<S> plus(const VecX<S>& q, const VecX<S>& w, S c) const {
    VecX<S> out(model.nq());
    for (const Link<S>& l : model.links())
      integrate_configuration(l.joint, q.data() + l.joint.iq, w.data() + l.joint.iv, c,
                              out.data() + l.joint.iq);
    return out;
  }
  std::pair<VecX<S>, VecX<S>> operator()(Scheme scheme, const VecX<S>& q, const VecX<S>& v) const {
    switch (scheme) {
      case Scheme::kSemiImplicitEuler: {
        const VecX<S> v1 = v + dt * acceleration(q, v);
        return {plus(q, v1, dt), v1};
      }
      case Scheme::kExplicitEuler: return {plus(q, v, dt), v + dt * acceleration(q, v)};
      case Scheme::kRk4: {
        const VecX<S> a1 = acceleration(q, v);
        const VecX<S> v2 = v + dt / 2 * a1;
        const VecX<S> a2 = acceleration(plus(q, v, dt / 2), v2);
        const VecX<S> v3 = v + dt / 2 * a2;
        const VecX<S> a3 = acceleration(plus(q, v2, dt / 2), v3);
        const VecX<S> v4 = v + dt * a3;
        const VecX<S> a4 = acceleration(plus(q, v3, dt), v4);
        return {plus(q, VecX<S>(v + 2 * v2 + 2 * v3 + v4), dt / 6),
                v + dt / 6 * (a1 + 2 * a2 + 2 * a3 + a4)};
      }
    }
    return {q, v};
  }
};

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m;
  m.push_back(with_joint_limits(bundled_arms()[0], JointLimits{.damping = 0.5}));
  for (const char* file : {"humanoid_arm.json", "spherical_chain.json"})
    m.push_back(load_model(model_path(file)));
  m.push_back(load_model(data_path("every_joint.json")));  // damping 2 on the prismatic joint
  m.push_back(with_joint_limits(random_mixed_chain(7, 8), JointLimits{.damping = 0.3}));
  return m;
}

// Central differences in long double with h = 1e-5, as for the forward
// dynamics derivatives (tests/core/forward_dynamics_derivatives_test.cpp):
// truncation ≲ 1e-8 of max|A| ≥ 1 (measured ≤ 2e-9 there), rounding
// κ ε_ld |x'| / h from the solves inside the step. Bound: 1e-8 relative plus
// 10 κ ε_ld max(|θ'|, |β'|, 1) / h absolute.
constexpr LD kH = 1e-5L;

class StepDerivativesTest : public ::testing::TestWithParam<Scheme> {};

// dt of 1 and 10 ms (the ⊕ Jacobians at rotations above 1 rad,
// the closed forms, are tested in tests/core/joint_derivatives_test.cpp).
TEST_P(StepDerivativesTest, MatchCentralDifferencesOfTheStep) {
  const Scheme scheme = GetParam();
  for (const Chain<double>& model : models()) {
    const Chain<LD> model_ld = model.cast<LD>();
    DerivativesWorkspace<double> ws(model);
    StepDerivatives<double> out(model);
    for (double dt : {1e-3, 1e-2}) {
      SCOPED_TRACE(model.name() + " " + scheme_name(scheme) + " dt " + std::to_string(dt));
      const RandomState s = random_state(model, 3, 2.0);
      const StateStatus st = linearise(scheme, model, ws, s.q, s.v, s.u, dt, out);
      ASSERT_TRUE(st.ok()) << st.detail;
      const VecX<LD> q = s.q.cast<LD>(), v = s.v.cast<LD>(), tau = s.u.cast<LD>();
      const Stepper<LD> step{model_ld, tau, static_cast<LD>(dt)};
      const auto [q1, v1] = step(scheme, q, v);
      const int nv = model.nv();
      // Column c of [A, B]: the step from the input moved by ±h along input c.
      MatX<LD> AB(2 * nv, 3 * nv);
      for (int c = 0; c < 3 * nv; ++c) {
        auto moved = [&](LD h) {
          if (c < nv) return step(scheme, perturbed_configuration(model_ld, q, c, h), v);
          if (c < 2 * nv) {
            VecX<LD> x = v;
            x[c - nv] += h;
            return step(scheme, q, x);
          }
          Stepper<LD> pushed = step;
          pushed.tau[c - 2 * nv] += h;
          return pushed(scheme, q, v);
        };
        const auto [qp, vp] = moved(kH);
        const auto [qm, vm] = moved(-kH);
        AB.col(c) << (configuration_difference(model_ld, q1, qp) -
                      configuration_difference(model_ld, q1, qm)) /
                         (2 * kH),
            (vp - vm) / (2 * kH);
      }
      const double scale =
          std::max({1.0, out.q_next.cwiseAbs().maxCoeff(), out.v_next.cwiseAbs().maxCoeff()});
      const double atol = 10.0 * mass_matrix_condition_number(model, s.q) * kEps<LD> * scale /
                          static_cast<double>(kH);
      EXPECT_TRUE(is_near(out.A, AB.leftCols(2 * nv), 1e-8, atol));
      EXPECT_TRUE(is_near(out.B, AB.rightCols(nv), 1e-8, atol));
      // The step itself is the one written out above: in long double both agree to the
      // rounding of the solves, 64 n κ ε_ld of max(|β'|, 1).
      DerivativesWorkspace<LD> ws_ld(model_ld);
      StepDerivatives<LD> out_ld(model_ld);
      ASSERT_TRUE(linearise(scheme, model_ld, ws_ld, q, v, tau, LD(dt), out_ld).ok());
      const double step_tol = 64.0 * nv * mass_matrix_condition_number(model, s.q) * kEps<LD> *
                              std::max(1.0, static_cast<double>(v1.cwiseAbs().maxCoeff()));
      EXPECT_TRUE(is_near(out_ld.v_next, v1, 0, step_tol));
      EXPECT_TRUE(is_near(configuration_difference(model_ld, q1, out_ld.q_next), VecX<LD>::Zero(nv),
                          0, step_tol));
    }
  }
}

TEST_P(StepDerivativesTest, FailedStageLeavesNaNAndBadInputThrows) {
  const Scheme scheme = GetParam();
  const Chain<double> model = massless_tip_chain();
  DerivativesWorkspace<double> ws(model);
  StepDerivatives<double> out(model);
  const RandomState s = random_state(model, 2);
  const StateStatus st = linearise(scheme, model, ws, s.q, s.v, s.u, 1e-3, out);
  EXPECT_EQ(st.kind, Failure::kTinyJointInertia);
  EXPECT_TRUE(contains(st.detail, "joint 'j1'"));
  EXPECT_TRUE(out.A.array().isNaN().all());
  EXPECT_TRUE(out.B.array().isNaN().all());
  EXPECT_TRUE(out.q_next.array().isNaN().all());
  const Chain<double> arm = bundled_arms()[0];
  DerivativesWorkspace<double> arm_ws(arm);
  StepDerivatives<double> arm_out(arm);
  const RandomState a = random_state(arm, 2);
  for (double dt : {0.0, -1e-3, std::numeric_limits<double>::quiet_NaN()}) {
    try {
      linearise(scheme, arm, arm_ws, a.q, a.v, a.u, dt, arm_out);
      ADD_FAILURE() << "dt " << dt << " accepted";
    } catch (const InputError& e) {
      EXPECT_TRUE(contains(e.what(), "dt must be a positive finite number"));
    }
  }
  EXPECT_THROW(linearise(scheme, arm, arm_ws, a.q, a.v, VecX<double>(a.u.head(3)), 1e-3, arm_out),
               InputError);
}

INSTANTIATE_TEST_SUITE_P(AllSchemes, StepDerivativesTest,
                         ::testing::Values(Scheme::kSemiImplicitEuler, Scheme::kExplicitEuler,
                                           Scheme::kRk4),
                         [](const auto& param_info) {
                           std::string name = scheme_name(param_info.param);
                           for (char& ch : name)
                             if (ch == '-') ch = '_';
                           return name;
                         });

// The throwing forms raise NumericalError naming the joint.
TEST(StepDerivatives, ThrowingFormsRaiseNumericalError) {
  const Chain<double> model = massless_tip_chain();
  DerivativesWorkspace<double> ws(model);
  StepDerivatives<double> out(model);
  const RandomState s = random_state(model, 2);
  EXPECT_THROW(semi_implicit_euler_derivatives(model, ws, s.q, s.v, s.u, 1e-3, out),
               NumericalError);
  EXPECT_THROW(explicit_euler_derivatives(model, ws, s.q, s.v, s.u, 1e-3, out), NumericalError);
  EXPECT_THROW(rk4_derivatives(model, ws, s.q, s.v, s.u, 1e-3, out), NumericalError);
}

}  // namespace
}  // namespace soadyn::test
