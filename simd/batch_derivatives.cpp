#include "simd/batch_derivatives.hpp"

#include <string>

#include "core/error.hpp"
#include "simd/isa_entries.hpp"
#include "simd/kernels/rnea_deriv_slots.hpp"

namespace soadyn::simd {

namespace {

// The ∇ID kernel over checked arguments; T (tau_data) and 𝔐 may be null.
template <typename S>
void run_rnea_derivatives(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
                          SoaIn<S> qdd, S* tau_data, std::ptrdiff_t tau_stride, SoaOut<S> dtau_dq,
                          SoaOut<S> dtau_dv, SoaOut<S> mass, Isa isa) {
  const int nq = model.nq(), nv = model.nv();
  KernelCall<S> call{};
  call.in[0] = {q.data, q.stride, nq};
  call.in[1] = {v.data, v.stride, nv};
  call.in[2] = {qdd.data, qdd.stride, nv};
  call.n_in = 3;
  // rows without data are still staged (the kernel's scratch layout counts them)
  call.out[0] = {tau_data, tau_stride, nv};
  call.out[1] = {dtau_dq.data, dtau_dq.stride, nv * nv};
  call.out[2] = {dtau_dv.data, dtau_dv.stride, nv * nv};
  call.out[3] = {mass.data, mass.stride, nv * nv};
  call.n_out = 4;
  call.count = static_cast<std::size_t>(q.batch);
  call.scratch = ws.scratch();
  call.scratch_bytes = ws.bytes();
  detail::kernels<KernelFamily::kRneaDeriv, S>(isa).batch(model.kernel_model(), call);
}

}  // namespace

template <typename S>
int rnea_derivatives_staged_rows(const BatchModel<S>& model) {
  const int nv = model.nv();
  return model.nq() + 3 * nv + 3 * nv * nv + kRneaDerivLinkSlots * model.n_links() +
         kRneaDerivColumnSlots * nv;
}

template <typename S>
bool rnea_derivatives_supported(const BatchModel<S>& model) {
  const KernelModel<S> k = model.kernel_model();
  for (int i = 0; i < k.n_links; ++i)
    if (k.links[i].joint == JointType::kUniversal) return false;
  return true;
}

namespace {

// InputError pointing to the reference `instead` unless the kernels take `model`.
template <typename S>
void require_kernel_support(const BatchModel<S>& model, const char* instead) {
  if (!rnea_derivatives_supported(model))
    throw InputError(
        std::string("the batched derivative kernels do not handle universal joints; use ") +
        instead);
}

}  // namespace

template <typename S>
void batch_rnea_derivatives(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q,
                            SoaIn<S> v, SoaIn<S> qdd, SoaOut<S> tau, SoaOut<S> dtau_dq,
                            SoaOut<S> dtau_dv, SoaOut<S> mass, Isa isa) {
  require_kernel_support(model, "inverse_dynamics_derivatives");
  const std::ptrdiff_t B = q.batch;
  const int nq = model.nq(), nv = model.nv();
  check_view(q, nq, B, "q");
  check_view(v, nv, B, "v");
  check_view(qdd, nv, B, "qdd");
  check_view(tau, nv, B, "tau");
  check_view(dtau_dq, nv * nv, B, "dtau_dq");
  check_view(dtau_dv, nv * nv, B, "dtau_dv");
  const bool with_mass = mass.data != nullptr;
  if (with_mass) check_view(mass, nv * nv, B, "mass");
  if (B == 0) return;
  ws.require(model, rnea_derivatives_staged_rows(model), "batch_rnea_derivatives");
  run_rnea_derivatives<S>(model, ws, q, v, qdd, tau.data, tau.stride, dtau_dq, dtau_dv,
                          with_mass ? mass : SoaOut<S>{}, isa);
}

template <typename S>
int fd_derivatives_staged_rows(const BatchModel<S>& model) {
  const int nv = model.nv();
  // the solves: in 𝔐, ∂T/∂θ, ∂T/∂β; out the three and the pivot row; the factor and a column
  const int solve_rows = 6 * nv * nv + 1 + nv * nv + nv;
  const int id_rows = rnea_derivatives_staged_rows(model);
  return solve_rows > id_rows ? solve_rows : id_rows;
}

template <typename S>
void batch_fd_derivatives(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
                          SoaIn<S> tau, const FdDerivativeViews<S>& out, Isa isa) {
  require_kernel_support(model, "forward_dynamics_derivatives");
  const std::ptrdiff_t B = q.batch;
  const int nq = model.nq(), nv = model.nv();
  check_view(q, nq, B, "q");
  check_view(v, nv, B, "v");
  check_view(tau, nv, B, "tau");
  check_view(out.qdd, nv, B, "qdd");
  check_view(out.dqdd_dq, nv * nv, B, "dqdd_dq");
  check_view(out.dqdd_dv, nv * nv, B, "dqdd_dv");
  check_view(out.dqdd_dtau, nv * nv, B, "dqdd_dtau");
  check_view(out.check, 2, B, "check");
  if (B == 0) return;
  ws.require(model, fd_derivatives_staged_rows(model), "batch_fd_derivatives");
  // β̇ by the AB kernel, with its accuracy margin in check row 0
  const SoaOut<S> margin{out.check.data, 1, B, out.check.stride};
  batch_aba(model, ws, q, v, tau, out.qdd, margin, isa);
  // ∂T/∂θ, ∂T/∂β and 𝔐 at (θ, β, β̇), written where the solves will put their results
  run_rnea_derivatives<S>(model, ws, q, v, out.qdd, nullptr, 0, out.dqdd_dq, out.dqdd_dv,
                          out.dqdd_dtau, isa);
  // in place: −𝔐⁻¹ ∂T/∂θ, −𝔐⁻¹ ∂T/∂β, 𝔐⁻¹, the smallest pivot in check row 1
  KernelCall<S> call{};
  call.in[0] = {out.dqdd_dtau.data, out.dqdd_dtau.stride, nv * nv};
  call.in[1] = {out.dqdd_dq.data, out.dqdd_dq.stride, nv * nv};
  call.in[2] = {out.dqdd_dv.data, out.dqdd_dv.stride, nv * nv};
  call.n_in = 3;
  call.out[0] = {out.dqdd_dq.data, out.dqdd_dq.stride, nv * nv};
  call.out[1] = {out.dqdd_dv.data, out.dqdd_dv.stride, nv * nv};
  call.out[2] = {out.dqdd_dtau.data, out.dqdd_dtau.stride, nv * nv};
  call.out[3] = {out.check.data + out.check.stride, out.check.stride, 1};
  call.n_out = 4;
  call.count = static_cast<std::size_t>(B);
  call.scratch = ws.scratch();
  call.scratch_bytes = ws.bytes();
  detail::kernels<KernelFamily::kFdDeriv, S>(isa).batch(model.kernel_model(), call);
}

#define SOADYN_INSTANTIATE(S)                                                                      \
  template int rnea_derivatives_staged_rows(const BatchModel<S>&);                                 \
  template bool rnea_derivatives_supported(const BatchModel<S>&);                                  \
  template void batch_rnea_derivatives(const BatchModel<S>&, BatchWorkspace<S>&, SoaIn<S>,         \
                                       SoaIn<S>, SoaIn<S>, SoaOut<S>, SoaOut<S>, SoaOut<S>,        \
                                       SoaOut<S>, Isa);                                            \
  template int fd_derivatives_staged_rows(const BatchModel<S>&);                                   \
  template void batch_fd_derivatives(const BatchModel<S>&, BatchWorkspace<S>&, SoaIn<S>, SoaIn<S>, \
                                     SoaIn<S>, const FdDerivativeViews<S>&, Isa);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn::simd
