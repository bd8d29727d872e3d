// Batched ABA against core::aba on 10,000 random states (1,000 under a
// sanitizer: tests/support/sanitizers.hpp) of every test model
// (tests/simd/simd_test_util.hpp): each ISA this CPU runs (batch kernel and
// one-lane kernel) and the emulated lane type at W = 2, 4, 8.
//
// Tolerances (norm-wise relative error per state, worst over the states):
//  * double, arms and revolute/prismatic chains: 1e-12 against core::aba in
//    double for N ≤ 32; 5e-11 for N = 128, where core::aba's own error
//    dominates (measured worst 9.6e-12 against double, 2.8e-13 against long
//    double).
//  * double, chains with multi-DOF joints: against core::aba in long double,
//    within max(1e-12, 4 × the worst error of core::aba in double) — these
//    states are ill-conditioned and no reordering of the arithmetic can be
//    expected to do better than the reference itself (measured: the kernels
//    are within 0.4 … 2.4 × the reference's error).
//  * float, against long double: 1e-5 for the arms (measured 2.2e-6), 5e-5
//    for revolute/prismatic chains up to N = 32 (measured 1.1e-5), 5e-4 for
//    N = 128 (measured 9.1e-5); chains with multi-DOF joints within
//    max(1e-5, 4 × core::aba<float>'s error). The 128-link mixed chain is not
//    run in float: its D(k) lose positive definiteness in single precision.
#include <algorithm>
#include <cstdio>

#include <gtest/gtest.h>

#define SOADYN_SIMD_NS emulated_aba_test
#include "simd/emulated.hpp"
#include "simd/kernels/aba_kernel.hpp"
#include "tests/simd/simd_test_util.hpp"
#include "tests/support/sanitizers.hpp"

namespace soadyn::simd::test {
namespace {

constexpr int kStates = soadyn::test::sweep_states(10000);
constexpr std::uint64_t kSeed = 7;

// Runs every lane type on the states and returns (name, worst error) pairs;
// `flagged` receives the states the accuracy check flagged (the same for
// every lane type: the check's margins agree to rounding, far from 0 here).
template <typename S>
std::vector<std::pair<std::string, double>> errors_of_every_lane_type(
    const Chain<double>& chain, const RowStates& s, const std::vector<VecX<double>>& ref,
    int& flagged) {
  const BatchModel<S> model(chain);
  BatchWorkspace<S> ws(model);
  SoaStates<S> x(s, chain.nq(), chain.nv());
  std::vector<std::pair<std::string, double>> errors;
  flagged = -1;
  auto count_flagged = [&](int n, const std::string& name) {
    SCOPED_TRACE(name);
    if (flagged < 0) flagged = n;
    EXPECT_EQ(n, flagged);
  };
  for (Isa isa : supported_isas()) {
    batch_aba(model, ws, x.q, x.v, x.u, x.out, x.check, isa);
    errors.emplace_back(std::string(isa_name(isa)) + " batch", worst_error<S>(x.out, ref));
    count_flagged(x.flagged(), errors.back().first);
    std::vector<VecX<double>> single;
    VecX<S> qdd(chain.nv());
    int single_flagged = 0;
    for (int b = 0; b < s.size(); ++b) {
      const auto k = static_cast<std::size_t>(b);
      S check = 0;
      simd::aba(model, ws, s.q[k].cast<S>(), s.v[k].cast<S>(), s.u[k].cast<S>(), qdd, check, isa);
      single_flagged += check > S(0) ? 0 : 1;
      single.push_back(qdd.template cast<double>());
    }
    errors.emplace_back(std::string(isa_name(isa)) + " one-lane", worst_error(single, ref));
    count_flagged(single_flagged, errors.back().first);
  }
  auto emulated = [&](auto lanes, const char* name) {
    using T = decltype(lanes);
    const int link = emulated_aba_test::aba_lanes<T>(model.kernel_model(), kernel_call(x, ws));
    // the kernel names a flagged joint exactly when it flags a lane
    EXPECT_EQ(link >= 0, x.flagged() > 0);
    errors.emplace_back(name, worst_error<S>(x.out, ref));
    count_flagged(x.flagged(), name);
  };
  emulated(Emulated<S, 2>{}, "emulated W=2");
  emulated(Emulated<S, 4>{}, "emulated W=4");
  emulated(Emulated<S, 8>{}, "emulated W=8");
  return errors;
}

TEST(SimdAbaEquivalence, DoubleMatchesCoreAbaOnEveryLaneType) {
  for (const NamedModel& m : test_models()) {
    SCOPED_TRACE(m.label + ", seeds " + std::to_string(kSeed) + "…");
    const RowStates s = random_states(m.model, kStates, kSeed);
    const auto ref = reference_aba<double>(m.model, s);
    double tol = m.n_links <= 32 ? 1e-12 : 5e-11;
    const std::vector<VecX<double>>* truth = &ref;
    std::vector<VecX<double>> ref_ld;
    if (has_multi_dof_joints(m)) {
      ref_ld = reference_aba<long double>(m.model, s);
      truth = &ref_ld;
      tol = std::max(1e-12, 4 * worst_error(ref, ref_ld));
    }
    int flagged = 0;
    for (const auto& [name, error] :
         errors_of_every_lane_type<double>(m.model, s, *truth, flagged)) {
      SCOPED_TRACE(name);
      EXPECT_LE(error, tol);
    }
    // random states are far from the threshold in double
    EXPECT_EQ(flagged, 0);
  }
}

TEST(SimdAbaEquivalence, FloatMatchesLongDoubleReferenceOnEveryLaneType) {
  for (const NamedModel& m : test_models()) {
    if (has_multi_dof_joints(m) && m.n_links > 7) continue;  // D(k) not positive definite in float
    SCOPED_TRACE(m.label + ", seeds " + std::to_string(kSeed) + "…");
    const RowStates s = random_states(m.model, kStates, kSeed);
    const auto ref_ld = reference_aba<long double>(m.model, s);
    double tol = m.label.rfind("rp", 0) == 0 ? (m.n_links <= 32 ? 5e-5 : 5e-4) : 1e-5;
    if (has_multi_dof_joints(m))
      tol = std::max(1e-5, 4 * worst_error(reference_aba<float>(m.model, s), ref_ld));
    int flagged = 0;
    for (const auto& [name, error] :
         errors_of_every_lane_type<float>(m.model, s, ref_ld, flagged)) {
      SCOPED_TRACE(name);
      EXPECT_LE(error, tol);
    }
    // the bundled arms stay clear of the float threshold; long chains do not
    // (rp128: the reference refuses 95% of these states in float), and
    // tests/simd/accuracy_check_test.cpp checks the flags against its verdicts
    if (m.label == "panda" || m.label == "ur5") {
      EXPECT_EQ(flagged, 0);
    }
  }
}

}  // namespace
}  // namespace soadyn::simd::test
