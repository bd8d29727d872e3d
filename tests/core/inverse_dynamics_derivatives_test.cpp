// Analytical derivatives of inverse dynamics (core/inverse_dynamics_derivatives.hpp)
// against central differences of Newton–Euler (core/rnea.hpp) in long double,
// the CRB mass matrix (core/crba.hpp), a closed-form pendulum and exact
// identities, on the bundled robots, every joint type and chains to 256 links.
#include "core/inverse_dynamics_derivatives.hpp"

#include <string>

#include <gtest/gtest.h>

#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "io/model_file.hpp"
#include "tests/support/derivatives_test_support.hpp"
#include "tests/support/joint_type_param.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/planar_pendulum.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

using LD = long double;

template <typename S>
IdDerivatives<S> derivatives(const Chain<S>& model, const VecX<S>& q, const VecX<S>& v,
                             const VecX<S>& qdd) {
  DerivativesWorkspace<S> ws(model);
  IdDerivatives<S> out(model);
  inverse_dynamics_derivatives(model, ws, q, v, qdd, out);
  return out;
}

template <typename S>
VecX<S> id(const Chain<S>& model, const VecX<S>& q, const VecX<S>& v, const VecX<S>& qdd) {
  Workspace<S> ws(model);
  VecX<S> tau(model.nv());
  rnea(model, ws, q, v, qdd, tau);
  return tau;
}

// Central differences of rnea in long double with h = 1e-7: truncation
// h²/6·|T‴| is ~1e-14 relative, rounding ε_ld·|T|/h ≈ 1e-12 |T| absolute.
// Measured over the models below: ≤ 1e-10 of max|∂T| (with ≤ 3e-15 between
// the double and the long double analytical results). The bound, 1e-9 of
// max|∂T| plus 1e-9 |T| for the rounding of entries that are zero, leaves a
// margin of 10 over the differences, while a missing term is ≥ 1e-3.
constexpr LD kH = 1e-7L;
constexpr double kFdTol = 1e-9;

template <typename S>
double atol(const IdDerivatives<S>& d) {
  return kFdTol * static_cast<double>(d.tau.cwiseAbs().maxCoeff());
}

struct Differences {
  MatX<LD> dtau_dq, dtau_dv;
};

Differences central_differences(const Chain<double>& model64, const RandomState& s) {
  const Chain<LD> model = model64.cast<LD>();
  const VecX<LD> q = s.q.cast<LD>(), v = s.v.cast<LD>(), qdd = s.u.cast<LD>();
  return {
      tangent_difference<LD>(model, q, kH, [&](const VecX<LD>& x) { return id(model, x, v, qdd); }),
      vector_difference<LD>(v, kH, [&](const VecX<LD>& x) { return id(model, q, x, qdd); })};
}

TEST(InverseDynamicsDerivatives, MatchCentralDifferencesInLongDouble) {
  for (const Chain<double>& model : derivatives_test_models()) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed, 2.0);
      const Differences fd = central_differences(model, s);
      const IdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      EXPECT_TRUE(is_near(d.dtau_dq, fd.dtau_dq, kFdTol, atol(d)));
      EXPECT_TRUE(is_near(d.dtau_dv, fd.dtau_dv, kFdTol, atol(d)));
      // The long double analytical result agrees with the differences as well.
      const Chain<LD> model_ld = model.cast<LD>();
      const IdDerivatives<LD> d_ld = derivatives(
          model_ld, VecX<LD>(s.q.cast<LD>()), VecX<LD>(s.v.cast<LD>()), VecX<LD>(s.u.cast<LD>()));
      EXPECT_TRUE(is_near(d_ld.dtau_dq, fd.dtau_dq, kFdTol, atol(d)));
      EXPECT_TRUE(is_near(d_ld.dtau_dv, fd.dtau_dv, kFdTol, atol(d)));
      // and with the double one to 1e-12 (measured ≤ 3e-15: no cancellation but the sums').
      EXPECT_TRUE(is_near(d.dtau_dq, d_ld.dtau_dq, 1e-12, 1e-12 * atol(d) / kFdTol));
      EXPECT_TRUE(is_near(d.dtau_dv, d_ld.dtau_dv, 1e-12, 1e-12 * atol(d) / kFdTol));
    }
  }
}

// T and ∂T/∂β̇ are computed on the way: they are Newton–Euler's T and the CRB 𝔐.
// Both are sums of the same O(n) link terms in another order: ≤ 64 n ε of the largest.
TEST(InverseDynamicsDerivatives, TauIsNewtonEulerAndDtauDqddIsTheMassMatrix) {
  for (const Chain<double>& model : derivatives_test_models()) {
    Workspace<double> ws(model);
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed, 2.0);
      const IdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      const double tol = 64.0 * model.n_links() * kEps<double>;
      EXPECT_TRUE(is_near(d.tau, id(model, s.q, s.v, s.u), tol));
      MatX<double> mass(model.nv(), model.nv());
      crba(model, ws, s.q, mass);
      EXPECT_TRUE(is_near(d.dtau_dqdd, mass, tol));
      EXPECT_EQ(d.dtau_dqdd, d.dtau_dqdd.transpose());
    }
  }
}

// T is quadratic in β (Eq. 21: 𝔆 = Coriolis and centrifugal terms), so by
// Euler's theorem on homogeneous functions ∂T/∂β · β = 2 [T(θ, β, β̇) − T(θ, 0, β̇)],
// an identity no finite difference enters.
TEST(InverseDynamicsDerivatives, VelocityDerivativeIsTwiceTheVelocityTerms) {
  for (const Chain<double>& model : derivatives_test_models()) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed, 2.0);
      const IdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      const VecX<double> velocity_terms =
          id(model, s.q, s.v, s.u) -
          id(model, s.q, VecX<double>(VecX<double>::Zero(model.nv())), s.u);
      EXPECT_TRUE(is_near((d.dtau_dv * s.v).eval(), (2.0 * velocity_terms).eval(),
                          64.0 * model.n_links() * kEps<double>,
                          64.0 * model.n_links() * kEps<double> * d.tau.cwiseAbs().maxCoeff()));
    }
  }
}

// At rest (β = 0) nothing depends on β to first order; at rest with no
// gravity and β̇ = 0 all forces vanish and so do their θ derivatives — exactly.
TEST(InverseDynamicsDerivatives, RestStatesHaveZeroDerivatives) {
  for (const Chain<double>& model : derivatives_test_models()) {
    SCOPED_TRACE(model.name());
    const RandomState s = random_state(model, 4);
    const VecX<double> zero = VecX<double>::Zero(model.nv());
    EXPECT_TRUE(derivatives(model, s.q, zero, s.u).dtau_dv.isZero(0));
    const Chain<double> weightless = model.with_gravity(Vec3<double>::Zero());
    const IdDerivatives<double> d = derivatives(weightless, s.q, zero, zero);
    EXPECT_TRUE(d.dtau_dq.isZero(0));
    EXPECT_TRUE(d.tau.isZero(0));
  }
}

// The 1-link pendulum of tests/support/planar_pendulum.hpp:
// T = (I1 + m1 c1²) θ̈ + m1 g c1 cos θ, so ∂T/∂θ = −m1 g c1 sin θ, ∂T/∂θ̇ = 0.
TEST(InverseDynamicsDerivatives, OneLinkPendulumMatchesTheClosedForm) {
  const PlanarParams p;
  const Chain<double> model = one_link_pendulum(p);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    const RandomState s = random_state(model, seed, 3.0);
    SCOPED_TRACE("theta " + std::to_string(s.q[0]));
    const IdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
    EXPECT_NEAR(d.dtau_dq(0, 0), -p.m1 * p.g * p.c1 * std::sin(s.q[0]), 1e-14);
    EXPECT_NEAR(d.dtau_dv(0, 0), 0.0, 1e-14);
    EXPECT_NEAR(d.dtau_dqdd(0, 0), p.I1 + p.m1 * p.c1 * p.c1, 1e-15);
  }
}

// Each joint type alone in a chain of 5 (every joint of that type), so that
// a term of one type cannot hide behind another's.
class IdDerivativesJointType : public ::testing::TestWithParam<JointType> {};

TEST_P(IdDerivativesJointType, MatchCentralDifferences) {
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    RandomChainOptions o;
    o.n_links = 5;
    o.seed = 70 + seed;
    o.types = {GetParam()};
    const Chain<double> model = random_chain(o);
    SCOPED_TRACE(model.name());
    const RandomState s = random_state(model, seed, 2.0);
    const Differences fd = central_differences(model, s);
    const IdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
    EXPECT_TRUE(is_near(d.dtau_dq, fd.dtau_dq, kFdTol, atol(d)));
    EXPECT_TRUE(is_near(d.dtau_dv, fd.dtau_dv, kFdTol, atol(d)));
  }
}

INSTANTIATE_TEST_SUITE_P(AllJointTypes, IdDerivativesJointType,
                         ::testing::ValuesIn(all_joint_types()), joint_type_param_name);

// Long chains: 64 and 256 links, revolute/prismatic and every joint type.
// Central differences on every 8th column (the cost is 2 Newton–Euler passes
// per column in long double). Same step and bound as above: the measured
// differences stay below 1e-11 relative at 256 links.
TEST(InverseDynamicsDerivatives, HoldOnChainsTo256Links) {
  for (int n : {64, 256}) {
    for (const Chain<double>& model : {random_rp_chain(n, 3), random_mixed_chain(n, 4)}) {
      SCOPED_TRACE(model.name());
      const RandomState s = random_state(model, 9);
      const IdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      const Chain<LD> model_ld = model.cast<LD>();
      const VecX<LD> q = s.q.cast<LD>(), v = s.v.cast<LD>(), qdd = s.u.cast<LD>();
      for (int c = 0; c < model.nv(); c += 8) {
        const VecX<LD> dq = (id(model_ld, perturbed_configuration(model_ld, q, c, kH), v, qdd) -
                             id(model_ld, perturbed_configuration(model_ld, q, c, -kH), v, qdd)) /
                            (2 * kH);
        VecX<LD> vp = v, vm = v;
        vp[c] += kH;
        vm[c] -= kH;
        const VecX<LD> dv = (id(model_ld, q, vp, qdd) - id(model_ld, q, vm, qdd)) / (2 * kH);
        EXPECT_TRUE(is_near(d.dtau_dq.col(c), dq, kFdTol, atol(d))) << "column " << c;
        EXPECT_TRUE(is_near(d.dtau_dv.col(c), dv, kFdTol, atol(d))) << "column " << c;
      }
    }
  }
}

// Float and double run the same recursion: on the arms float stays within
// 1e-5 of double relative to each matrix (measured ≤ 7e-7 over 20 states:
// ε_f ≈ 1.2e-7 grown by the O(n) sums).
TEST(InverseDynamicsDerivatives, FloatAgreesWithDouble) {
  std::vector<Chain<double>> arms = bundled_arms();
  arms.push_back(load_model(model_path("humanoid_arm.json")));
  for (const Chain<double>& model : arms) {
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed);
      const IdDerivatives<double> d = derivatives(model, s.q, s.v, s.u);
      const Chain<float> model_f = model.cast<float>();
      const IdDerivatives<float> f =
          derivatives(model_f, VecX<float>(s.q.cast<float>()), VecX<float>(s.v.cast<float>()),
                      VecX<float>(s.u.cast<float>()));
      EXPECT_TRUE(is_near(f.dtau_dq, d.dtau_dq, 1e-5));
      EXPECT_TRUE(is_near(f.dtau_dv, d.dtau_dv, 1e-5));
      EXPECT_TRUE(is_near(f.dtau_dqdd, d.dtau_dqdd, 1e-5));
    }
  }
}

TEST(InverseDynamicsDerivatives, RejectBadInputNamingTheArgument) {
  const Chain<double> model = load_model(model_path("humanoid_arm.json"));
  DerivativesWorkspace<double> ws(model);
  IdDerivatives<double> out(model);
  const RandomState s = random_state(model, 1);
  auto message = [&](const VecX<double>& q, const VecX<double>& v, const VecX<double>& qdd) {
    try {
      inverse_dynamics_derivatives(model, ws, q, v, qdd, out);
    } catch (const InputError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  EXPECT_TRUE(contains(message(VecX<double>::Zero(3), s.v, s.u), "q has 3 entries"));
  EXPECT_TRUE(contains(message(s.q, VecX<double>::Zero(model.nv() + 1), s.u), "v has"));
  VecX<double> bad = s.u;
  bad[2] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_TRUE(contains(message(s.q, s.v, bad), "qdd[2] is not a finite number"));
  VecX<double> q = s.q;
  q.segment<4>(3) *= 0.5;  // the free joint's quaternion
  EXPECT_TRUE(contains(message(q, s.v, s.u), "has norm 0.5"));
  IdDerivatives<double> small(model);
  small.dtau_dv.resize(2, 2);
  EXPECT_THROW(inverse_dynamics_derivatives(model, ws, s.q, s.v, s.u, small), InputError);
}

}  // namespace
}  // namespace soadyn::test
