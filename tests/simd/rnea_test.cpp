// Batched RNEA against core::rnea (Eq. 17) on every ISA and the emulated
// lanes, and the round trip batch_rnea(batch_aba(τ)) = τ.
//
// Tolerances (norm-wise relative error per state, worst over the states):
//  * double, arms and revolute/prismatic chains: 1e-12 against core::rnea in
//    double for N ≤ 32, 1e-11 for N = 128 (measured worst 2e-14 … 3e-13).
//  * double, chains with multi-DOF joints: against core::rnea in long double,
//    within max(2e-11, 4 × core::rnea's own error in double). Their random
//    states can make τ a small difference of large terms: on mixed1 (one
//    free body) core::rnea is 8e-13 off and the kernels, which work in the
//    rotated frames of simd/README.md, 9.9e-12.
//  * float against long double: 2e-5 up to N = 32 (measured ≤ 5e-6), 1e-4 for
//    N = 128, where rounding accumulates over the links (measured 2.7e-5,
//    about N · ε_f · 3).
#include <gtest/gtest.h>

#define SOADYN_SIMD_NS emulated_rnea_test
#include "simd/emulated.hpp"
#include "simd/kernels/rnea_kernel.hpp"
#include "tests/simd/simd_test_util.hpp"
#include "tests/support/sanitizers.hpp"

namespace soadyn::simd::test {
namespace {

constexpr int kStates = soadyn::test::sweep_states(10000);
constexpr std::uint64_t kSeed = 21;

template <typename S>
void check_rnea(double tol_short, double tol_long) {
  for (const NamedModel& m : test_models()) {
    if (std::is_same_v<S, float> && has_multi_dof_joints(m)) continue;
    SCOPED_TRACE(m.label);
    const RowStates s = random_states(m.model, kStates, kSeed);
    const bool against_long_double = std::is_same_v<S, float> || has_multi_dof_joints(m);
    const auto ref = against_long_double ? reference_rnea<long double>(m.model, s)
                                         : reference_rnea<double>(m.model, s);
    double tol = m.n_links <= 32 ? tol_short : tol_long;
    if (std::is_same_v<S, double> && has_multi_dof_joints(m))
      tol = std::max(2e-11, 4 * worst_error(reference_rnea<double>(m.model, s), ref));
    const BatchModel<S> model(m.model);
    BatchWorkspace<S> ws(model);
    SoaStates<S> x(s, m.model.nq(), m.model.nv());
    for (Isa isa : supported_isas()) {
      SCOPED_TRACE(isa_name(isa));
      batch_rnea(model, ws, x.q, x.v, x.u, x.out, isa);
      EXPECT_LE(worst_error<S>(x.out, ref), tol);
      VecX<S> tau(m.model.nv());
      simd::rnea(model, ws, s.q[3].cast<S>(), s.v[3].cast<S>(), s.u[3].cast<S>(), tau, isa);
      EXPECT_LE(relative_error(tau.template cast<double>(), ref[3]), tol);
    }
    KernelCall<S> call = kernel_call(x, ws);
    call.n_out = 1;  // T only
    emulated_rnea_test::rnea_lanes<Emulated<S, 4>>(model.kernel_model(), call);
    EXPECT_LE(worst_error<S>(x.out, ref), tol);
  }
}

TEST(SimdRnea, DoubleMatchesCoreRnea) {
  check_rnea<double>(1e-12, 1e-11);
}
// Float: the arms and the revolute/prismatic chains.
TEST(SimdRnea, FloatMatchesLongDoubleReference) {
  check_rnea<float>(2e-5, 1e-4);
}

// β̇ from batch_aba fed back through batch_rnea returns τ.
TEST(SimdRnea, InvertsBatchAba) {
  for (const NamedModel& m : test_models()) {
    if (m.n_links > 32 || has_multi_dof_joints(m)) continue;
    SCOPED_TRACE(m.label);
    const RowStates s = random_states(m.model, 1000, kSeed);
    const BatchModel<double> model(m.model);
    BatchWorkspace<double> ws(model);
    SoaStates<double> x(s, m.model.nq(), m.model.nv());
    SoaBatch<double> tau(m.model.nv(), s.size());
    batch_aba(model, ws, x.q, x.v, x.u, x.out);
    batch_rnea(model, ws, x.q, x.v, x.out, tau);
    EXPECT_LE(worst_error<double>(tau, s.u), 1e-11);
  }
}

}  // namespace
}  // namespace soadyn::simd::test
