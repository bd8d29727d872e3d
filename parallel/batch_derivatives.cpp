#include "parallel/batch_derivatives.hpp"

#include <algorithm>
#include <limits>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "core/derivatives_workspace.hpp"
#include "core/error.hpp"
#include "core/finite.hpp"
#include "core/forward_dynamics_derivatives.hpp"
#include "core/inverse_dynamics_derivatives.hpp"
#include "core/kinematics.hpp"
#include "parallel/derivative_scratch.hpp"
#include "simd/batch_derivatives.hpp"

namespace soadyn {

namespace {

constexpr std::size_t kStatesPerBlock = 16;

template <typename S>
using ConstMap = Eigen::Map<const VecX<S>>;
template <typename S>
using RowMajorMap = Eigen::Map<Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>;

// Every state's q (finite, unit quaternions), v and the third vector (finite),
// before any work; the first bad state throws InputError naming it. All-finite
// arrays (the usual case) are accepted in one pass over each and, for a model
// with quaternions, a pass over the states' norms; otherwise the states are
// checked one by one to name the first bad one.
template <typename S>
void check_states(const Chain<S>& model, int batch, const S* q, const S* v, const S* u,
                  const char* u_name) {
  if (batch < 0) throw InputError("batch size must not be negative");
  const int nq = model.nq(), nv = model.nv();
  const auto B = static_cast<std::size_t>(batch);
  const bool finite = all_finite(q, B * static_cast<std::size_t>(nq)) &&
                      all_finite(v, B * static_cast<std::size_t>(nv)) &&
                      all_finite(u, B * static_cast<std::size_t>(nv));
  const bool quaternions =
      std::any_of(model.links().begin(), model.links().end(),
                  [](const Link<S>& l) { return l.joint.traits().has_quaternion(); });
  if (finite && !quaternions) return;
  for (int s = 0; s < batch; ++s) {
    try {
      if (!finite) {
        check_vector<S>(ConstMap<S>(q + static_cast<std::ptrdiff_t>(s) * nq, nq), nq, "q");
        check_vector<S>(ConstMap<S>(v + static_cast<std::ptrdiff_t>(s) * nv, nv), nv, "v");
        check_vector<S>(ConstMap<S>(u + static_cast<std::ptrdiff_t>(s) * nv, nv), nv, u_name);
      }
      check_unit_quaternions(model, q + static_cast<std::ptrdiff_t>(s) * nq);
    } catch (const InputError& e) {
      throw InputError("state " + std::to_string(s) + ": " + e.what());
    }
  }
}

// Runs state(workspace, s, report) for every state over blocks of states, each
// thread with its own workspace and report; the reports are merged in index order.
template <typename Scratch, typename S, typename State>
BatchReport for_each_state(const Chain<S>& model, int batch, const ParallelOptions& options,
                           State state) {
  const auto B = static_cast<std::size_t>(batch);
  std::vector<Scratch> scratch(static_cast<std::size_t>(options.threads), Scratch(model));
  std::vector<BatchReport> reports(static_cast<std::size_t>(options.threads), BatchReport(B));
  for_each_block((B + kStatesPerBlock - 1) / kStatesPerBlock, options,
                 [&](std::size_t block, int thread) {
                   const std::size_t end = std::min(B, (block + 1) * kStatesPerBlock);
                   for (std::size_t s = block * kStatesPerBlock; s < end; ++s)
                     state(scratch[static_cast<std::size_t>(thread)], s,
                           reports[static_cast<std::size_t>(thread)]);
                 });
  BatchReport report(B);
  for (BatchReport& r : reports) report.merge(std::move(r));
  return report;
}

// The scratch of one thread: the derivatives workspace and one state's outputs.
template <typename S, template <typename> class Out>
struct Scratch {
  explicit Scratch(const Chain<S>& model) : ws(model), out(model) {}
  DerivativesWorkspace<S> ws;
  Out<S> out;
};

template <typename S>
void store(const MatX<S>& m, S* to, std::size_t s, int nv) {
  RowMajorMap<S>(to + s * static_cast<std::size_t>(nv) * nv, nv, nv) = m;
}

template <typename S>
void store(const VecX<S>& x, S* to, std::size_t s, int nv) {
  Eigen::Map<VecX<S>>(to + s * static_cast<std::size_t>(nv), nv) = x;
}

// The reference for one state into row s of the outputs (NaN-filled on failure).
template <typename S>
StateStatus reference_fd(const Chain<S>& model, DerivativesWorkspace<S>& ws, FdDerivatives<S>& f,
                         const S* q, const S* v, const S* tau, const FdDerivativeOutputs<S>& out,
                         std::size_t s) {
  const int nq = model.nq(), nv = model.nv();
  const auto ps = static_cast<std::ptrdiff_t>(s);
  const StateStatus status = forward_dynamics_derivatives_checked(
      model, ws, ConstMap<S>(q + ps * nq, nq), ConstMap<S>(v + ps * nv, nv),
      ConstMap<S>(tau + ps * nv, nv), f);
  store(f.qdd, out.qdd, s, nv);
  store(f.dqdd_dq, out.dqdd_dq, s, nv);
  store(f.dqdd_dv, out.dqdd_dv, s, nv);
  store(f.dqdd_dtau, out.dqdd_dtau, s, nv);
  return status;
}

// flags[k] stays 0 where every row of lane k of x is finite (x − x is 0 for a
// finite x, NaN for ±∞ and NaN), else becomes NaN or nonzero; branch-free over
// the lanes so that it vectorises.
template <typename S>
void flag_non_finite(simd::SoaConstView<S> x, std::ptrdiff_t count, S* flags) {
  for (std::ptrdiff_t r = 0; r < x.rows; ++r) {
    const S* row = x.row(r);
    for (std::ptrdiff_t k = 0; k < count; ++k) flags[k] += row[k] - row[k];
  }
}

// The kernels' constants: BatchModel is derived from the double chain.
template <typename S>
simd::BatchModel<S> batch_model(const Chain<S>& model) {
  if constexpr (std::is_same_v<S, double>)
    return simd::BatchModel<S>(model);
  else
    return simd::BatchModel<S>(model.template cast<double>());
}

// Runs tile(scratch, first, count, report) over tiles of
// derivative_tile_states(nv) states, each thread with the scratch it leases
// from `pool` when it runs its first tile and its own report; the reports
// merged in index order. The leases go back to the pool when the call ends.
template <typename S, typename Tile>
BatchReport for_each_tile(const Chain<S>& model, const simd::BatchModel<S>& kernels,
                          DerivativeScratchPool<S>& pool, int batch, const ParallelOptions& options,
                          Tile tile) {
  const auto B = static_cast<std::size_t>(batch);
  const auto threads = static_cast<std::size_t>(options.threads);
  std::vector<std::optional<typename DerivativeScratchPool<S>::Lease>> scratch(threads);
  std::vector<BatchReport> reports(threads, BatchReport(B));
  const std::size_t T = derivative_tile_states(model.nv());
  for_each_block((B + T - 1) / T, options, [&](std::size_t block, int thread) {
    const std::size_t first = block * T;
    const auto t = static_cast<std::size_t>(thread);
    if (!scratch[t]) scratch[t].emplace(lease_scratch(pool, model, kernels));
    tile(**scratch[t], first, std::min(T, B - first), reports[t]);
  });
  BatchReport report(B);
  for (BatchReport& r : reports) report.merge(std::move(r));
  return report;
}

// Whether the SIMD kernels handle every joint (simd::rnea_derivatives_supported:
// all but the universal joint).
template <typename S>
bool kernels_handle(const Chain<S>& model) {
  for (const Link<S>& l : model.links())
    if (l.joint.type == JointType::kUniversal) return false;
  return true;
}

}  // namespace

namespace {

// Every state on the reference, state by state (models the kernels do not handle).
template <typename S>
BatchReport reference_fd_derivatives(const Chain<S>& model, int batch, const S* q, const S* v,
                                     const S* tau, const FdDerivativeOutputs<S>& out,
                                     const ParallelOptions& options) {
  using ThreadScratch = Scratch<S, FdDerivatives>;
  return for_each_state<ThreadScratch>(
      model, batch, options, [&](ThreadScratch& t, std::size_t s, BatchReport& report) {
        report.add(s, reference_fd(model, t.ws, t.out, q, v, tau, out, s));
      });
}

// The ∇FD kernels over tiles: pack, simd::batch_fd_derivatives, unpack; the
// flagged lanes redone on the checked reference.
template <typename S>
BatchReport simd_fd_derivatives(const Chain<S>& model, const simd::BatchModel<S>& bm,
                                DerivativeScratchPool<S>& pool, int batch, const S* q, const S* v,
                                const S* tau, const FdDerivativeOutputs<S>& out,
                                const ParallelOptions& options) {
  using F = DerivativeScratch<S>;
  const int nq = model.nq(), nv = model.nv(), nv2 = nv * nv;
  return for_each_tile<S>(
      model, bm, pool, batch, options,
      [&](DerivativeScratch<S>& t, std::size_t first, std::size_t count, BatchReport& report) {
        const auto n = static_cast<std::ptrdiff_t>(count);
        const auto f = static_cast<std::ptrdiff_t>(first);
        simd::pack(q + f * nq, t.view(F::kQ, n));
        simd::pack(v + f * nv, t.view(F::kV, n));
        simd::pack(tau + f * nv, t.view(F::kIn, n));
        const simd::SoaView<S> qdd = t.view(F::kOut, n), check = t.view(F::kCheck, n);
        simd::batch_fd_derivatives(
            bm, t.ws(), t.view(F::kQ, n), t.view(F::kV, n), t.view(F::kIn, n),
            {qdd, t.view(F::kD1, n), t.view(F::kD2, n), t.view(F::kD3, n), check});
        simd::unpack<S>(qdd, out.qdd + f * nv);
        simd::unpack<S>(t.view(F::kD1, n), out.dqdd_dq + f * nv2);
        simd::unpack<S>(t.view(F::kD2, n), out.dqdd_dv + f * nv2);
        simd::unpack<S>(t.view(F::kD3, n), out.dqdd_dtau + f * nv2);
        // flags[k] == 0: lane k has both margins > 0 (the pivot row is NaN
        // for non-finite matrices) and a finite β̇
        S* flags = t.lane_flags();
        for (std::ptrdiff_t k = 0; k < n; ++k)
          flags[k] = check(0, k) > S(0) && check(1, k) > S(0) ? S(0) : S(1);
        flag_non_finite<S>(qdd, n, flags);
        for (std::size_t k = 0; k < count; ++k) {
          if (flags[k] == S(0)) continue;
          // the checked reference decides (and NaN-fills a failed state)
          const std::size_t s = first + k;
          typename DerivativeScratch<S>::Reference& r = t.reference(model);
          report.add(s, reference_fd(model, r.ws, r.out, q, v, tau, out, s));
        }
      });
}

// A state whose ∇ID outputs are not finite, NaN-filled and reported.
template <typename S>
void id_not_finite(std::size_t s, int nv, const IdDerivativeOutputs<S>& out, BatchReport& report) {
  // Valid input whose forces overflow: no joint to blame.
  report.add(s, StateStatus{Failure::kNonFinite, -1,
                            "the inverse dynamics or its derivatives are not finite"});
  const S nan = std::numeric_limits<S>::quiet_NaN();
  const auto nv2 = static_cast<std::size_t>(nv) * static_cast<std::size_t>(nv);
  std::fill_n(out.tau + s * static_cast<std::size_t>(nv), nv, nan);
  std::fill_n(out.dtau_dq + s * nv2, nv2, nan);
  std::fill_n(out.dtau_dv + s * nv2, nv2, nan);
  std::fill_n(out.dtau_dqdd + s * nv2, nv2, nan);
}

// Whether every ∇ID output of state s is finite.
template <typename S>
bool id_finite(std::size_t s, int nv, const IdDerivativeOutputs<S>& out) {
  const auto n = static_cast<std::size_t>(nv), nv2 = n * n;
  return all_finite(out.tau + s * n, n) && all_finite(out.dtau_dq + s * nv2, nv2) &&
         all_finite(out.dtau_dv + s * nv2, nv2) && all_finite(out.dtau_dqdd + s * nv2, nv2);
}

template <typename S>
BatchReport reference_id_derivatives(const Chain<S>& model, int batch, const S* q, const S* v,
                                     const S* qdd, const IdDerivativeOutputs<S>& out,
                                     const ParallelOptions& options) {
  const int nq = model.nq(), nv = model.nv();
  using ThreadScratch = Scratch<S, IdDerivatives>;
  return for_each_state<ThreadScratch>(
      model, batch, options, [&](ThreadScratch& t, std::size_t s, BatchReport& report) {
        const auto ps = static_cast<std::ptrdiff_t>(s);
        inverse_dynamics_derivatives(model, t.ws, ConstMap<S>(q + ps * nq, nq),
                                     ConstMap<S>(v + ps * nv, nv), ConstMap<S>(qdd + ps * nv, nv),
                                     t.out);
        store(t.out.tau, out.tau, s, nv);
        store(t.out.dtau_dq, out.dtau_dq, s, nv);
        store(t.out.dtau_dv, out.dtau_dv, s, nv);
        store(t.out.dtau_dqdd, out.dtau_dqdd, s, nv);
        if (!id_finite(s, nv, out)) id_not_finite(s, nv, out, report);
      });
}

// The ∇ID kernel over tiles: pack, simd::batch_rnea_derivatives, unpack.
template <typename S>
BatchReport simd_id_derivatives(const Chain<S>& model, const simd::BatchModel<S>& bm,
                                DerivativeScratchPool<S>& pool, int batch, const S* q, const S* v,
                                const S* qdd, const IdDerivativeOutputs<S>& out,
                                const ParallelOptions& options) {
  using F = DerivativeScratch<S>;
  const int nq = model.nq(), nv = model.nv(), nv2 = nv * nv;
  return for_each_tile<S>(
      model, bm, pool, batch, options,
      [&](DerivativeScratch<S>& t, std::size_t first, std::size_t count, BatchReport& report) {
        const auto n = static_cast<std::ptrdiff_t>(count);
        const auto f = static_cast<std::ptrdiff_t>(first);
        simd::pack(q + f * nq, t.view(F::kQ, n));
        simd::pack(v + f * nv, t.view(F::kV, n));
        simd::pack(qdd + f * nv, t.view(F::kIn, n));
        simd::batch_rnea_derivatives(bm, t.ws(), t.view(F::kQ, n), t.view(F::kV, n),
                                     t.view(F::kIn, n), t.view(F::kOut, n), t.view(F::kD1, n),
                                     t.view(F::kD2, n), t.view(F::kD3, n));
        simd::unpack<S>(t.view(F::kOut, n), out.tau + f * nv);
        simd::unpack<S>(t.view(F::kD1, n), out.dtau_dq + f * nv2);
        simd::unpack<S>(t.view(F::kD2, n), out.dtau_dv + f * nv2);
        simd::unpack<S>(t.view(F::kD3, n), out.dtau_dqdd + f * nv2);
        for (std::size_t s = first; s < first + count; ++s)
          if (!id_finite(s, nv, out)) id_not_finite(s, nv, out, report);
      });
}

}  // namespace

template <typename S>
BatchReport batch_fd_derivatives(const PreparedModel& prepared, int batch, const S* q, const S* v,
                                 const S* tau, const FdDerivativeOutputs<S>& out,
                                 const ParallelOptions& options) {
  const Chain<S>& model = *prepared.chain_in<S>();
  check_states(model, batch, q, v, tau, "tau");
  if (!kernels_handle(model))
    return reference_fd_derivatives(model, batch, q, v, tau, out, options);
  return simd_fd_derivatives(model, prepared.kernels<S>(), prepared.derivative_scratch<S>(), batch,
                             q, v, tau, out, options);
}

template <typename S>
BatchReport batch_fd_derivatives(const Chain<S>& model, int batch, const S* q, const S* v,
                                 const S* tau, const FdDerivativeOutputs<S>& out,
                                 const ParallelOptions& options) {
  check_states(model, batch, q, v, tau, "tau");
  if (!kernels_handle(model))
    return reference_fd_derivatives(model, batch, q, v, tau, out, options);
  DerivativeScratchPool<S> pool;  // this call's scratch
  return simd_fd_derivatives(model, batch_model(model), pool, batch, q, v, tau, out, options);
}

template <typename S>
BatchReport batch_id_derivatives(const PreparedModel& prepared, int batch, const S* q, const S* v,
                                 const S* qdd, const IdDerivativeOutputs<S>& out,
                                 const ParallelOptions& options) {
  const Chain<S>& model = *prepared.chain_in<S>();
  check_states(model, batch, q, v, qdd, "qdd");
  if (!kernels_handle(model))
    return reference_id_derivatives(model, batch, q, v, qdd, out, options);
  return simd_id_derivatives(model, prepared.kernels<S>(), prepared.derivative_scratch<S>(), batch,
                             q, v, qdd, out, options);
}

template <typename S>
BatchReport batch_id_derivatives(const Chain<S>& model, int batch, const S* q, const S* v,
                                 const S* qdd, const IdDerivativeOutputs<S>& out,
                                 const ParallelOptions& options) {
  check_states(model, batch, q, v, qdd, "qdd");
  if (!kernels_handle(model))
    return reference_id_derivatives(model, batch, q, v, qdd, out, options);
  DerivativeScratchPool<S> pool;  // this call's scratch
  return simd_id_derivatives(model, batch_model(model), pool, batch, q, v, qdd, out, options);
}

#define SOADYN_INSTANTIATE(S)                                                                      \
  template BatchReport batch_fd_derivatives<S>(const PreparedModel&, int, const S*, const S*,      \
                                               const S*, const FdDerivativeOutputs<S>&,            \
                                               const ParallelOptions&);                            \
  template BatchReport batch_id_derivatives<S>(const PreparedModel&, int, const S*, const S*,      \
                                               const S*, const IdDerivativeOutputs<S>&,            \
                                               const ParallelOptions&);                            \
  template BatchReport batch_fd_derivatives<S>(const Chain<S>&, int, const S*, const S*, const S*, \
                                               const FdDerivativeOutputs<S>&,                      \
                                               const ParallelOptions&);                            \
  template BatchReport batch_id_derivatives<S>(const Chain<S>&, int, const S*, const S*, const S*, \
                                               const IdDerivativeOutputs<S>&,                      \
                                               const ParallelOptions&);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
