#include "simd/batch_dynamics.hpp"

#include <new>
#include <string>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "simd/isa_entries.hpp"

namespace soadyn::simd {

namespace {

// The default staged rows of a partial block: ABA's q, v, τ, β̇ and check,
// RNEA's q, v, β̇, T.
template <typename S>
int default_staged_rows(const BatchModel<S>& model) {
  return model.nq() + 3 * model.nv() + 1;
}

template <typename S>
KernelArg<const S> arg(const S* data, std::ptrdiff_t stride, int rows) {
  return {data, stride, rows};
}

// The call of one kernel with inputs `in` and outputs `out`; InputError
// unless the workspace was made for this model and holds the staged rows.
template <typename S>
KernelCall<S> make_call(const BatchModel<S>& model, BatchWorkspace<S>& ws,
                        std::initializer_list<KernelArg<const S>> in,
                        std::initializer_list<KernelArg<S>> out, std::size_t count) {
  KernelCall<S> call{};
  int rows = 0;
  for (const KernelArg<const S>& a : in) {
    call.in[call.n_in++] = a;
    rows += a.rows;
  }
  for (const KernelArg<S>& a : out) {
    call.out[call.n_out++] = a;
    rows += a.rows;
  }
  ws.require(model, rows, "this call");
  call.count = count;
  call.scratch = ws.scratch();
  call.scratch_bytes = ws.bytes();
  return call;
}

template <typename S>
void throw_if_flagged(const BatchModel<S>& model, int link) {
  if (link < 0) return;
  throw NumericalError(
      "joint '" + model.joint_name(link) + "' (link '" + model.link_name(link) +
      "'): joint inertia D(k) = H P H* is not positive, or too small against the composite "
      "inertia to be trusted, in some state of the batch (the kernels' accuracy check); the "
      "checked reference decides such states (parallel/batch_eval.hpp)");
}

template <typename S>
int run_aba(KernelFn<S> kernel, const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q,
            SoaIn<S> v, SoaIn<S> tau, SoaOut<S> qdd, SoaOut<S> check) {
  const KernelCall<S> call = make_call<S>(
      model, ws,
      {arg(q.data, q.stride, model.nq()), arg(v.data, v.stride, model.nv()),
       arg(tau.data, tau.stride, model.nv())},
      {{qdd.data, qdd.stride, model.nv()}, {check.data, check.stride, check.data ? 1 : 0}},
      static_cast<std::size_t>(q.batch));
  return kernel(model.kernel_model(), call);
}

// The sizes of a one-state call: q (nq), v, u and out (nv each).
template <typename S>
void check_state_sizes(const BatchModel<S>& model, const VecIn<S>& q, const VecIn<S>& v,
                       const VecIn<S>& u, Eigen::Index out, const char* u_name,
                       const char* out_name) {
  check_size(q.size(), model.nq(), "q");
  check_size(v.size(), model.nv(), "v");
  check_size(u.size(), model.nv(), u_name);
  check_size(out, model.nv(), out_name);
}

template <typename S>
void check_aba_views(const BatchModel<S>& model, SoaIn<S> q, SoaIn<S> v, SoaIn<S> tau,
                     SoaOut<S> qdd) {
  const std::ptrdiff_t B = q.batch;
  check_view(q, model.nq(), B, "q");
  check_view(v, model.nv(), B, "v");
  check_view(tau, model.nv(), B, "tau");
  check_view(qdd, model.nv(), B, "qdd");
}

}  // namespace

template <typename S>
void BatchWorkspace<S>::AlignedDelete::operator()(std::byte* p) const {
  ::operator delete[](p, std::align_val_t{64});
}

template <typename S>
BatchWorkspace<S>::BatchWorkspace(const BatchModel<S>& model, int staged_rows)
    : bytes_(model.record_bytes() +
             kStagedRowBytes * static_cast<std::size_t>(
                                   staged_rows >= 0 ? staged_rows : default_staged_rows(model))),
      data_(static_cast<std::byte*>(::operator new[](bytes_, std::align_val_t{64}))) {}

template <typename S>
void BatchWorkspace<S>::require(const BatchModel<S>& model, int staged_rows,
                                const char* call) const {
  const std::size_t need =
      model.record_bytes() + kStagedRowBytes * static_cast<std::size_t>(staged_rows);
  if (bytes_ < need)
    throw InputError("BatchWorkspace holds " + std::to_string(bytes_) + " bytes, " + call +
                     " needs " + std::to_string(need) +
                     " (made for another model, or with too few staged rows)");
}

template <typename S>
void batch_aba(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
               SoaIn<S> tau, SoaOut<S> qdd, Isa isa) {
  check_aba_views(model, q, v, tau, qdd);
  if (q.batch == 0) return;
  throw_if_flagged(model, run_aba(detail::kernels<KernelFamily::kAba, S>(isa).batch, model, ws, q,
                                  v, tau, qdd, SoaView<S>{}));
}

template <typename S>
void batch_aba(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
               SoaIn<S> tau, SoaOut<S> qdd, SoaOut<S> check, Isa isa) {
  check_aba_views(model, q, v, tau, qdd);
  check_view(check, 1, q.batch, "check");
  if (q.batch == 0) return;
  run_aba(detail::kernels<KernelFamily::kAba, S>(isa).batch, model, ws, q, v, tau, qdd, check);
}

template <typename S>
void batch_rnea(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
                SoaIn<S> qdd, SoaOut<S> tau, Isa isa) {
  const std::ptrdiff_t B = q.batch;
  check_view(q, model.nq(), B, "q");
  check_view(v, model.nv(), B, "v");
  check_view(qdd, model.nv(), B, "qdd");
  check_view(tau, model.nv(), B, "tau");
  if (B == 0) return;
  const KernelCall<S> call =
      make_call<S>(model, ws,
                   {arg(q.data, q.stride, model.nq()), arg(v.data, v.stride, model.nv()),
                    arg(qdd.data, qdd.stride, model.nv())},
                   {{tau.data, tau.stride, model.nv()}}, static_cast<std::size_t>(B));
  detail::kernels<KernelFamily::kRnea, S>(isa).batch(model.kernel_model(), call);
}

template <typename S>
void batch_gravity(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaOut<S> g,
                   Isa isa) {
  const std::ptrdiff_t B = q.batch;
  check_view(q, model.nq(), B, "q");
  check_view(g, model.nv(), B, "g");
  if (B == 0) return;
  const KernelCall<S> call =
      make_call<S>(model, ws, {arg(q.data, q.stride, model.nq())}, {{g.data, g.stride, model.nv()}},
                   static_cast<std::size_t>(B));
  detail::kernels<KernelFamily::kGravity, S>(isa).batch(model.kernel_model(), call);
}

template <typename S>
void batch_crba(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaOut<S> mass,
                Isa isa) {
  const std::ptrdiff_t B = q.batch;
  check_view(q, model.nq(), B, "q");
  check_view(mass, model.nv() * model.nv(), B, "mass");
  if (B == 0) return;
  const KernelCall<S> call = make_call<S>(model, ws, {arg(q.data, q.stride, model.nq())},
                                          {{mass.data, mass.stride, model.nv() * model.nv()}},
                                          static_cast<std::size_t>(B));
  detail::kernels<KernelFamily::kCrba, S>(isa).batch(model.kernel_model(), call);
}

template <typename S>
void aba(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
         const VecIn<S>& tau, VecOut<S> qdd, S& check, Isa isa) {
  check_state_sizes(model, q, v, tau, qdd.size(), "tau", "qdd");
  run_aba(detail::kernels<KernelFamily::kAba, S>(isa).single, model, ws,
          SoaConstView<S>{q.data(), model.nq(), 1, 1}, SoaConstView<S>{v.data(), model.nv(), 1, 1},
          SoaConstView<S>{tau.data(), model.nv(), 1, 1}, SoaView<S>{qdd.data(), model.nv(), 1, 1},
          SoaView<S>{&check, 1, 1, 1});
}

template <typename S>
void aba(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
         const VecIn<S>& tau, VecOut<S> qdd, Isa isa) {
  check_state_sizes(model, q, v, tau, qdd.size(), "tau", "qdd");
  throw_if_flagged(model, run_aba(detail::kernels<KernelFamily::kAba, S>(isa).single, model, ws,
                                  SoaConstView<S>{q.data(), model.nq(), 1, 1},
                                  SoaConstView<S>{v.data(), model.nv(), 1, 1},
                                  SoaConstView<S>{tau.data(), model.nv(), 1, 1},
                                  SoaView<S>{qdd.data(), model.nv(), 1, 1}, SoaView<S>{}));
}

template <typename S>
void rnea(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
          const VecIn<S>& qdd, VecOut<S> tau, Isa isa) {
  check_state_sizes(model, q, v, qdd, tau.size(), "qdd", "tau");
  const KernelCall<S> call = make_call<S>(
      model, ws,
      {arg(q.data(), 1, model.nq()), arg(v.data(), 1, model.nv()), arg(qdd.data(), 1, model.nv())},
      {{tau.data(), 1, model.nv()}}, 1);
  detail::kernels<KernelFamily::kRnea, S>(isa).single(model.kernel_model(), call);
}

template <typename S>
void gravity(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, VecOut<S> g,
             Isa isa) {
  check_size(q.size(), model.nq(), "q");
  check_size(g.size(), model.nv(), "g");
  const KernelCall<S> call =
      make_call<S>(model, ws, {arg(q.data(), 1, model.nq())}, {{g.data(), 1, model.nv()}}, 1);
  detail::kernels<KernelFamily::kGravity, S>(isa).single(model.kernel_model(), call);
}

template <typename S>
void crba(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, MatOut<S> mass,
          Isa isa) {
  check_size(q.size(), model.nq(), "q");
  if (mass.rows() != model.nv() || mass.cols() != model.nv())
    throw InputError("mass must be " + std::to_string(model.nv()) + " x " +
                     std::to_string(model.nv()) + ", got " + std::to_string(mass.rows()) + " x " +
                     std::to_string(mass.cols()));
  if (mass.outerStride() != model.nv())
    throw InputError("mass must be a contiguous matrix (outer stride " +
                     std::to_string(mass.outerStride()) + ", expected " +
                     std::to_string(model.nv()) + ")");
  // 𝔐 is symmetric: the kernel's row-major rows fill Eigen's column-major matrix alike
  const KernelCall<S> call = make_call<S>(model, ws, {arg(q.data(), 1, model.nq())},
                                          {{mass.data(), 1, model.nv() * model.nv()}}, 1);
  detail::kernels<KernelFamily::kCrba, S>(isa).single(model.kernel_model(), call);
}

#define SOADYN_INSTANTIATE(S)                                                                      \
  template class BatchWorkspace<S>;                                                                \
  template void batch_aba(const BatchModel<S>&, BatchWorkspace<S>&, SoaIn<S>, SoaIn<S>, SoaIn<S>,  \
                          SoaOut<S>, Isa);                                                         \
  template void batch_aba(const BatchModel<S>&, BatchWorkspace<S>&, SoaIn<S>, SoaIn<S>, SoaIn<S>,  \
                          SoaOut<S>, SoaOut<S>, Isa);                                              \
  template void batch_rnea(const BatchModel<S>&, BatchWorkspace<S>&, SoaIn<S>, SoaIn<S>, SoaIn<S>, \
                           SoaOut<S>, Isa);                                                        \
  template void aba(const BatchModel<S>&, BatchWorkspace<S>&, const VecIn<S>&, const VecIn<S>&,    \
                    const VecIn<S>&, VecOut<S>, Isa);                                              \
  template void aba(const BatchModel<S>&, BatchWorkspace<S>&, const VecIn<S>&, const VecIn<S>&,    \
                    const VecIn<S>&, VecOut<S>, S&, Isa);                                          \
  template void rnea(const BatchModel<S>&, BatchWorkspace<S>&, const VecIn<S>&, const VecIn<S>&,   \
                     const VecIn<S>&, VecOut<S>, Isa);                                             \
  template void batch_gravity(const BatchModel<S>&, BatchWorkspace<S>&, SoaIn<S>, SoaOut<S>, Isa); \
  template void gravity(const BatchModel<S>&, BatchWorkspace<S>&, const VecIn<S>&, VecOut<S>,      \
                        Isa);                                                                      \
  template void batch_crba(const BatchModel<S>&, BatchWorkspace<S>&, SoaIn<S>, SoaOut<S>, Isa);    \
  template void crba(const BatchModel<S>&, BatchWorkspace<S>&, const VecIn<S>&, MatOut<S>, Isa);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn::simd
