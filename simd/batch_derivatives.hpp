// Batched derivatives of inverse and forward dynamics on SIMD lanes: one
// model, B states, one state per lane:
//
//   batch_rnea_derivatives  T = ID(θ, β, β̇), ∂T/∂θ (tangent space), ∂T/∂β, ∂T/∂β̇ = 𝔐
//                           (simd/kernels/rnea_deriv_kernel.hpp)
//   batch_fd_derivatives    β̇ = FD(θ, β, T) by the AB kernel, the above at that β̇, then
//                           ∂β̇/∂θ = −𝔐⁻¹ ∂T/∂θ, ∂β̇/∂β = −𝔐⁻¹ ∂T/∂β, ∂β̇/∂T = 𝔐⁻¹ by a
//                           per-lane Cholesky factorisation (simd/kernels/fd_deriv_kernel.hpp)
//
// The recursions are core/inverse_dynamics_derivatives.hpp's (docs/derivatives.md)
// in the kernels' frames; results match it to rounding (tests/simd/rnea_deriv_test.cpp
// gives the measured bounds). S is double or float; isa defaults to active_isa().
//
// Layout: q (nq rows), v, qdd, tau (nv rows); dtau_dq, dtau_dv, mass (nv² rows,
// row r · nv + c holds ∂T(r)/∂x(c), 𝔐(r, c)); all with the same batch B. `mass`
// may be an empty view (data == nullptr, rows 0): 𝔐 is then not written.
// Inputs are not checked for finiteness (a NaN in one lane gives NaN in that
// state's outputs only); sizes are (InputError). Models with a universal joint
// (whose H*(k) varies with θ) are refused with InputError: use the reference
// core/inverse_dynamics_derivatives.hpp (parallel/batch_derivatives.hpp does).
// `ws` must be made with rnea_derivatives_staged_rows(model) staged rows.
// Allocates nothing. O(n) 6 × 6 work per link and O(n²) per pair of joints.
#pragma once

#include "simd/batch_dynamics.hpp"

namespace soadyn::simd {

// The staged rows a BatchWorkspace needs for batch_rnea_derivatives: the
// arguments' rows (nq + 3 nv + 3 nv²) and the kernel's derivative records.
template <typename S>
int rnea_derivatives_staged_rows(const BatchModel<S>& model);

// True when the kernel handles every joint of the model (no universal joint).
template <typename S>
bool rnea_derivatives_supported(const BatchModel<S>& model);

template <typename S>
void batch_rnea_derivatives(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q,
                            SoaIn<S> v, SoaIn<S> qdd, SoaOut<S> tau, SoaOut<S> dtau_dq,
                            SoaOut<S> dtau_dv, SoaOut<S> mass, Isa isa = active_isa());

// The outputs of batch_fd_derivatives, SoA views of the same batch: β̇ (nv
// rows), the three matrices (nv² rows each, row r · nv + c holds entry (r, c))
// and two check rows per lane: row 0 the AB kernel's accuracy margin
// (simd/batch_dynamics.hpp), row 1 the smallest relative Cholesky pivot
// min_j L(j, j)² / 𝔐(j, j), NaN when any of the three matrices' entries is
// not finite. A lane passed when both are > 0 and β̇ is finite; a flagged lane's
// outputs are not to be trusted (parallel/batch_derivatives.hpp redoes it on
// the checked reference, whose verdict stands).
template <typename S>
struct FdDerivativeViews {
  SoaOut<S> qdd, dqdd_dq, dqdd_dv, dqdd_dtau, check;
};

// The staged rows a BatchWorkspace needs for batch_fd_derivatives.
template <typename S>
int fd_derivatives_staged_rows(const BatchModel<S>& model);

// Never throws for a flagged lane (see FdDerivativeViews); InputError for
// sizes, a workspace made without fd_derivatives_staged_rows(model) rows, or
// a model with a universal joint.
template <typename S>
void batch_fd_derivatives(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
                          SoaIn<S> tau, const FdDerivativeViews<S>& out, Isa isa = active_isa());

}  // namespace soadyn::simd
