// The batched ∇ID kernel (simd/kernels/rnea_deriv_kernel.hpp) against the
// reference core::inverse_dynamics_derivatives on random states of every test
// model, on every supported ISA and the emulated W = 2, 4, 8 lanes: T, ∂T/∂θ,
// ∂T/∂β and 𝔐, each compared per state in the Frobenius norm relative to the
// reference's norm (worst over the states).
//
// Tolerances: the kernel runs the same recursions in other frames (the
// base's axes, each link's quantities about its own origin) with fused
// multiply-adds, so it differs from the reference by rounding alone, which
// grows with the chain like the RNEA kernel's (tests/simd/rnea_test.cpp),
// whose tolerances these are:
//  * double, arms and revolute/prismatic chains: against the reference in
//    double, 1e-12 for N ≤ 32, 1e-11 for N = 128 (measured worst 4.2e-14 for
//    N ≤ 32, 9.9e-14 for N = 128, AVX2, SSE2 and scalar);
//  * double, chains with multi-DOF joints: against the reference in long
//    double, within max(2e-11, 4 × the double reference's own error) — their
//    random states can make the terms cancel, as for the RNEA (measured
//    ≤ 1.5e-13);
//  * float against long double: 2e-5 for N ≤ 32, 1e-4 for N = 128 (measured
//    ≤ 1.5e-5, on the 2-link chain, and 6.7e-6: about N_ops · ε_f on the
//    largest entries).
// The number of states is not a multiple of any lane width, so the staged
// partial block is exercised.
#include <gtest/gtest.h>

#include <cstdio>

#include "core/inverse_dynamics_derivatives.hpp"
#include "core/random_chain.hpp"
#include "simd/batch_derivatives.hpp"

#define SOADYN_SIMD_NS emulated_rnea_deriv_test
#include "simd/emulated.hpp"
#include "simd/kernels/rnea_deriv_kernel.hpp"
#include "tests/simd/derivatives_test_util.hpp"
#include "tests/simd/simd_test_util.hpp"
#include "tests/support/sanitizers.hpp"

namespace soadyn::simd::test {
namespace {

constexpr std::uint64_t kSeed = 41;

int states_for(int n_links) {
  return (n_links > 32 ? soadyn::test::sweep_states(40) : soadyn::test::sweep_states(1000)) + 3;
}

// The four outputs of every state, matrices flattened row-major.
struct IdDerivativeRows {
  std::vector<VecX<double>> tau, dq, dv, mass;
};

template <typename R>
IdDerivativeRows reference(const Chain<double>& model_f64, const RowStates& s) {
  const Chain<R> model = model_f64.cast<R>();
  DerivativesWorkspace<R> ws(model);
  IdDerivatives<R> out(model);
  IdDerivativeRows rows;
  for (std::size_t b = 0; b < s.q.size(); ++b) {
    inverse_dynamics_derivatives<R>(model, ws, s.q[b].cast<R>(), s.v[b].cast<R>(), s.u[b].cast<R>(),
                                    out);
    rows.tau.push_back(out.tau.template cast<double>());
    rows.dq.push_back(row_major(out.dtau_dq));
    rows.dv.push_back(row_major(out.dtau_dv));
    rows.mass.push_back(row_major(out.dtau_dqdd));
  }
  return rows;
}

double worst_of(const IdDerivativeRows& x, const IdDerivativeRows& ref) {
  return std::max({worst_error(x.tau, ref.tau), worst_error(x.dq, ref.dq),
                   worst_error(x.dv, ref.dv), worst_error(x.mass, ref.mass)});
}

// The kernel's outputs over one batch.
template <typename S>
struct SoaOutputs {
  SoaOutputs(int nv, std::ptrdiff_t B)
      : tau(nv, B), dq(nv * nv, B), dv(nv * nv, B), mass(nv * nv, B) {}
  SoaBatch<S> tau, dq, dv, mass;
  IdDerivativeRows rows() const {
    IdDerivativeRows r;
    for (std::ptrdiff_t b = 0; b < tau.batch(); ++b) {
      r.tau.push_back(lane<S>(tau, b));
      r.dq.push_back(lane<S>(dq, b));
      r.dv.push_back(lane<S>(dv, b));
      r.mass.push_back(lane<S>(mass, b));
    }
    return r;
  }
};

// The emulated-lane kernel of width W over the states.
template <typename S, int W>
IdDerivativeRows run_emulated(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaStates<S>& x,
                              SoaOutputs<S>& out) {
  KernelCall<S> call{};
  call.in[0] = {x.q.data(), x.q.stride(), static_cast<int>(x.q.rows())};
  call.in[1] = {x.v.data(), x.v.stride(), static_cast<int>(x.v.rows())};
  call.in[2] = {x.u.data(), x.u.stride(), static_cast<int>(x.u.rows())};
  call.out[0] = {out.tau.data(), out.tau.stride(), static_cast<int>(out.tau.rows())};
  call.out[1] = {out.dq.data(), out.dq.stride(), static_cast<int>(out.dq.rows())};
  call.out[2] = {out.dv.data(), out.dv.stride(), static_cast<int>(out.dv.rows())};
  call.out[3] = {out.mass.data(), out.mass.stride(), static_cast<int>(out.mass.rows())};
  call.n_in = 3;
  call.n_out = 4;
  call.count = static_cast<std::size_t>(x.q.batch());
  call.scratch = ws.scratch();
  call.scratch_bytes = ws.bytes();
  emulated_rnea_deriv_test::rnea_deriv_lanes<Emulated<S, W>>(model.kernel_model(), call);
  return out.rows();
}

// The test models with every joint type but the universal one, which the
// kernel refuses (checked below).
const std::vector<NamedModel>& kernel_models() {
  static const std::vector<NamedModel> models = derivative_kernel_models();
  return models;
}

template <typename S>
void check_equivalence(double tol_short, double tol_long) {
  for (const NamedModel& m : kernel_models()) {
    const bool multi_dof = has_multi_dof_joints(m);
    if (std::is_same_v<S, float> && multi_dof) continue;  // float: arms and r/p chains
    SCOPED_TRACE(m.label);
    const RowStates s = random_states(m.model, states_for(m.n_links), kSeed);
    const bool against_long_double = std::is_same_v<S, float> || multi_dof;
    const IdDerivativeRows ref =
        against_long_double ? reference<long double>(m.model, s) : reference<double>(m.model, s);
    double tol = m.n_links <= 32 ? tol_short : tol_long;
    if (std::is_same_v<S, double> && multi_dof)
      tol = std::max(2e-11, 4 * worst_of(reference<double>(m.model, s), ref));
    const BatchModel<S> model(m.model);
    BatchWorkspace<S> ws(model, rnea_derivatives_staged_rows(model));
    SoaStates<S> x(s, m.model.nq(), m.model.nv());
    SoaOutputs<S> out(m.model.nv(), static_cast<std::ptrdiff_t>(s.size()));
    for (Isa isa : supported_isas()) {
      SCOPED_TRACE(isa_name(isa));
      batch_rnea_derivatives(model, ws, x.q, x.v, x.u, out.tau, out.dq, out.dv, out.mass, isa);
      const double err = worst_of(out.rows(), ref);
      EXPECT_LE(err, tol);
      char text[16];
      std::snprintf(text, sizeof text, "%.2e", err);
      ::testing::Test::RecordProperty(m.label + "_" + std::string(isa_name(isa)), text);
    }
    EXPECT_LE((worst_of(run_emulated<S, 2>(model, ws, x, out), ref)), tol);
    EXPECT_LE((worst_of(run_emulated<S, 4>(model, ws, x, out), ref)), tol);
    EXPECT_LE((worst_of(run_emulated<S, 8>(model, ws, x, out), ref)), tol);
  }
}

TEST(SimdRneaDerivatives, DoubleMatchesReference) {
  check_equivalence<double>(1e-12, 1e-11);
}

TEST(SimdRneaDerivatives, FloatMatchesLongDoubleReference) {
  check_equivalence<float>(2e-5, 1e-4);
}

// Without a mass row the other outputs are the same, bit for bit.
TEST(SimdRneaDerivatives, MassIsOptional) {
  const NamedModel& m = test_models().front();
  const RowStates s = random_states(m.model, 37, kSeed);
  const BatchModel<double> model(m.model);
  BatchWorkspace<double> ws(model, rnea_derivatives_staged_rows(model));
  SoaStates<double> x(s, m.model.nq(), m.model.nv());
  SoaOutputs<double> with(m.model.nv(), 37), without(m.model.nv(), 37);
  batch_rnea_derivatives(model, ws, x.q, x.v, x.u, with.tau, with.dq, with.dv, with.mass);
  batch_rnea_derivatives(model, ws, x.q, x.v, x.u, without.tau, without.dq, without.dv,
                         SoaView<double>{});
  for (std::ptrdiff_t b = 0; b < 37; ++b) {
    EXPECT_EQ(lane<double>(with.dq, b), lane<double>(without.dq, b));
    EXPECT_EQ(lane<double>(with.dv, b), lane<double>(without.dv, b));
    EXPECT_EQ(lane<double>(with.tau, b), lane<double>(without.tau, b));
  }
}

// Refused before any work: a universal joint, wrong shapes, a small workspace.
TEST(SimdRneaDerivatives, RefusesWhatItCannotCompute) {
  const Chain<double> universal = soadyn::test::random_mixed_chain(32, 232);
  bool has_universal = false;
  for (const Link<double>& l : universal.links())
    has_universal = has_universal || l.joint.type == JointType::kUniversal;
  ASSERT_TRUE(has_universal);
  const BatchModel<double> u_model(universal);
  EXPECT_FALSE(rnea_derivatives_supported(u_model));
  const RowStates su = random_states(universal, 5, kSeed);
  BatchWorkspace<double> u_ws(u_model, rnea_derivatives_staged_rows(u_model));
  SoaStates<double> xu(su, universal.nq(), universal.nv());
  SoaOutputs<double> ou(universal.nv(), 5);
  EXPECT_THROW(
      batch_rnea_derivatives(u_model, u_ws, xu.q, xu.v, xu.u, ou.tau, ou.dq, ou.dv, ou.mass),
      InputError);

  const NamedModel& m = test_models().front();
  const RowStates s = random_states(m.model, 5, kSeed);
  const BatchModel<double> model(m.model);
  SoaStates<double> x(s, m.model.nq(), m.model.nv());
  SoaOutputs<double> out(m.model.nv(), 5);
  BatchWorkspace<double> small(model);  // the default staged rows
  EXPECT_THROW(
      batch_rnea_derivatives(model, small, x.q, x.v, x.u, out.tau, out.dq, out.dv, out.mass),
      InputError);
  BatchWorkspace<double> ws(model, rnea_derivatives_staged_rows(model));
  SoaBatch<double> short_dq(m.model.nv() * m.model.nv() - 1, 5);
  EXPECT_THROW(
      batch_rnea_derivatives(model, ws, x.q, x.v, x.u, out.tau, short_dq, out.dv, out.mass),
      InputError);
  const SoaConstView<double> four_states = SoaConstView<double>(x.u).lanes(0, 4);
  EXPECT_THROW(
      batch_rnea_derivatives(model, ws, x.q, x.v, four_states, out.tau, out.dq, out.dv, out.mass),
      InputError);
}

}  // namespace
}  // namespace soadyn::simd::test
