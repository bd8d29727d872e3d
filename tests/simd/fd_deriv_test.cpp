// The batched ∇FD (simd/batch_derivatives.hpp: the AB kernel, the ∇ID kernel,
// the per-lane Cholesky solves) against the reference
// core::forward_dynamics_derivatives_checked on random states of the test
// models, on every supported ISA and the emulated W = 4 lanes for the solves:
// β̇, ∂β̇/∂θ, ∂β̇/∂β and 𝔐⁻¹, each compared per state in the Frobenius norm
// relative to the reference's norm (worst over the states).
//
// Tolerances: −𝔐⁻¹ ∂T/∂x amplifies the rounding of ∂T/∂x and 𝔐 by up to
// cond(𝔐), which random states of long chains make large, so the bound is
// relative to the reference's own error in the same precision against long
// double: within max(tol, 4 × that error), tol = 1e-12 for double and 2e-4
// for float (the float target on arms is 1e-3; measured worst figures
// in docs/derivatives.md). Every state the reference in that precision
// refuses must be flagged by the kernels' checks (they may flag more, never
// less: simd/README.md).
#include <gtest/gtest.h>

#include <cmath>
#include <cstdio>
#include <limits>

#include "core/forward_dynamics_derivatives.hpp"
#include "core/random_chain.hpp"
#include "simd/batch_derivatives.hpp"

#define SOADYN_SIMD_NS emulated_fd_deriv_test
#include "simd/emulated.hpp"
#include "simd/kernels/fd_deriv_kernel.hpp"
#include "tests/simd/derivatives_test_util.hpp"
#include "tests/simd/simd_test_util.hpp"
#include "tests/support/sanitizers.hpp"

namespace soadyn::simd::test {
namespace {

constexpr std::uint64_t kSeed = 43;

int states_for(int n_links) {
  return (n_links > 32 ? soadyn::test::sweep_states(30) : soadyn::test::sweep_states(500)) + 3;
}

// Per state: the four outputs (matrices flattened row-major) and whether it
// was computed (reference: status kNone; kernels: both checks passed).
struct FdRows {
  std::vector<VecX<double>> qdd, dq, dv, minv;
  std::vector<bool> ok;
};

template <typename R>
FdRows reference(const Chain<double>& model_f64, const RowStates& s) {
  const Chain<R> model = model_f64.cast<R>();
  DerivativesWorkspace<R> ws(model);
  FdDerivatives<R> out(model);
  FdRows rows;
  for (std::size_t b = 0; b < s.q.size(); ++b) {
    const StateStatus st = forward_dynamics_derivatives_checked<R>(
        model, ws, s.q[b].cast<R>(), s.v[b].cast<R>(), s.u[b].cast<R>(), out);
    rows.ok.push_back(st.kind == Failure::kNone);
    rows.qdd.push_back(out.qdd.template cast<double>());
    rows.dq.push_back(row_major(out.dqdd_dq));
    rows.dv.push_back(row_major(out.dqdd_dv));
    rows.minv.push_back(row_major(out.dqdd_dtau));
  }
  return rows;
}

// Worst error over the states both computed.
double worst_of(const FdRows& x, const FdRows& ref) {
  double worst = 0;
  for (std::size_t b = 0; b < ref.ok.size(); ++b) {
    if (!x.ok[b] || !ref.ok[b]) continue;
    worst =
        std::max({worst, relative_error(x.qdd[b], ref.qdd[b]), relative_error(x.dq[b], ref.dq[b]),
                  relative_error(x.dv[b], ref.dv[b]), relative_error(x.minv[b], ref.minv[b])});
  }
  return worst;
}

template <typename S>
struct SoaFd {
  SoaFd(int nv, std::ptrdiff_t B)
      : qdd(nv, B), dq(nv * nv, B), dv(nv * nv, B), minv(nv * nv, B), check(2, B) {}
  SoaBatch<S> qdd, dq, dv, minv, check;
  FdDerivativeViews<S> views() { return {qdd, dq, dv, minv, check}; }
  FdRows rows() const {
    FdRows r;
    for (std::ptrdiff_t b = 0; b < qdd.batch(); ++b) {
      r.qdd.push_back(lane<S>(qdd, b));
      r.dq.push_back(lane<S>(dq, b));
      r.dv.push_back(lane<S>(dv, b));
      r.minv.push_back(lane<S>(minv, b));
      r.ok.push_back(check(0, b) > S(0) && check(1, b) > S(0));
    }
    return r;
  }
};

const std::vector<NamedModel>& kernel_models() {
  static const std::vector<NamedModel> models = [] {
    std::vector<NamedModel> m = derivative_kernel_models();
    // nv = 8 and 9: the last block compiled for its nv and the first with
    // run-time loops (kFdDerivFixedNv)
    for (int n : {8, 9}) {
      RandomChainOptions o;
      o.n_links = n;
      o.seed = 400 + static_cast<std::uint64_t>(n);
      o.types = {JointType::kRevolute, JointType::kPrismatic};
      m.push_back({"one_dof" + std::to_string(n), random_chain(o), n});
    }
    return m;
  }();
  return models;
}

template <typename S>
void check_equivalence(double tol_floor) {
  for (const NamedModel& m : kernel_models()) {
    const bool multi_dof = has_multi_dof_joints(m);
    if (std::is_same_v<S, float> && multi_dof) continue;
    SCOPED_TRACE(m.label);
    const RowStates s = random_states(m.model, states_for(m.n_links), kSeed);
    const FdRows ref = reference<long double>(m.model, s);
    const FdRows ref_same = reference<S>(m.model, s);  // the reference in the same precision
    const double tol = std::max(tol_floor, 4 * worst_of(ref_same, ref));
    const BatchModel<S> model(m.model);
    BatchWorkspace<S> ws(model, fd_derivatives_staged_rows(model));
    SoaStates<S> x(s, m.model.nq(), m.model.nv());
    SoaFd<S> out(m.model.nv(), static_cast<std::ptrdiff_t>(s.size()));
    for (Isa isa : supported_isas()) {
      SCOPED_TRACE(isa_name(isa));
      batch_fd_derivatives(model, ws, x.q, x.v, x.u, out.views(), isa);
      const FdRows got = out.rows();
      const double err = worst_of(got, ref);
      EXPECT_LE(err, tol);
      int refused = 0, flagged = 0;
      for (std::size_t b = 0; b < ref.ok.size(); ++b) {
        refused += ref_same.ok[b] ? 0 : 1;
        flagged += got.ok[b] ? 0 : 1;
        if (!ref_same.ok[b]) {
          EXPECT_FALSE(got.ok[b]) << "state " << b;
        }
      }
      char text[128];
      std::snprintf(text, sizeof text, "%.2e (reference %.2e) refused %d flagged %d", err,
                    worst_of(ref_same, ref), refused, flagged);
      ::testing::Test::RecordProperty(m.label + "_" + std::string(isa_name(isa)), text);
    }
  }
}

TEST(SimdFdDerivatives, DoubleMatchesReference) {
  check_equivalence<double>(1e-12);
}

TEST(SimdFdDerivatives, FloatMatchesLongDoubleReference) {
  check_equivalence<float>(2e-4);
}

// The solves on emulated lanes (W = 4) give the same numbers as on the ISA
// kernels to rounding, from the same ∇ID inputs.
TEST(SimdFdDerivatives, EmulatedSolvesMatch) {
  const NamedModel& m = test_models().front();
  const int nv = m.model.nv();
  const RowStates s = random_states(m.model, 29, kSeed);
  const BatchModel<double> model(m.model);
  BatchWorkspace<double> ws(model, fd_derivatives_staged_rows(model));
  SoaStates<double> x(s, m.model.nq(), nv);
  SoaFd<double> out(nv, 29);
  batch_fd_derivatives(model, ws, x.q, x.v, x.u, out.views());
  // ∇ID at the same β̇, then the emulated solves
  SoaBatch<double> tau(nv, 29), dq(nv * nv, 29), dv(nv * nv, 29), mass(nv * nv, 29);
  batch_rnea_derivatives(model, ws, x.q, x.v, out.qdd, tau, dq, dv, mass);
  SoaBatch<double> rdq(nv * nv, 29), rdv(nv * nv, 29), rminv(nv * nv, 29), pivot(1, 29);
  KernelCall<double> call{};
  call.in[0] = {mass.data(), mass.stride(), nv * nv};
  call.in[1] = {dq.data(), dq.stride(), nv * nv};
  call.in[2] = {dv.data(), dv.stride(), nv * nv};
  call.out[0] = {rdq.data(), rdq.stride(), nv * nv};
  call.out[1] = {rdv.data(), rdv.stride(), nv * nv};
  call.out[2] = {rminv.data(), rminv.stride(), nv * nv};
  call.out[3] = {pivot.data(), pivot.stride(), 1};
  call.n_in = 3;
  call.n_out = 4;
  call.count = 29;
  call.scratch = ws.scratch();
  call.scratch_bytes = ws.bytes();
  emulated_fd_deriv_test::fd_deriv_lanes<Emulated<double, 4>>(model.kernel_model(), call);
  for (std::ptrdiff_t b = 0; b < 29; ++b) {
    EXPECT_LE(relative_error(lane<double>(rdq, b), lane<double>(out.dq, b)), 1e-13);
    EXPECT_LE(relative_error(lane<double>(rdv, b), lane<double>(out.dv, b)), 1e-13);
    EXPECT_LE(relative_error(lane<double>(rminv, b), lane<double>(out.minv, b)), 1e-13);
    EXPECT_GT(pivot(0, b), 0.0);
  }
}

// A lane whose results are not finite (here an infinite ∂T/∂θ entry, 𝔐
// fine) gets a NaN pivot row; the other lanes keep their positive pivot.
TEST(SimdFdDerivatives, NonFiniteResultsMakeThePivotRowNaN) {
  const NamedModel& m = test_models().front();
  const int nv = m.model.nv();
  constexpr std::ptrdiff_t kStates = 13, kBad = 6;
  const RowStates s = random_states(m.model, kStates, kSeed);
  const BatchModel<double> model(m.model);
  BatchWorkspace<double> ws(model, fd_derivatives_staged_rows(model));
  SoaStates<double> x(s, m.model.nq(), nv);
  SoaFd<double> out(nv, kStates);
  batch_fd_derivatives(model, ws, x.q, x.v, x.u, out.views());
  SoaBatch<double> tau(nv, kStates), dq(nv * nv, kStates), dv(nv * nv, kStates),
      mass(nv * nv, kStates);
  batch_rnea_derivatives(model, ws, x.q, x.v, out.qdd, tau, dq, dv, mass);
  dq(nv + 1, kBad) = std::numeric_limits<double>::infinity();
  SoaBatch<double> rdq(nv * nv, kStates), rdv(nv * nv, kStates), rminv(nv * nv, kStates),
      pivot(1, kStates);
  KernelCall<double> call{};
  call.in[0] = {mass.data(), mass.stride(), nv * nv};
  call.in[1] = {dq.data(), dq.stride(), nv * nv};
  call.in[2] = {dv.data(), dv.stride(), nv * nv};
  call.out[0] = {rdq.data(), rdq.stride(), nv * nv};
  call.out[1] = {rdv.data(), rdv.stride(), nv * nv};
  call.out[2] = {rminv.data(), rminv.stride(), nv * nv};
  call.out[3] = {pivot.data(), pivot.stride(), 1};
  call.n_in = 3;
  call.n_out = 4;
  call.count = static_cast<std::size_t>(kStates);
  call.scratch = ws.scratch();
  call.scratch_bytes = ws.bytes();
  emulated_fd_deriv_test::fd_deriv_lanes<Emulated<double, 4>>(model.kernel_model(), call);
  for (std::ptrdiff_t b = 0; b < kStates; ++b) {
    if (b == kBad)
      EXPECT_TRUE(std::isnan(pivot(0, b)));
    else
      EXPECT_GT(pivot(0, b), 0.0) << "state " << b;
  }
}

// 𝔐⁻¹ 𝔐 = I per lane (the identity of the issue, independent of the reference).
TEST(SimdFdDerivatives, InverseTimesMassIsIdentity) {
  for (const NamedModel& m : kernel_models()) {
    if (m.n_links > 32) continue;
    SCOPED_TRACE(m.label);
    const int nv = m.model.nv();
    const RowStates s = random_states(m.model, 50, kSeed);
    const BatchModel<double> model(m.model);
    BatchWorkspace<double> ws(model, fd_derivatives_staged_rows(model));
    SoaStates<double> x(s, m.model.nq(), nv);
    SoaFd<double> out(nv, 50);
    batch_fd_derivatives(model, ws, x.q, x.v, x.u, out.views());
    SoaBatch<double> mass(nv * nv, 50);
    batch_crba(model, ws, x.q, mass);
    for (std::ptrdiff_t b = 0; b < 50; ++b) {
      if (!(out.check(0, b) > 0 && out.check(1, b) > 0)) continue;
      const VecX<double> mi = lane<double>(out.minv, b), mm = lane<double>(mass, b);
      const Eigen::Map<const MatX<double>> Minv(mi.data(), nv, nv), M(mm.data(), nv, nv);
      const MatX<double> I = Minv * M;
      // cond(𝔐) · ε bounds the error; the random states here keep cond(𝔐) < 1e8
      EXPECT_LE((I - MatX<double>::Identity(nv, nv)).norm(), 1e-7) << "state " << b;
    }
  }
}

}  // namespace
}  // namespace soadyn::simd::test
