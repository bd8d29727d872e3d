// The ABA kernels' accuracy check (simd/README.md, "Accuracy check") against
// the checked reference's verdict (forward_dynamics_checked, core/fd_status.hpp),
// on every ISA in float and double:
//  * never miss: over the stability-map families (tests/simd/stability_families.hpp,
//    from harmless to far beyond the threshold), every state the reference
//    refuses is flagged by the kernel (or has a non-finite result), so the
//    default path — kernel, flagged states on the reference — never returns a
//    number the reference refuses;
//  * rarely over-flag: on the bundled robots and a random chain, 10,000 random
//    states each, the states flagged but accepted by the reference are counted
//    (each costs one reference evaluation): none on the arms (Panda, UR5, the
//    humanoid arm) in float or double, and wherever they occur, only for states
//    whose ρ is within 32× of the reference's threshold.
#include <algorithm>
#include <cmath>
#include <cstdio>

#include <gtest/gtest.h>

#include "core/forward_dynamics.hpp"
#include "io/model_file.hpp"
#include "tests/simd/simd_test_util.hpp"
#include "tests/simd/stability_families.hpp"
#include "tests/support/sanitizers.hpp"

namespace soadyn::simd::test {
namespace {

struct Tally {
  int states = 0, refused = 0, flagged = 0, missed = 0, over_flagged = 0;
  // the largest ρ / threshold of an over-flagged state (0 if none)
  double over_flagged_rho = 0;
};

// The kernel's flags and the reference's verdicts on the states of one model.
template <typename S>
Tally compare(const Chain<double>& chain, const std::vector<RandomState>& states, Isa isa,
              const std::string& label) {
  RowStates rows;
  for (const RandomState& s : states) {
    rows.q.push_back(s.q);
    rows.v.push_back(s.v);
    rows.u.push_back(s.u);
  }
  const BatchModel<S> model(chain);
  BatchWorkspace<S> ws(model);
  SoaStates<S> x(rows, chain.nq(), chain.nv());
  batch_aba(model, ws, x.q, x.v, x.u, x.out, x.check, isa);
  const Chain<S> reference = chain.cast<S>();
  Workspace<S> rws(reference);
  VecX<S> qdd(chain.nv());
  Tally t;
  for (int b = 0; b < rows.size(); ++b) {
    const auto k = static_cast<std::size_t>(b);
    const FdStatus st =
        forward_dynamics_checked<S>(FdMethod::kAba, reference, rws, rows.q[k].cast<S>(),
                                    rows.v[k].cast<S>(), rows.u[k].cast<S>(), qdd);
    const bool flagged = !(x.check(0, b) > S(0)) || !lane<S>(x.out, b).allFinite();
    ++t.states;
    t.refused += st.ok() ? 0 : 1;
    t.flagged += flagged ? 1 : 0;
    if (flagged && st.ok()) {
      ++t.over_flagged;
      t.over_flagged_rho =
          std::max(t.over_flagged_rho, st.min_joint_inertia_ratio / tiny_joint_inertia_ratio<S>());
    }
    if (!st.ok() && !flagged) {
      ++t.missed;
      ADD_FAILURE() << label << ", state " << b << ": the reference refuses it ("
                    << failure_name(st.kind) << ": " << st.detail
                    << ") but the kernel passed it with margin " << x.check(0, b);
    }
  }
  return t;
}

template <typename S>
void check_families() {
  const std::vector<soadyn::test::StabilityCase> cases = soadyn::test::stability_families(4);
  for (Isa isa : supported_isas()) {
    Tally all;
    for (const soadyn::test::StabilityCase& c : cases) {
      const Tally t =
          compare<S>(c.chain, c.states, isa, c.label + " on " + std::string(isa_name(isa)));
      all.states += t.states;
      all.refused += t.refused;
      all.flagged += t.flagged;
      all.missed += t.missed;
    }
    EXPECT_EQ(all.missed, 0);
    // the families reach beyond the threshold: the check is exercised
    EXPECT_GT(all.refused, 0);
    std::printf(
        "[ families %s %s ] %d states: %d refused by the reference, %d flagged, %d missed\n",
        sizeof(S) == 4 ? "f32" : "f64", std::string(isa_name(isa)).c_str(), all.states, all.refused,
        all.flagged, all.missed);
  }
}

TEST(SimdAccuracyCheck, NeverMissesAStateTheReferenceRefusesDouble) {
  check_families<double>();
}
TEST(SimdAccuracyCheck, NeverMissesAStateTheReferenceRefusesFloat) {
  check_families<float>();
}

// Over-flagging costs one reference evaluation per flagged state. The check
// flags below 2× the threshold by design (kKernelCheckSafety), times the
// looseness of its bounds: on λmin D (exact for 1-DOF joints) and on
// λmax H R H* (tr 𝔍 / 2 for a revolute joint, up to ~13× the axial moment when
// the outboard bodies lie along the axis). Measured in float: a flagged state
// the reference accepts has ρ at most 2.1× the threshold on the spherical
// chain, 26× on the random 32-link chain; the bound is 32×. The arms' states
// are far from the threshold (ρ ≥ 0.025 for the Panda, 5e-3 for the humanoid
// arm) and are never flagged; the spherical chain in float is not (ρ median
// 2.9e-4 = 2.4× the float threshold: 37% of its states flagged, 1.4% refused
// by the reference), nor the random chain (2% flagged, 0.05% refused).
template <typename S>
void check_over_flagging() {
  std::vector<std::pair<std::string, Chain<double>>> models;
  for (const Chain<double>& arm : soadyn::test::bundled_arms()) models.push_back({arm.name(), arm});
  models.push_back({"humanoid_arm", load_model(soadyn::test::model_path("humanoid_arm.json"))});
  models.push_back(
      {"spherical_chain", load_model(soadyn::test::model_path("spherical_chain.json"))});
  models.push_back({"rp32", soadyn::test::random_rp_chain(32, 132)});
  for (const auto& [name, chain] : models) {
    std::vector<RandomState> states;
    for (int b = 0; b < soadyn::test::sweep_states(10000); ++b)
      states.push_back(random_state(chain, 1000 + static_cast<std::uint64_t>(b)));
    for (Isa isa : supported_isas()) {
      SCOPED_TRACE(name + " on " + std::string(isa_name(isa)));
      const Tally t = compare<S>(chain, states, isa, name);
      EXPECT_EQ(t.missed, 0);
      EXPECT_LE(t.over_flagged_rho, 32.0);
      const bool arm = name == "panda" || name == "ur5" || name == "humanoid_arm";
      if (arm) {
        EXPECT_EQ(t.flagged, 0);
      }
      std::printf(
          "[ %s %s %s ] %d states: %d refused by the reference, %d flagged, %d of them accepted "
          "(rho at most %.2g x the threshold)\n",
          name.c_str(), sizeof(S) == 4 ? "f32" : "f64", std::string(isa_name(isa)).c_str(),
          t.states, t.refused, t.flagged, t.over_flagged, t.over_flagged_rho);
    }
  }
}

TEST(SimdAccuracyCheck, OverFlaggingIsRareAndNearTheThresholdDouble) {
  check_over_flagging<double>();
}
TEST(SimdAccuracyCheck, OverFlaggingIsRareAndNearTheThresholdFloat) {
  check_over_flagging<float>();
}

}  // namespace
}  // namespace soadyn::simd::test
