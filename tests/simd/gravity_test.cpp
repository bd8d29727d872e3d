// The batched gravity-torque kernel g(θ) = rnea(θ, 0, 0) against core::rnea
// with β = β̇ = 0 (Eq. 17) on every ISA and the emulated lanes, in float and
// double, on the bundled arms and random chains of every joint type; and
// against physics: g(θ) is the gradient of the potential energy
// U(θ) = −Σ m_j gᵀ c_j(θ) (virtual work: Tᵀβ = dU/dt at rest), checked by
// central differences along θ ⊕ h e_k.
//
// Tolerances (norm-wise relative error per state, worst over the states):
//  * double against core::rnea in double: 1e-12 for N ≤ 32, 1e-11 for
//    N = 128 (the kernel sums the same terms in other frames and in another
//    order, s(k) × a(k) instead of carrying f(k); rounding grows with N).
//    Chains with multi-DOF joints: against long double, within
//    max(2e-11, 4 × core::rnea's own error in double), as tests/simd/rnea_test.cpp.
//  * float against long double on q rounded to float: 2e-5 for N ≤ 32, 1e-4
//    for N = 128 (about N · ε_f · a few, as for the RNEA kernel), relative to
//    max(‖g‖, 1e-2 × the batch's largest ‖g‖) (worst_gravity_error).
//  * the energy gradient: central differences with h = 1e-4 have truncation
//    error h² |U'''| / 6 and rounding ε |U| / h; relative to ‖g‖ both stay
//    below 1e-6 on these models (N ≤ 32).
#include <gtest/gtest.h>

#define SOADYN_SIMD_NS emulated_gravity_test
#include "core/joint.hpp"
#include "core/kinematics.hpp"
#include "simd/emulated.hpp"
#include "simd/kernels/gravity_kernel.hpp"
#include "tests/simd/simd_test_util.hpp"
#include "tests/support/sanitizers.hpp"

namespace soadyn::simd::test {
namespace {

constexpr int kStates = soadyn::test::sweep_states(4001);  // odd: a partial block
constexpr std::uint64_t kSeed = 41;

// core::rnea(q, 0, 0) of every state in precision R, returned in double.
template <typename R>
std::vector<VecX<double>> reference_gravity(const Chain<double>& model_f64, const RowStates& s) {
  const Chain<R> model = model_f64.cast<R>();
  Workspace<R> ws(model);
  const VecX<R> zero = VecX<R>::Zero(model.nv());
  VecX<R> out(model.nv());
  std::vector<VecX<double>> result;
  for (int b = 0; b < s.size(); ++b) {
    soadyn::rnea(model, ws, s.q[static_cast<std::size_t>(b)].cast<R>(), zero, zero, out);
    result.push_back(out.template cast<double>());
  }
  return result;
}

// The states with q rounded to S, so that the reference sees the kernel's
// input: near a zero of g(θ) the rounding of θ to float alone moves g by
// |∂g/∂θ| ε_f |θ|, far more than ε_f |g| (a quaternion stays unit to ε_f).
template <typename S>
RowStates rounded_to(RowStates s) {
  for (VecX<double>& q : s.q) q = q.template cast<S>().template cast<double>();
  return s;
}

// Float: ‖x − ref‖ / max(‖ref‖, 1e-2 · max over the batch of ‖ref‖). The
// kernel's rounding is ε_f relative to the terms s × a it sums, whose size is
// that of the largest torques, not of g(θ) near one of its zeros (a single
// revolute link at 1/1500 of its peak torque is 9e-5 off in float, norm-wise).
// Double is judged norm-wise per state.
template <typename S>
double worst_gravity_error(SoaConstView<S> out, const std::vector<VecX<double>>& ref) {
  if constexpr (std::is_same_v<S, double>) {
    return worst_error<S>(out, ref);
  } else {
    double peak = 0;
    for (const VecX<double>& r : ref) peak = std::max(peak, r.norm());
    double worst = 0;
    for (std::ptrdiff_t b = 0; b < out.batch; ++b) {
      const VecX<double>& r = ref[static_cast<std::size_t>(b)];
      worst = std::max(worst, (lane<S>(out, b) - r).norm() / std::max(r.norm(), 1e-2 * peak));
    }
    return worst;
  }
}

template <typename S>
void check_gravity(double tol_short, double tol_long) {
  for (const NamedModel& m : test_models()) {
    SCOPED_TRACE(m.label);
    const RowStates s = rounded_to<S>(random_states(m.model, kStates, kSeed));
    const bool against_long_double = std::is_same_v<S, float> || has_multi_dof_joints(m);
    const auto ref = against_long_double ? reference_gravity<long double>(m.model, s)
                                         : reference_gravity<double>(m.model, s);
    double tol = m.n_links <= 32 ? tol_short : tol_long;
    if (std::is_same_v<S, double> && has_multi_dof_joints(m))
      tol = std::max(2e-11, 4 * worst_error(reference_gravity<double>(m.model, s), ref));
    const BatchModel<S> model(m.model);
    BatchWorkspace<S> ws(model);
    const SoaBatch<S> q = to_soa<S>(s.q, m.model.nq());
    SoaBatch<S> g(m.model.nv(), s.size());
    for (Isa isa : supported_isas()) {
      SCOPED_TRACE(isa_name(isa));
      batch_gravity(model, ws, q, g, isa);
      EXPECT_LE(worst_gravity_error<S>(g, ref), tol);
      VecX<S> g3(m.model.nv());
      simd::gravity(model, ws, s.q[3].cast<S>(), g3, isa);
      EXPECT_LE(relative_error(g3.template cast<double>(), ref[3]), tol);
    }
    KernelCall<S> call{};
    call.in[0] = {q.data(), q.stride(), static_cast<int>(q.rows())};
    call.out[0] = {g.data(), g.stride(), static_cast<int>(g.rows())};
    call.n_in = 1;
    call.n_out = 1;
    call.count = static_cast<std::size_t>(s.size());
    call.scratch = ws.scratch();
    call.scratch_bytes = ws.bytes();
    emulated_gravity_test::gravity_lanes<Emulated<S, 4>>(model.kernel_model(), call);
    EXPECT_LE(worst_gravity_error<S>(g, ref), tol);
  }
}

TEST(SimdGravity, DoubleMatchesCoreRnea) {
  check_gravity<double>(1e-12, 1e-11);
}
TEST(SimdGravity, FloatMatchesLongDoubleReference) {
  check_gravity<float>(2e-5, 1e-4);
}

// The batched RNEA kernel at β = β̇ = 0 gives the same torques.
TEST(SimdGravity, MatchesRneaKernelAtRest) {
  for (const NamedModel& m : test_models()) {
    SCOPED_TRACE(m.label);
    const RowStates s = random_states(m.model, 257, kSeed);
    const BatchModel<double> model(m.model);
    BatchWorkspace<double> ws(model);
    const SoaBatch<double> q = to_soa<double>(s.q, m.model.nq());
    SoaBatch<double> zero(m.model.nv(), s.size()), g(m.model.nv(), s.size()),
        tau(m.model.nv(), s.size());
    for (std::ptrdiff_t r = 0; r < zero.rows(); ++r)
      for (std::ptrdiff_t b = 0; b < zero.batch(); ++b) zero(r, b) = 0;
    batch_gravity(model, ws, q, g);
    batch_rnea(model, ws, q, zero, zero, tau);
    std::vector<VecX<double>> rnea_rows;
    for (std::ptrdiff_t b = 0; b < tau.batch(); ++b) rnea_rows.push_back(lane<double>(tau, b));
    EXPECT_LE(worst_error<double>(g, rnea_rows), m.n_links <= 32 ? 1e-12 : 1e-11);
  }
}

// U(θ) = −Σ m_j gᵀ c_j(θ), c_j the centre of mass of link j in the base frame.
double potential_energy(const Chain<double>& model, Workspace<double>& ws, const VecX<double>& q) {
  forward_kinematics(model, ws, q);
  double U = 0;
  for (int i = 0; i < model.n_links(); ++i) {
    const Link<double>& l = model.link(i);
    const Vec3<double> c = ws.X_world[static_cast<std::size_t>(i)].point_to_parent(l.inertia.com);
    U -= l.inertia.mass * model.gravity().dot(c);
  }
  return U;
}

// θ ⊕ dt·e_k (tangent coordinate k), joint by joint.
VecX<double> displaced(const Chain<double>& model, const VecX<double>& q, int k, double dt) {
  VecX<double> out = q;
  for (const Link<double>& l : model.links()) {
    const Joint<double>& j = l.joint;
    double v[6] = {0, 0, 0, 0, 0, 0};
    if (k < j.iv || k >= j.iv + j.nv) continue;
    v[k - j.iv] = 1;
    integrate_configuration(j, q.data() + j.iq, v, dt, out.data() + j.iq);
  }
  return out;
}

TEST(SimdGravity, IsThePotentialEnergyGradient) {
  constexpr double h = 1e-4;
  for (const NamedModel& m : test_models()) {
    if (m.n_links > 32) continue;
    SCOPED_TRACE(m.label);
    const RowStates s = random_states(m.model, 9, kSeed);
    const BatchModel<double> model(m.model);
    BatchWorkspace<double> ws(model);
    Workspace<double> core_ws(m.model);
    for (int b = 0; b < s.size(); ++b) {
      const VecX<double>& q = s.q[static_cast<std::size_t>(b)];
      VecX<double> g(m.model.nv()), dU(m.model.nv());
      simd::gravity(model, ws, q, g);
      for (int k = 0; k < m.model.nv(); ++k)
        dU[k] = (potential_energy(m.model, core_ws, displaced(m.model, q, k, h)) -
                 potential_energy(m.model, core_ws, displaced(m.model, q, k, -h))) /
                (2 * h);
      EXPECT_LE(relative_error(g, dU), 1e-6) << "state " << b;
    }
  }
}

// Sizes are checked before any work.
TEST(SimdGravity, RefusesWrongSizes) {
  const Chain<double> arm = soadyn::test::bundled_arms().front();
  const BatchModel<double> model(arm);
  BatchWorkspace<double> ws(model);
  SoaBatch<double> q(arm.nq(), 8), g(arm.nv() + 1, 8), g_short(arm.nv(), 7);
  EXPECT_THROW(batch_gravity(model, ws, q, g), InputError);
  EXPECT_THROW(batch_gravity(model, ws, q, g_short), InputError);
  VecX<double> q1(arm.nq() + 1), g1(arm.nv());
  EXPECT_THROW(simd::gravity(model, ws, q1, g1), InputError);
}

}  // namespace
}  // namespace soadyn::simd::test
