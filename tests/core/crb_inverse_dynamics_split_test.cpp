// The split schedule of the CRB inverse dynamics (f = f_q + f_b,
// core/crb_inverse_dynamics_split.hpp) against Newton–Euler (Eq. 17) and the
// CRB inverse dynamics (Eq. 29); the independence of its two passes.
#include "core/crb_inverse_dynamics_split.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <string>
#include <thread>
#include <typeinfo>

#include "core/crb_inverse_dynamics.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

// As in crb_inverse_dynamics_test.cpp: the sums run over at most n links in
// each algorithm, grouped differently (R α_q + y_q + f_b against
// φ f(k−1) + M α + b), so the results differ by a few n ε of the largest
// joint force; 64 n ε leaves a wide margin, and a missing term (a, b,
// gravity, armature, one link's force) is O(1e-2) or more.
template <typename S>
double id_rtol(const Chain<S>& model) {
  return 64.0 * model.n_links() * kEps<S>;
}

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m = bundled_arms();
  for (int n : {1, 2, 6, 12, 40})
    m.push_back(random_mixed_chain(n, 30 + static_cast<std::uint64_t>(n)));
  m.push_back(with_joint_limits(random_mixed_chain(7, 5), JointLimits{.armature = 0.3}));
  return m;
}

template <typename S>
void expect_equals_rnea_and_crb(const Chain<double>& model_f64) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  CrbSplitScratch<S> scratch(model);
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    SCOPED_TRACE(model.name() + " seed " + std::to_string(seed));
    const RandomState s = random_state(model_f64, seed, 2.0);
    const VecX<S> q = s.q.cast<S>(), v = s.v.cast<S>(), qdd = s.u.cast<S>();
    VecX<S> by_rnea(model.nv()), by_crb(model.nv()), split(model.nv());
    rnea(model, ws, q, v, qdd, by_rnea);
    crb_inverse_dynamics(model, ws, q, v, qdd, by_crb);
    crb_inverse_dynamics_split(model, ws, scratch, q, v, qdd, split);
    EXPECT_TRUE(is_near(split, by_rnea, id_rtol(model)));
    EXPECT_TRUE(is_near(split, by_crb, id_rtol(model)));
  }
}

TEST(CrbInverseDynamicsSplit, EqualsRneaAndCrb) {
  for (const Chain<double>& model : models()) expect_equals_rnea_and_crb<double>(model);
}

TEST(CrbInverseDynamicsSplit, EqualsRneaAndCrbInFloatAndLongDouble) {
  for (const Chain<double>& model : models()) {
    expect_equals_rnea_and_crb<float>(model);
    expect_equals_rnea_and_crb<long double>(model);
  }
}

// Pass B's R(k) (the 10-parameter congruence in float and double, the dense
// one in long double) against Eq. 25 written here on 6×6 matrices with the
// reference congruence φ R φ* of Transform::inertia_to_parent. Each link's congruence rounds to a
// few ε of ‖R(k)‖ and the errors accumulate over at most n links: 64 n ε of the largest entry
// leaves a wide margin; a wrong or missing term of the congruence (m p, the parallel-axis terms, a
// transposed R) is O(1) relative.
template <typename S>
void expect_composite_inertias_equal_dense(const Chain<double>& model_f64) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model), dense(model);  // dense: its frames only
  CrbSplitScratch<S> scratch(model);
  const RandomState s = random_state(model_f64, 4, 2.0);
  const VecX<S> q = s.q.cast<S>(), v = s.v.cast<S>(), qdd = s.u.cast<S>();
  VecX<S> tau(model.nv());
  crb_inverse_dynamics_split(model, ws, scratch, q, v, qdd, tau);
  update_joint_frames(model, dense, q);
  Mat6<S> R = Mat6<S>::Zero();  // R(0) = 0
  for (int i = model.n_links() - 1; i >= 0; --i) {
    // R(k) = φ(k, k−1) R(k−1) φ*(k, k−1) + M(k)
    R = (i + 1 < model.n_links() ? dense.X[i + 1].inertia_to_parent(R) : R) + model.link(i).M;
    EXPECT_TRUE(is_near(ws.R[i], R, id_rtol(model)))
        << model.name() << " link " << i << " (" << typeid(S).name() << ")";
  }
}

TEST(CrbInverseDynamicsSplit, PassBCompositeInertiasEqualTheDenseCongruence) {
  for (const Chain<double>& model : models()) {
    expect_composite_inertias_equal_dense<float>(model);
    expect_composite_inertias_equal_dense<double>(model);
    expect_composite_inertias_equal_dense<long double>(model);
  }
}

// Gravity alone (v = 0, β̇ = 0) lives only in f_b, β̇ alone (v = 0, g = 0)
// only in f_q: each half of the split against Newton–Euler on its own.
TEST(CrbInverseDynamicsSplit, EachHalfAloneEqualsRnea) {
  const Chain<double> arm = random_mixed_chain(12, 4);
  for (const Chain<double>& model : {arm, arm.with_gravity(Vec3<double>::Zero())}) {
    Workspace<double> ws(model);
    CrbSplitScratch<double> scratch(model);
    const RandomState s = random_state(model, 9, 2.0);
    const VecX<double> zero = VecX<double>::Zero(model.nv());
    const bool gravity = model.gravity().norm() > 0;
    const VecX<double>& qdd = gravity ? zero : s.u;
    VecX<double> expected(model.nv()), actual(model.nv());
    rnea(model, ws, s.q, zero, qdd, expected);
    crb_inverse_dynamics_split(model, ws, scratch, s.q, zero, qdd, actual);
    EXPECT_GT(expected.norm(), 1e-3);
    EXPECT_TRUE(is_near(actual, expected, id_rtol(model))) << (gravity ? "gravity" : "qdd");
  }
}

// Pass A reads nothing pass B writes and the reverse (both read the frames):
// everything but the frames poisoned, B run first, and the two passes on two
// threads all give the same bits.
TEST(CrbInverseDynamicsSplit, TheTwoPassesAreIndependent) {
  const Chain<double> model = random_mixed_chain(33, 8);
  const int n = model.n_links();
  Workspace<double> ws(model);
  CrbSplitScratch<double> scratch(model);
  const RandomState s = random_state(model, 6);
  VecX<double> expected(model.nv()), actual(model.nv());
  crb_inverse_dynamics_split(model, ws, scratch, s.q, s.v, s.u, expected);

  const auto poison = [&] {
    const Vec6<double> nan = Vec6<double>::Constant(std::numeric_limits<double>::quiet_NaN());
    for (auto* a : {&ws.V, &ws.alpha, &ws.y, &ws.f, &scratch.alpha_b, &scratch.f_link})
      for (Vec6<double>& x : *a) x = nan;
    for (Mat6<double>& R : ws.R) R.setConstant(std::numeric_limits<double>::quiet_NaN());
  };
  update_joint_frames(model, ws, s.q, 0, n);
  poison();
  crb_split_tip_to_base(model, ws, s.u, 0, n);  // B first
  crb_split_base_to_tip(model, ws, scratch, s.q, s.v, s.u, 0, n);
  crb_split_meet(ws, 0, n);
  crb_split_tail(model, ws, scratch, s.u, actual, 0, n);
  EXPECT_EQ(actual, expected);

  poison();
  std::thread b([&] { crb_split_tip_to_base(model, ws, s.u, 0, n); });
  std::thread a([&] { crb_split_base_to_tip(model, ws, scratch, s.q, s.v, s.u, 0, n); });
  a.join();
  b.join();
  crb_split_meet(ws, 0, n);
  crb_split_tail(model, ws, scratch, s.u, actual, 0, n);
  EXPECT_EQ(actual, expected);
}

// Link by link (as the two threads run it) gives the bits of whole passes.
TEST(CrbInverseDynamicsSplit, LinkByLinkEqualsWholePasses) {
  const Chain<double> model = random_mixed_chain(17, 3);
  const int n = model.n_links();
  Workspace<double> ws(model);
  CrbSplitScratch<double> scratch(model);
  const RandomState s = random_state(model, 2);
  VecX<double> expected(model.nv()), actual(model.nv());
  crb_inverse_dynamics_split(model, ws, scratch, s.q, s.v, s.u, expected);
  for (int i = n - 1; i >= 0; --i) update_joint_frames(model, ws, s.q, i, i + 1);
  for (int i = 0; i < n; ++i) crb_split_base_to_tip(model, ws, scratch, s.q, s.v, s.u, i, i + 1);
  for (int i = n - 1; i >= 0; --i) crb_split_tip_to_base(model, ws, s.u, i, i + 1);
  for (int i = 0; i < n; ++i) crb_split_meet(ws, i, i + 1);
  for (int i = n - 1; i >= 0; --i) crb_split_tail(model, ws, scratch, s.u, actual, i, i + 1);
  EXPECT_EQ(actual, expected);
}

TEST(CrbInverseDynamicsSplit, WrongSizesAndNonFiniteInputsAreInputErrors) {
  const Chain<double> model = random_mixed_chain(3, 2);
  Workspace<double> ws(model);
  CrbSplitScratch<double> scratch(model);
  const RandomState s = random_state(model, 1);
  VecX<double> tau(model.nv());
  VecX<double> bad = s.v;
  bad[0] = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(crb_inverse_dynamics_split(model, ws, scratch, s.q, bad, s.u, tau), InputError);
  EXPECT_THROW(crb_inverse_dynamics_split(model, ws, scratch, s.q.head(1), s.v, s.u, tau),
               InputError);
  VecX<double> short_tau(model.nv() - 1);
  EXPECT_THROW(crb_inverse_dynamics_split(model, ws, scratch, s.q, s.v, s.u, short_tau),
               InputError);
}

}  // namespace
}  // namespace soadyn::test
