// Every forward dynamics method of the dispatcher against the articulated-body
// algorithm: bundled arms, random chains of every joint type, a free-floating
// base carrying spherical and revolute joints, armature; float and long double;
// the closed-form 2-link pendulum.
#include "core/forward_dynamics.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <string>

#include "core/aba.hpp"
#include "core/error.hpp"
#include "core/random_chain.hpp"
#include "tests/support/fd_conditioning.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/planar_pendulum.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

// A free-floating base, then a ball joint and revolute joints, built by hand.
Chain<double> free_spherical_revolute_chain() {
  ChainBuilder<double> b("free_spherical_revolute");
  RigidInertia<double> body{2.0, Vec3<double>(0.1, 0.0, 0.05),
                            Vec3<double>(0.03, 0.04, 0.05).asDiagonal()};
  Transform<double> X;
  X.p = Vec3<double>(0, 0, 0.4);
  X.R = rotation_from_rpy(0.3, -0.2, 0.5);
  b.add_link("base", "float", JointType::kFree, Transform<double>{}, body);
  b.add_link("shoulder", "ball", JointType::kSpherical, X, body);
  b.add_link("upper_arm", "elbow", JointType::kRevolute, X, body, Vec3<double>(0, 1, 0));
  b.add_link("forearm", "wrist", JointType::kRevolute, X, body, Vec3<double>(1, 0, 1));
  return b.build();
}

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m = bundled_arms();
  RandomChainOptions o;
  o.types = {JointType::kRevolute,  JointType::kPrismatic, JointType::kCylindrical,
             JointType::kUniversal, JointType::kSpherical, JointType::kPlanar,
             JointType::kFree};
  for (int n : {1, 2, 4, 8, 12}) {
    o.n_links = n;
    o.seed = 80 + static_cast<std::uint64_t>(n);
    m.push_back(random_chain(o));
  }
  m.push_back(free_spherical_revolute_chain());
  m.push_back(with_joint_limits(random_mixed_chain(6, 4), JointLimits{.armature = 0.2}));
  return m;
}

// The CG methods get a cap of 100 𝔑 so that they converge on every chain here
// (κ up to ~10⁵ needs ~3 𝔑 iterations in double; see docs/complexity.md).
FdOptions converging_options(const Chain<double>& model) {
  FdOptions o;
  o.cg_max_iterations = 100 * model.nv();
  return o;
}

// Tolerance of ‖β̇ − β̇_aba‖₂ / ‖β̇_aba‖₂: the direct solvers and ABA are
// backward stable (tests/support/fd_conditioning.hpp); a CG iterate is within
// κ ‖r‖/‖T̄‖ of the exact answer (Δβ̇ = 𝔐⁻¹ r), plus ABA's own error.
template <typename S>
double fd_tolerance(FdMethod m, const CgResult& r, int nv, const FdConditioning& c) {
  const double direct = c.direct_tolerance(nv, kEps<S>);
  return is_iterative(m) ? c.kappa * r.residual + direct : direct;
}

class ForwardDynamics : public ::testing::TestWithParam<FdMethod> {};

TEST_P(ForwardDynamics, AgreesWithAba) {
  const FdMethod method = GetParam();
  for (const Chain<double>& model : models()) {
    Workspace<double> ws(model);
    for (std::uint64_t seed = 1; seed <= 3; ++seed) {
      SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
      const RandomState s = random_state(model, seed);
      VecX<double> expected(model.nv()), actual(model.nv());
      aba(model, ws, s.q, s.v, s.u, expected);
      const CgResult r =
          forward_dynamics(method, model, ws, s.q, s.v, s.u, actual, converging_options(model));
      EXPECT_TRUE(r.converged) << "residual " << r.residual << " after " << r.iterations;
      EXPECT_EQ(r.iterations > 0, is_iterative(method));
      const FdConditioning c = fd_conditioning(model, s.q, s.v, s.u);
      EXPECT_LE((actual - expected).norm() / expected.norm(),
                fd_tolerance<double>(method, r, model.nv(), c))
          << "κ " << c.kappa << ", amplification " << c.amplification;
    }
  }
}

template <typename S>
void expect_agrees_in(FdMethod method, const Chain<double>& model_f64) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  const RandomState s = random_state(model_f64, 7);
  const VecX<S> q = s.q.cast<S>(), v = s.v.cast<S>(), tau = s.u.cast<S>();
  VecX<S> expected(model.nv()), actual(model.nv());
  aba(model, ws, q, v, tau, expected);
  const CgResult r =
      forward_dynamics(method, model, ws, q, v, tau, actual, converging_options(model_f64));
  EXPECT_TRUE(r.converged) << "residual " << r.residual;
  EXPECT_LE(static_cast<double>((actual - expected).norm() / expected.norm()),
            fd_tolerance<S>(method, r, model.nv(), fd_conditioning(model_f64, s.q, s.v, s.u)));
}

// Float on the arms (κ < 10³: 8 n κ ε_f ≈ 5e-3 without cancellation), long
// double everywhere.
TEST_P(ForwardDynamics, AgreesWithAbaInFloatAndLongDouble) {
  for (const Chain<double>& model : bundled_arms()) {
    SCOPED_TRACE(model.name() + " float");
    expect_agrees_in<float>(GetParam(), model);
  }
  for (const Chain<double>& model : models()) {
    SCOPED_TRACE(model.name() + " long double");
    expect_agrees_in<long double>(GetParam(), model);
  }
}

TEST_P(ForwardDynamics, TwoLinkPendulumMatchesLagrange) {
  const PlanarParams p;
  const Chain<double> model = two_link_pendulum(p);
  Workspace<double> ws(model);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const RandomState s = random_state(model, seed, 2.0);
    VecX<double> qdd(2);
    forward_dynamics(GetParam(), model, ws, s.q, s.v, s.u, qdd);
    // κ ≲ 50 and O(10) flops per entry: 1e-12 relative (plus 1e-12 absolute
    // for accelerations near zero) is ample; CG's default tolerance 2.2e-13
    // adds at most κ·2.2e-13 ≈ 1e-11.
    const double rtol = is_iterative(GetParam()) ? 2e-11 : 1e-12;
    EXPECT_TRUE(is_near(qdd, two_link_closed_form(p, s.q, s.v).qdd(s.u), rtol, 1e-12));
  }
}

INSTANTIATE_TEST_SUITE_P(AllMethods, ForwardDynamics, ::testing::ValuesIn(all_fd_methods()),
                         [](const auto& param_info) {
                           std::string name(fd_method_name(param_info.param));
                           std::replace(name.begin(), name.end(), '-', '_');
                           return name;
                         });

TEST(ForwardDynamicsNames, AreTheDocumentedOnesAndRoundTrip) {
  std::string names;
  for (FdMethod m : all_fd_methods()) {
    names += (names.empty() ? "" : "|") + std::string(fd_method_name(m));
    EXPECT_EQ(parse_fd_method(fd_method_name(m)), m);
  }
  EXPECT_EQ(names, "aba|cholesky|cholesky-direct|cholesky-symmetric|cg|pcg|innovations|minv");
  try {
    parse_fd_method("gauss");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find(names), std::string::npos) << e.what();
  }
}

// The CG diagnostics reach the caller, including a missed tolerance.
TEST(ForwardDynamicsNames, CgDiagnosticsReachTheCaller) {
  const Chain<double> model = bundled_arms()[0];
  Workspace<double> ws(model);
  const RandomState s = random_state(model, 2);
  VecX<double> qdd(model.nv());
  FdOptions o;
  o.cg_max_iterations = 3;
  const CgResult r = forward_dynamics(FdMethod::kCg, model, ws, s.q, s.v, s.u, qdd, o);
  EXPECT_EQ(r.iterations, 3);
  EXPECT_FALSE(r.converged);
  EXPECT_GT(r.residual, default_cg_tolerance<double>());
  o.cg_tolerance = 0.5;
  o.cg_max_iterations = 0;
  const CgResult loose = forward_dynamics(FdMethod::kPcg, model, ws, s.q, s.v, s.u, qdd, o);
  EXPECT_TRUE(loose.converged);
  EXPECT_LE(loose.residual, 0.5);
  EXPECT_LT(loose.iterations, model.nv());
}

}  // namespace
}  // namespace soadyn::test
