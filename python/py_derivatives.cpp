// Model.fd_derivatives and Model.id_derivatives: the analytical derivatives of
// forward and inverse dynamics for a batch of states (parallel/batch_derivatives.hpp),
// as dicts of float64 C-ordered arrays, batch-first like fd / id.
#include "python/py_derivatives.hpp"

#include <pybind11/pybind11.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <vector>

#include "core/error.hpp"
#include "parallel/batch_derivatives.hpp"
#include "parallel/rollout_derivatives.hpp"
#include "python/py_model.hpp"

namespace soadyn::python {

namespace {

py::dict fd_derivatives(const PyModel& self, const Array& q, const Array& v, const Array& tau,
                        int threads) {
  const int nv = self.chain.nv();
  const auto bq = batch_of(q, self.chain.nq(), "q"), bv = batch_of(v, nv, "v"),
             bt = batch_of(tau, nv, "tau");
  const int B = int_batch(common_batch({bq, bv, bt}, "q, v and tau"), "q, v and tau");
  const ParallelOptions opt = threads_option(threads);
  Array qdd = make_out(B, bq.second, {nv});
  Array dq = make_out(B, bq.second, {nv, nv}), dv = make_out(B, bq.second, {nv, nv}),
        dtau = make_out(B, bq.second, {nv, nv});
  BatchReport report;
  {
    py::gil_scoped_release release;
    report = batch_fd_derivatives(
        self.prepared, B, q.data(), v.data(), tau.data(),
        {qdd.mutable_data(), dq.mutable_data(), dv.mutable_data(), dtau.mutable_data()}, opt);
  }
  report.throw_if_failed();  // soadyn.NumericalError: count, first states, kinds, joints
  py::dict d;
  d["dqdd_dq"] = dq;
  d["dqdd_dv"] = dv;
  d["dqdd_dtau"] = dtau;
  d["qdd"] = qdd;
  return d;
}

py::dict id_derivatives(const PyModel& self, const Array& q, const Array& v, const Array& qdd,
                        int threads) {
  const int nv = self.chain.nv();
  const auto bq = batch_of(q, self.chain.nq(), "q"), bv = batch_of(v, nv, "v"),
             ba = batch_of(qdd, nv, "qdd");
  const int B = int_batch(common_batch({bq, bv, ba}, "q, v and qdd"), "q, v and qdd");
  const ParallelOptions opt = threads_option(threads);
  Array tau = make_out(B, bq.second, {nv});
  Array dq = make_out(B, bq.second, {nv, nv}), dv = make_out(B, bq.second, {nv, nv}),
        dqdd = make_out(B, bq.second, {nv, nv});
  BatchReport report;
  {
    py::gil_scoped_release release;
    report = batch_id_derivatives(
        self.prepared, B, q.data(), v.data(), qdd.data(),
        {tau.mutable_data(), dq.mutable_data(), dv.mutable_data(), dqdd.mutable_data()}, opt);
  }
  report.throw_if_failed();  // soadyn.NumericalError: count, first states, kinds, joints
  py::dict d;
  d["dtau_dq"] = dq;
  d["dtau_dv"] = dv;
  d["dtau_dqdd"] = dqdd;
  d["tau"] = tau;
  return d;
}

}  // namespace

void check_rollout_derivatives(const RolloutOptions& options, const Controls& controls) {
  if (options.record_every != 1)
    throw InputError("derivatives=True needs record_every=1 (the state of every step), got " +
                     std::to_string(options.record_every));
  if (controls.law.feedback() || controls.callback)
    throw InputError(
        "derivatives=True needs open-loop controls (or none): the step's B = d(q', v')/d tau is "
        "taken at the applied torques, which pd and callback do not return");
}

void add_rollout_derivatives(py::dict& d, const Chain<double>& model, const double* q0,
                             const double* v0, const Controls& controls, const RolloutResult& r,
                             const RolloutOptions& options) {
  const int B = r.batch, T = options.steps, nq = model.nq(), nv = model.nv();
  const auto b_count = static_cast<std::size_t>(B), steps = static_cast<std::size_t>(T);
  const auto snq = static_cast<std::size_t>(nq), snv = static_cast<std::size_t>(nv);
  // x(t) at the start of each step: x(0) = (q0, v0), x(t) = record t − 1.
  std::vector<double> q(b_count * steps * snq), v(b_count * steps * snv),
      tau(b_count * steps * snv, 0.0);
  for (std::size_t b = 0; b < b_count; ++b)
    for (std::size_t t = 0; t < steps; ++t) {
      const double* qt = t == 0 ? q0 + b * snq : r.q.data() + (b * steps + t - 1) * snq;
      const double* vt = t == 0 ? v0 + b * snv : r.v.data() + (b * steps + t - 1) * snv;
      std::copy(qt, qt + nq, q.begin() + static_cast<std::ptrdiff_t>((b * steps + t) * snq));
      std::copy(vt, vt + nv, v.begin() + static_cast<std::ptrdiff_t>((b * steps + t) * snv));
    }
  if (controls.law.u_ff.given())  // (B, T, nv): the only layout rollout_py passes
    std::copy(controls.law.u_ff.data, controls.law.u_ff.data + tau.size(), tau.begin());
  // The applied torque is the one clipped to the effort limits; a clipped
  // coordinate does not respond to dτ (its column of B is zero below).
  std::vector<unsigned char> clipped(tau.size(), 0);
  if (controls.law.effort_limit)
    for (std::size_t i = 0; i < tau.size(); ++i) {
      const double e = model.effort_limit()[static_cast<Eigen::Index>(i % snv)];
      clipped[i] = std::abs(tau[i]) > e;
      tau[i] = std::clamp(tau[i], -e, e);
    }
  // A trajectory flagged at step k (1-based) was frozen before it: steps 0 … k − 2 are valid.
  std::vector<int> valid(b_count);
  for (std::size_t b = 0; b < b_count; ++b)
    valid[b] = r.failed_step[b] < 0 ? T : std::max(r.failed_step[b] - 1, 0);
  Array A({py::ssize_t(B), py::ssize_t(T), py::ssize_t(2 * nv), py::ssize_t(2 * nv)});
  Array Bm({py::ssize_t(B), py::ssize_t(T), py::ssize_t(2 * nv), py::ssize_t(nv)});
  BatchReport report;
  {
    py::gil_scoped_release release;
    report = rollout_derivatives(model, B, T, q.data(), v.data(), tau.data(), options.dt,
                                 options.integrator, valid.data(),
                                 {A.mutable_data(), Bm.mutable_data()}, options.parallel);
  }
  double* b_out = Bm.mutable_data();
  for (std::size_t i = 0; i < clipped.size(); ++i)  // i = (b·T + t)·nv + j
    if (clipped[i])
      for (std::size_t row = 0; row < 2 * snv; ++row)
        b_out[((i / snv) * 2 * snv + row) * snv + i % snv] = 0;
  py::array_t<std::uint8_t> failure({py::ssize_t(B), py::ssize_t(T)});
  std::fill(failure.mutable_data(), failure.mutable_data() + failure.size(), std::uint8_t{0});
  for (const FailedState& f : report.failed())
    failure.mutable_data()[f.index] = static_cast<std::uint8_t>(f.status.kind);
  d["A"] = A;
  d["B"] = Bm;
  d["derivatives_failure"] = failure;
}

void bind_derivatives(ModelClass& cls) {
  cls.def("fd_derivatives", &fd_derivatives, py::arg("q"), py::arg("v"), py::arg("tau"),
          py::arg("threads") = 1,
          "Forward dynamics and its analytical derivatives (docs/derivatives.md): a dict with "
          "'dqdd_dq', 'dqdd_dv' (configuration derivatives in the tangent space), 'dqdd_dtau' "
          "(the inverse mass matrix), each (B, nv, nv), and 'qdd' (B, nv); 1-D inputs give one "
          "state without the batch axis. Raises NumericalError if a state's dynamics fail.")
      .def("id_derivatives", &id_derivatives, py::arg("q"), py::arg("v"), py::arg("qdd"),
           py::arg("threads") = 1,
           "Inverse dynamics and its analytical derivatives: a dict with 'dtau_dq', 'dtau_dv', "
           "'dtau_dqdd' (the mass matrix), each (B, nv, nv), and 'tau' (B, nv).");
}

}  // namespace soadyn::python
