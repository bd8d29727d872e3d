// Dynamics of B independent states on batch-first (B, n) row-major arrays,
// spread over threads in blocks with one workspace per thread. These back
// the Python bindings and `soadyn fd|id --threads`. Results do not depend on
// the thread count or backend.
//
// An error in one state (non-finite input, singular D(k)) is reported as
// InputError / NumericalError naming the state: "state 17: q[3] is not finite".
#pragma once

#include "core/chain.hpp"
#include "core/forward_dynamics.hpp"
#include "parallel/for_each_block.hpp"

namespace soadyn {

// qdd (B × nv) from q (B × nq), v, tau (B × nv).
void batch_forward_dynamics(const Chain<double>& model, FdMethod method, int batch, const double* q,
                            const double* v, const double* tau, double* qdd, const ParallelOptions& options);
// tau (B × nv) from q (B × nq), v, qdd (B × nv).
void batch_inverse_dynamics(const Chain<double>& model, int batch, const double* q, const double* v,
                            const double* qdd, double* tau, const ParallelOptions& options);
// mass (B × nv × nv) from q (B × nq).
void batch_mass_matrix(const Chain<double>& model, int batch, const double* q, double* mass,
                       const ParallelOptions& options);

}  // namespace soadyn
