#include "core/step_derivatives.hpp"

#include <cmath>
#include <limits>
#include <string>

#include "core/error.hpp"
#include "core/forward_dynamics_derivatives.hpp"
#include "core/joint_derivatives.hpp"
#include "core/kinematics.hpp"

namespace soadyn {

namespace {

// The sensitivities below are nv × 3nv: the columns are the inputs (δθ, δβ, δT).

template <typename S>
void check_inputs(const Chain<S>& model, const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau,
                  S dt, const StepDerivatives<S>& out) {
  check_vector<S>(q, model.nq(), "q");
  check_vector<S>(v, model.nv(), "v");
  check_vector<S>(tau, model.nv(), "tau");
  check_unit_quaternions(model, q.data());
  if (!(dt > S(0)) || !std::isfinite(static_cast<double>(dt)))
    throw InputError("dt must be a positive finite number, got " +
                     std::to_string(static_cast<double>(dt)));
  check_shape(out, model);
}

// β̇_s = FD(θ_s, β_s, T − d ⊙ β_s) and its sensitivity to the inputs, given
// those of θ_s (dq, tangent space at θ_s) and β_s (dv):
//   ∂β̇_s = ∂FD/∂θ dq + (∂FD/∂β − 𝔐⁻¹ diag(d)) dv + 𝔐⁻¹ [0, 0, I].
// β̇_s into ws.fd.qdd, its sensitivity into da.
template <typename S>
StateStatus stage_acceleration(const Chain<S>& model, DerivativesWorkspace<S>& ws,
                               const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau,
                               const MatX<S>& dq, const MatX<S>& dv, MatX<S>& da) {
  const int nv = model.nv();
  ws.tau_stage = tau - model.damping().cwiseProduct(v);
  const StateStatus status =
      forward_dynamics_derivatives_checked(model, ws, q, v, ws.tau_stage, ws.fd);
  if (!status.ok()) return status;
  ws.fd.dqdd_dv.noalias() -= ws.fd.dqdd_dtau * model.damping().asDiagonal();
  da.noalias() = ws.fd.dqdd_dq * dq;
  da.noalias() += ws.fd.dqdd_dv * dv;
  da.rightCols(nv) += ws.fd.dqdd_dtau;
  return status;
}

// θ_out = θ ⊕ c w and its sensitivity dq_out = Jq(c w) [I, 0, 0] + Jw(c w) c dw,
// joint by joint (Jq, Jw are block diagonal).
template <typename S>
void integrate_with_sensitivity(const Chain<S>& model, const VecIn<S>& q, S c, const VecX<S>& w,
                                const MatX<S>& dw, VecX<S>& q_out, MatX<S>& dq_out) {
  SmallVec<S> cw;
  SmallMat<S> Jq, Jw;
  for (const Link<S>& l : model.links()) {
    const Joint<S>& j = l.joint;
    cw = c * w.segment(j.iv, j.nv);
    integrate_configuration(j, q.data() + j.iq, w.data() + j.iv, c, q_out.data() + j.iq);
    integrate_configuration_jacobians(j, cw.data(), Jq, Jw);
    dq_out.middleRows(j.iv, j.nv).noalias() = c * Jw * dw.middleRows(j.iv, j.nv);
    dq_out.block(j.iv, j.iv, j.nv, j.nv) += Jq;
  }
}

// [0, I, 0]: the sensitivity of β itself.
template <typename S>
void set_velocity_seed(MatX<S>& m, int nv) {
  m.setZero();
  m.middleCols(nv, nv).setIdentity();
}

// Stage 1 at the start state (θ, β): the seeds δθ = [I, 0, 0], δβ = [0, I, 0]
// into ws.dq_stage, ws.dv_stage, and stage_acceleration from them.
template <typename S>
StateStatus start_stage_acceleration(const Chain<S>& model, DerivativesWorkspace<S>& ws,
                                     const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau) {
  const int nv = model.nv();
  ws.dq_stage.setZero();
  ws.dq_stage.leftCols(nv).setIdentity();
  set_velocity_seed(ws.dv_stage, nv);
  return stage_acceleration(model, ws, q, v, tau, ws.dq_stage, ws.dv_stage, ws.da_stage);
}

template <typename S>
StateStatus fail(const StateStatus& status, StepDerivatives<S>& out) {
  const S nan = std::numeric_limits<S>::quiet_NaN();
  out.q_next.setConstant(nan);
  out.v_next.setConstant(nan);
  out.A.setConstant(nan);
  out.B.setConstant(nan);
  return status;
}

// A = [dq'; dv'] over the columns (δθ, δβ), B over δT.
template <typename S>
StateStatus finish(const DerivativesWorkspace<S>& ws, int nv, StepDerivatives<S>& out) {
  out.A.topRows(nv) = ws.dq_next.leftCols(2 * nv);
  out.A.bottomRows(nv) = ws.dv_next.leftCols(2 * nv);
  out.B.topRows(nv) = ws.dq_next.rightCols(nv);
  out.B.bottomRows(nv) = ws.dv_next.rightCols(nv);
  if (!out.q_next.allFinite() || !out.v_next.allFinite() || !out.A.allFinite() ||
      !out.B.allFinite())
    return fail(StateStatus{Failure::kNonFinite, -1, "the step or its derivatives are not finite"},
                out);
  return {};
}

template <typename S>
void throw_if_failed(const StateStatus& status) {
  if (!status.ok()) throw NumericalError(status.detail);
}

}  // namespace

template <typename S>
StateStatus semi_implicit_euler_derivatives_checked(const Chain<S>& model,
                                                    DerivativesWorkspace<S>& ws, const VecIn<S>& q,
                                                    const VecIn<S>& v, const VecIn<S>& tau, S dt,
                                                    StepDerivatives<S>& out) {
  check_inputs(model, q, v, tau, dt, out);
  const int nv = model.nv();
  const StateStatus status = start_stage_acceleration(model, ws, q, v, tau);
  if (!status.ok()) return fail(status, out);
  // β' = β + dt β̇
  out.v_next = v + dt * ws.fd.qdd;
  ws.dv_next = ws.dv_stage + dt * ws.da_stage;
  // θ' = θ ⊕ dt β'
  integrate_with_sensitivity(model, q, dt, out.v_next, ws.dv_next, out.q_next, ws.dq_next);
  return finish(ws, nv, out);
}

template <typename S>
StateStatus explicit_euler_derivatives_checked(const Chain<S>& model, DerivativesWorkspace<S>& ws,
                                               const VecIn<S>& q, const VecIn<S>& v,
                                               const VecIn<S>& tau, S dt, StepDerivatives<S>& out) {
  check_inputs(model, q, v, tau, dt, out);
  const int nv = model.nv();
  const StateStatus status = start_stage_acceleration(model, ws, q, v, tau);
  if (!status.ok()) return fail(status, out);
  // θ' = θ ⊕ dt β,  β' = β + dt β̇ (both from the start state)
  ws.v_stage = v;
  integrate_with_sensitivity(model, q, dt, ws.v_stage, ws.dv_stage, out.q_next, ws.dq_next);
  out.v_next = v + dt * ws.fd.qdd;
  ws.dv_next = ws.dv_stage + dt * ws.da_stage;
  return finish(ws, nv, out);
}

template <typename S>
StateStatus rk4_derivatives_checked(const Chain<S>& model, DerivativesWorkspace<S>& ws,
                                    const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau, S dt,
                                    StepDerivatives<S>& out) {
  check_inputs(model, q, v, tau, dt, out);
  const int nv = model.nv();
  // Stage 1 at (θ, β).
  ws.v_stage = v;
  StateStatus status = start_stage_acceleration(model, ws, q, v, tau);
  if (!status.ok()) return fail(status, out);
  ws.v_sum = ws.v_stage;
  ws.dv_sum = ws.dv_stage;
  ws.a_sum = ws.fd.qdd;
  ws.da_sum = ws.da_stage;
  // Stages 2, 3 at the half step, 4 at the full step, each from the previous stage.
  const S c[3] = {dt / S(2), dt / S(2), dt};
  const S weight[3] = {S(2), S(2), S(1)};
  for (int s = 0; s < 3; ++s) {
    // θ_s = θ ⊕ c β_{s−1}, β_s = β + c β̇_{s−1}
    integrate_with_sensitivity(model, q, c[s], ws.v_stage, ws.dv_stage, ws.q_stage, ws.dq_stage);
    ws.v_stage = v + c[s] * ws.fd.qdd;
    set_velocity_seed(ws.dv_stage, nv);
    ws.dv_stage += c[s] * ws.da_stage;
    status = stage_acceleration(model, ws, ws.q_stage, ws.v_stage, tau, ws.dq_stage, ws.dv_stage,
                                ws.da_stage);
    if (!status.ok()) return fail(status, out);
    ws.v_sum += weight[s] * ws.v_stage;
    ws.dv_sum += weight[s] * ws.dv_stage;
    ws.a_sum += weight[s] * ws.fd.qdd;
    ws.da_sum += weight[s] * ws.da_stage;
  }
  // θ' = θ ⊕ dt/6 Σ w β_s,  β' = β + dt/6 Σ w β̇_s
  integrate_with_sensitivity(model, q, dt / S(6), ws.v_sum, ws.dv_sum, out.q_next, ws.dq_next);
  out.v_next = v + dt / S(6) * ws.a_sum;
  set_velocity_seed(ws.dv_next, nv);
  ws.dv_next += dt / S(6) * ws.da_sum;
  return finish(ws, nv, out);
}

template <typename S>
void semi_implicit_euler_derivatives(const Chain<S>& model, DerivativesWorkspace<S>& ws,
                                     const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau,
                                     S dt, StepDerivatives<S>& out) {
  throw_if_failed<S>(semi_implicit_euler_derivatives_checked(model, ws, q, v, tau, dt, out));
}

template <typename S>
void explicit_euler_derivatives(const Chain<S>& model, DerivativesWorkspace<S>& ws,
                                const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau, S dt,
                                StepDerivatives<S>& out) {
  throw_if_failed<S>(explicit_euler_derivatives_checked(model, ws, q, v, tau, dt, out));
}

template <typename S>
void rk4_derivatives(const Chain<S>& model, DerivativesWorkspace<S>& ws, const VecIn<S>& q,
                     const VecIn<S>& v, const VecIn<S>& tau, S dt, StepDerivatives<S>& out) {
  throw_if_failed<S>(rk4_derivatives_checked(model, ws, q, v, tau, dt, out));
}

#define SOADYN_INSTANTIATE(S)                                                                      \
  template StateStatus semi_implicit_euler_derivatives_checked(                                    \
      const Chain<S>&, DerivativesWorkspace<S>&, const VecIn<S>&, const VecIn<S>&,                 \
      const VecIn<S>&, S, StepDerivatives<S>&);                                                    \
  template StateStatus explicit_euler_derivatives_checked(                                         \
      const Chain<S>&, DerivativesWorkspace<S>&, const VecIn<S>&, const VecIn<S>&,                 \
      const VecIn<S>&, S, StepDerivatives<S>&);                                                    \
  template StateStatus rk4_derivatives_checked(const Chain<S>&, DerivativesWorkspace<S>&,          \
                                               const VecIn<S>&, const VecIn<S>&, const VecIn<S>&,  \
                                               S, StepDerivatives<S>&);                            \
  template void semi_implicit_euler_derivatives(const Chain<S>&, DerivativesWorkspace<S>&,         \
                                                const VecIn<S>&, const VecIn<S>&, const VecIn<S>&, \
                                                S, StepDerivatives<S>&);                           \
  template void explicit_euler_derivatives(const Chain<S>&, DerivativesWorkspace<S>&,              \
                                           const VecIn<S>&, const VecIn<S>&, const VecIn<S>&, S,   \
                                           StepDerivatives<S>&);                                   \
  template void rk4_derivatives(const Chain<S>&, DerivativesWorkspace<S>&, const VecIn<S>&,        \
                                const VecIn<S>&, const VecIn<S>&, S, StepDerivatives<S>&);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
