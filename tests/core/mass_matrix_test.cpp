// The direct (Eq. 23) and symmetry-based mass matrices against the CRB method
// (Eq. 28), the closed-form 2-link pendulum, and Newton–Euler at rest.
#include "core/mass_matrix.hpp"

#include <gtest/gtest.h>

#include <string>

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

// Each entry of 𝔐 is a sum over at most n links of products of a few 6×6
// transforms and inertias, computed in a different order by each method, so
// the methods differ by rounding of a few n ε of max|𝔐| (measured ≤ 0.7 n ε
// over 78 chains up to n = 128). 64 n ε keeps a wide margin; a wrong term is
// O(1).
template <typename S>
double mass_rtol(const Chain<S>& model) {
  return 64.0 * model.n_links() * kEps<S>;
}

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m = bundled_arms();
  for (int n : {1, 2, 5, 9}) m.push_back(random_mixed_chain(n, 10 + static_cast<std::uint64_t>(n)));
  m.push_back(with_joint_limits(random_mixed_chain(6, 3), JointLimits{.armature = 0.2}));
  return m;
}

template <typename S>
void expect_routes_match_crba(const Chain<double>& model_f64) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
    const VecX<S> q = random_state(model_f64, seed).q.cast<S>();
    MatX<S> expected(model.nv(), model.nv()), actual(model.nv(), model.nv());
    crba(model, ws, q, expected);
    for (MassMatrixMethod m : {MassMatrixMethod::kDirect, MassMatrixMethod::kSymmetric}) {
      SCOPED_TRACE(std::string(mass_matrix_method_name(m)));
      actual.setConstant(S(-7));  // every entry must be written
      compute_mass_matrix(m, model, ws, q, actual);
      EXPECT_TRUE(is_near(actual, expected, mass_rtol(model)));
    }
  }
}

TEST(MassMatrixRoutes, DirectAndSymmetricEqualCrba) {
  for (const Chain<double>& model : models()) expect_routes_match_crba<double>(model);
}

TEST(MassMatrixRoutes, DirectAndSymmetricEqualCrbaInFloatAndLongDouble) {
  for (const Chain<double>& model : models()) {
    expect_routes_match_crba<float>(model);
    expect_routes_match_crba<long double>(model);
  }
}

// With 1-DOF joints every off-diagonal entry of the symmetric method is mirrored.
TEST(MassMatrixRoutes, SymmetricIsExactlySymmetricAndDirectToRounding) {
  const Chain<double> model = random_rp_chain(8, 4);
  Workspace<double> ws(model);
  const RandomState s = random_state(model, 5);
  MatX<double> m(model.nv(), model.nv());
  mass_matrix_symmetric(model, ws, s.q, m);
  EXPECT_EQ(m, m.transpose());  // mirrored, not recomputed
  // The direct method computes both triangles independently: symmetric to rounding.
  mass_matrix_direct(model, ws, s.q, m);
  EXPECT_TRUE(is_near(m, m.transpose().eval(), mass_rtol(model)));
}

// The 2-link planar pendulum: 𝔐 from Lagrange's equations by hand.
TEST(MassMatrixRoutes, TwoLinkPendulumMatchesLagrange) {
  const PlanarParams p;
  const Chain<double> model = two_link_pendulum(p);
  Workspace<double> ws(model);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    SCOPED_TRACE("seed " + std::to_string(seed));
    const RandomState s = random_state(model, seed, 2.0);
    const ClosedForm f = two_link_closed_form(p, s.q, s.v);
    MatX<double> m(2, 2);
    for (MassMatrixMethod method : all_mass_matrix_methods()) {
      SCOPED_TRACE(std::string(mass_matrix_method_name(method)));
      compute_mass_matrix(method, model, ws, s.q, m);
      // ~10 flops per entry on O(1) numbers: 1e-13 ≈ 450 ε is ample.
      EXPECT_TRUE(is_near(m, f.mass_matrix, 1e-13));
    }
  }
}

// Newton–Euler at rest without gravity is 𝔐 β̇; over a sub-chain it is the
// inverse dynamics of the outboard links alone (the inboard ones held still).
TEST(MassMatrixRoutes, RestInverseDynamicsIsRneaWithoutBiasOrGravity) {
  const Chain<double> model = random_mixed_chain(7, 8);
  const Chain<double> still = model.with_gravity(Vec3<double>::Zero());
  Workspace<double> ws(model);
  const RandomState s = random_state(model, 2);
  VecX<double> expected(model.nv()), actual(model.nv());
  rnea(still, ws, s.q, VecX<double>::Zero(model.nv()), s.u, expected);
  update_joint_frames(model, ws, s.q);
  rest_inverse_dynamics(model, ws, s.u, 0, actual);
  EXPECT_TRUE(is_near(actual, expected, 64 * 7 * kEps<double>));

  // Sub-chain from link 3: only its joints are written, and they match 𝔐 β̇
  // with the inboard accelerations zeroed.
  const int first = 3;
  const int iv = model.link(first).joint.iv;
  VecX<double> qdd = s.u;
  qdd.head(iv).setZero();
  MatX<double> m(model.nv(), model.nv());
  crba(model, ws, s.q, m);
  actual.setConstant(-7);
  rest_inverse_dynamics(model, ws, qdd, first, actual);
  EXPECT_TRUE(is_near(actual.tail(model.nv() - iv), (m * qdd).tail(model.nv() - iv),
                      64 * 7 * kEps<double>));
  EXPECT_TRUE((actual.head(iv).array() == -7).all());
}

TEST(MassMatrixRoutes, NamesRoundTripAndUnknownNamesAreInputErrors) {
  for (MassMatrixMethod m : all_mass_matrix_methods())
    EXPECT_EQ(parse_mass_matrix_method(mass_matrix_method_name(m)), m);
  EXPECT_EQ(all_mass_matrix_methods().size(), 3u);
  try {
    parse_mass_matrix_method("lu");
    FAIL() << "no exception";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("crb|direct|symmetric"), std::string::npos) << e.what();
  }
}

TEST(MassMatrixRoutes, WrongShapesAreInputErrors) {
  const Chain<double> model = random_mixed_chain(3, 1);
  Workspace<double> ws(model);
  const VecX<double> q = model.neutral_configuration();
  MatX<double> m(model.nv() + 1, model.nv());
  EXPECT_THROW(mass_matrix_direct(model, ws, q, m), InputError);
  EXPECT_THROW(mass_matrix_symmetric(model, ws, q, m), InputError);
  m.resize(model.nv(), model.nv());
  EXPECT_THROW(mass_matrix_direct(model, ws, q.head(model.nq() - 1), m), InputError);
}

}  // namespace
}  // namespace soadyn::test
