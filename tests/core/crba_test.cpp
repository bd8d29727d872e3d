// core::crba's output contract (the routes through Eq. 22/23 and the
// pendulum are in mass_matrix_test.cpp): it writes through any outer stride
// (a block of a larger matrix) the same bits as into a plain matrix and
// nothing outside the block — what batch and Python callers rely on when they
// hand it a view; and, entry by entry, 𝔐 from Newton–Euler on long chains of
// every joint type in float, double and long double.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>

#include "core/crba.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn {
namespace {

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m = test::bundled_arms();
  for (int n : {1, 2, 7, 32}) {
    m.push_back(test::random_rp_chain(n, 40 + static_cast<std::uint64_t>(n)));
    m.push_back(test::random_mixed_chain(n, 60 + static_cast<std::uint64_t>(n)));
  }
  return m;
}

TEST(Crba, WritesThroughAnyOuterStride) {
  for (const Chain<double>& model : models()) {
    SCOPED_TRACE(model.name());
    const int nv = model.nv();
    Workspace<double> ws(model);
    const RandomState s = random_state(model, 3);
    MatX<double> plain(nv, nv);
    crba(model, ws, s.q, plain);
    MatX<double> big = MatX<double>::Constant(nv + 3, nv + 2, 7.0);
    crba(model, ws, s.q, big.block(1, 2, nv, nv));
    EXPECT_EQ(MatX<double>(big.block(1, 2, nv, nv)), plain);
    big.block(1, 2, nv, nv).setConstant(7.0);
    EXPECT_TRUE((big.array() == 7.0).all()) << "crba wrote outside its block";
  }
}

// Column c of 𝔐 by Newton–Euler (Eq. 17, 23) in long double: rnea(q, 0, e_c)
// without gravity is 𝔐 e_c (armature included) — an independent path, no
// composite inertia, no force shift of X(k).
MatX<long double> newton_euler_mass_matrix(const Chain<long double>& model,
                                           const VecX<long double>& q) {
  const Chain<long double> free_fall = model.with_gravity(Vec3<long double>::Zero());
  Workspace<long double> ws(free_fall);
  const int nv = model.nv();
  MatX<long double> m(nv, nv);
  VecX<long double> e = VecX<long double>::Zero(nv), tau(nv);
  const VecX<long double> zero = VecX<long double>::Zero(nv);
  for (int c = 0; c < nv; ++c) {
    e[c] = 1;
    rnea(free_fall, ws, q, zero, e, tau);
    m.col(c) = tau;
    e[c] = 0;
  }
  return m;
}

// Element-wise: |𝔐_S(r, c) − 𝔐_ref(r, c)| ≤ tol · √(𝔐(r, r) 𝔐(c, c)), the
// natural scale of an entry of a positive definite matrix (|𝔐(r, c)| never
// exceeds it), so a light distal link's entries are held to their own size,
// not to the arm's. The reference is long double on the double model and the
// q the S computation sees (cast up exactly), so the difference is crba<S>'s
// own rounding (in float also that of the model's parameters to float, one
// ε_f each), plus ε_ld·… of the reference. Each entry is a sum over at most n
// links of products of a few transforms and inertias, with rounding of a few
// n ε relative to that scale (measured ≤ 2.3 n ε over these chains, n up to 96,
// in every precision); 16 n ε leaves a wide margin, and a wrong term is O(1).
// κ(𝔐) does not enter: 𝔐 is a forward product, not a solve.
template <typename S>
void expect_entrywise_newton_euler(const Chain<double>& model_f64, std::uint64_t seed) {
  const Chain<S> model = model_f64.cast<S>();
  const VecX<S> q = random_state(model_f64, seed).q.cast<S>();
  Workspace<S> ws(model);
  MatX<S> m(model.nv(), model.nv());
  crba(model, ws, q, m);
  const MatX<long double> ref =
      newton_euler_mass_matrix(model_f64.cast<long double>(), q.template cast<long double>());
  const double tol = 16.0 * model.n_links() * test::kEps<S>;
  double worst = 0;
  // crba computes the storage upper triangle (rows of inboard joints) and
  // mirrors it; Newton–Euler's column c holds the same sums for rows r ≤ c,
  // while its lower triangle differs by the asymmetry of the model's own
  // M(k) (symmetric to double rounding only, which long double resolves).
  EXPECT_EQ(m, m.transpose());
  for (int c = 0; c < model.nv(); ++c)
    for (int r = 0; r <= c; ++r) {
      const long double scale = std::sqrt(ref(r, r) * ref(c, c));
      const long double err = std::abs(static_cast<long double>(m(r, c)) - ref(r, c));
      worst = std::max(worst, static_cast<double>(err / scale));
      ASSERT_LE(err, tol * scale) << "entry (" << r << ", " << c
                                  << "): " << static_cast<double>(m(r, c)) << " against "
                                  << static_cast<double>(ref(r, c));
    }
  ::testing::Test::RecordProperty("worst_over_n_eps_" + std::to_string(model.n_links()),
                                  std::to_string(worst / (model.n_links() * test::kEps<S>)));
}

template <typename S>
void entrywise_on_every_joint_type() {
  for (int n : {1, 3, 7, 24, 64, 96}) {
    for (std::uint64_t seed : {1u, 2u}) {
      const Chain<double> model = test::random_mixed_chain(n, 200 + 10 * n + seed);
      SCOPED_TRACE(model.name() + " q seed " + std::to_string(seed));
      expect_entrywise_newton_euler<S>(model, seed);
    }
  }
  for (const Chain<double>& arm : test::bundled_arms()) {
    SCOPED_TRACE(arm.name());
    expect_entrywise_newton_euler<S>(arm, 5);
  }
}

// The chains draw every joint type (revolute, prismatic, cylindrical,
// universal, spherical, planar, free); check that they do.
TEST(Crba, TestChainsCoverEveryJointType) {
  bool seen[kJointTypeCount] = {};
  for (int n : {24, 64, 96})
    for (std::uint64_t seed : {1u, 2u}) {
      const Chain<double> model = test::random_mixed_chain(n, 200 + 10 * n + seed);
      for (const Link<double>& l : model.links()) seen[static_cast<int>(l.joint.type)] = true;
    }
  for (JointType t : all_joint_types())
    EXPECT_TRUE(seen[static_cast<int>(t)]) << joint_type_name(t);
}

TEST(Crba, EqualsNewtonEulerEntryByEntryInDouble) {
  entrywise_on_every_joint_type<double>();
}
TEST(Crba, EqualsNewtonEulerEntryByEntryInFloat) {
  entrywise_on_every_joint_type<float>();
}
TEST(Crba, EqualsNewtonEulerEntryByEntryInLongDouble) {
  entrywise_on_every_joint_type<long double>();
}

}  // namespace
}  // namespace soadyn
