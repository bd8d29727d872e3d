// Dynamics derivatives of B independent states on batch-first row-major
// arrays, spread over threads in tiles of up to 64 states (fewer for large nv)
// with one SIMD workspace per thread. These back the Python
// Model.fd_derivatives / Model.id_derivatives, `soadyn fd --derivatives` and
// `soadyn bench derivatives`. Each tile runs the batched SIMD kernels of
// simd/batch_derivatives.hpp on the active ISA (one state per lane): ∇FD is
// the AB kernel, the ∇ID kernel and per-lane Cholesky solves; every lane the
// kernels' checks flag (the AB accuracy check, a non-positive Cholesky pivot)
// or whose results are not finite is redone on the checked scalar reference
// (core/forward_dynamics_derivatives.hpp), whose verdict stands — so the
// derivatives refuse exactly the states the reference refuses. Models with a
// universal joint, which the kernels do not handle, run the reference state
// by state (core/inverse_dynamics_derivatives.hpp).
//
// Layouts: q (B, nq); v, tau, qdd (B, nv); each matrix (B, nv, nv), row-major
// (entry (s, r, c) at s·nv² + r·nv + c); configuration derivatives in the
// tangent space (nv columns, docs/derivatives.md).
//
// Errors (docs/robustness.md): every input is checked before any state is
// computed, and the first bad state throws InputError naming it ("state 3:
// q[5] is not a finite number", non-unit quaternions likewise). A state whose
// dynamics fail — a joint inertia D(k) that is singular or too small to trust
// (kTinyJointInertia), a non-finite result (kNonFinite) — has every output
// NaN and is listed in the returned BatchReport; the other states are
// computed. Results, the report included, are bitwise the same for every
// thread count and backend (a lane's result does not depend on its tile).
//
// Two forms: on a PreparedModel (what Python, the CLI and the benchmarks
// use) the kernels' table is the model's and each thread's scratch is leased
// from the model's pool (parallel/derivative_scratch.hpp), so a call
// allocates only one lease slot and one report per thread once the pool
// holds a scratch per thread, and calls on one model may run concurrently;
// on a Chain every call derives the table and allocates fresh scratch.
// Both give the same bits.
#pragma once

#include "core/chain.hpp"
#include "core/status.hpp"
#include "parallel/for_each_block.hpp"
#include "parallel/prepared_model.hpp"

namespace soadyn {

// Outputs of batch_fd_derivatives, all required.
template <typename S>
struct FdDerivativeOutputs {
  S* qdd;        // (B, nv)
  S* dqdd_dq;    // (B, nv, nv)
  S* dqdd_dv;    // (B, nv, nv)
  S* dqdd_dtau;  // (B, nv, nv)
};
using FdDerivativeArrays = FdDerivativeOutputs<double>;

// Outputs of batch_id_derivatives, all required.
template <typename S>
struct IdDerivativeOutputs {
  S* tau;        // (B, nv)
  S* dtau_dq;    // (B, nv, nv)
  S* dtau_dv;    // (B, nv, nv)
  S* dtau_dqdd;  // (B, nv, nv): the mass matrix
};
using IdDerivativeArrays = IdDerivativeOutputs<double>;

// S = double or float (the CLI's --precision f32): the model's
// chain_in<S>() and kernels<S>().
template <typename S>
BatchReport batch_fd_derivatives(const PreparedModel& model, int batch, const S* q, const S* v,
                                 const S* tau, const FdDerivativeOutputs<S>& out,
                                 const ParallelOptions& options);

template <typename S>
BatchReport batch_id_derivatives(const PreparedModel& model, int batch, const S* q, const S* v,
                                 const S* qdd, const IdDerivativeOutputs<S>& out,
                                 const ParallelOptions& options);

// The same on a bare chain in precision S (for float, e.g. a cast of the
// double chain): set-up on every call.
template <typename S>
BatchReport batch_fd_derivatives(const Chain<S>& model, int batch, const S* q, const S* v,
                                 const S* tau, const FdDerivativeOutputs<S>& out,
                                 const ParallelOptions& options);

template <typename S>
BatchReport batch_id_derivatives(const Chain<S>& model, int batch, const S* q, const S* v,
                                 const S* qdd, const IdDerivativeOutputs<S>& out,
                                 const ParallelOptions& options);

}  // namespace soadyn
