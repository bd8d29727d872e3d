// The inverse of the mass matrix (Lemmas 5, 6) without inverting 𝔐:
//   [I + HφK]⁻¹ = [I − HψK],      𝔐⁻¹ = [I − HψK]* D⁻¹ [I − HψK],
// with ψ(k+1, k) = φ(k+1, k) τ̄(k), τ̄(k) = I − G(k) H(k) (Eq. 42, 54), and
// D, G, K from the Riccati recursion of Eq. 45 (core/innovations.hpp).
//
// 𝔐⁻¹ in O(𝔑²). Multiplying out the two 𝔑 × 𝔑 factors would cost O(𝔑³);
// instead expand Lemma 6 as
//   𝔐⁻¹ = D⁻¹ − D⁻¹ HψK − (HψK)* D⁻¹ + K* Ω K,   Ω = ψ* H* D⁻¹ H ψ.
// Ω's blocks are Ω(i, j) = ϒ(i) ψ(i, j) for i ≥ j, with ϒ(k) = Ω(k, k) from the
// base-to-tip recursion (paper: k = n … 1, ϒ(n+1) = 0)
//   ϒ⁺(k) = φ*(k+1, k) ϒ(k+1) φ(k+1, k),   ϒ(k) = τ̄*(k) ϒ⁺(k) τ̄(k) + H*(k) D⁻¹(k) H(k),
// which gives, block by block (i inboard of j in the paper's numbering, i > j):
//   𝔐⁻¹(k, k) = D⁻¹(k) + G*(k) ϒ⁺(k) G(k)
//   𝔐⁻¹(i, j) = Z(i) ψ(i, j+1) K(j+1, j),   Z(i) = −D⁻¹(i) H(i) + G*(i) ϒ⁺(i) τ̄(i),
// and ψ(i, j+1) K(j+1, j) is the same column propagation that forms [I − HψK]
// (whose (i, j) block is −H(i) ψ(i, j+1) K(j+1, j)). 𝔐⁻¹(j, i) = 𝔐⁻¹(i, j)*.
//
// Index map: storage i = paper k = n − i; [I − HψK] is, like [I + HφK], upper
// block triangular in storage order. Joint armature is included through D(k).
#pragma once

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

// The 𝔑 × 𝔑 factor [I − HψK] of Lemma 5, column by column: X = G(b); towards
// the base X ← φ(a, a+1) X, block (a, b) = −H(a) X, then X ← τ̄(a) X (so the
// next step applies ψ(a−1, a) = φ(a−1, a) τ̄(a)). O(𝔑²); needs
// articulated_body_inertias (core/innovations.hpp).
template <typename S>
void inverse_innovations_factor(const Chain<S>& model, const Workspace<S>& ws,
                                MatOut<S> factor_inverse);

// 𝔐⁻¹ (Lemma 6) in O(𝔑²) as above; writes ws.Z_minv. Throws InputError on
// wrong sizes, NumericalError naming the joint if a D(k) is not positive
// definite. q: nq; minv: nv × nv (output, pre-sized), exactly symmetric (the
// off-diagonal blocks mirrored, the diagonal blocks symmetrised).
template <typename S>
void mass_matrix_inverse(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                         MatOut<S> minv);

// Forward dynamics β̇ = 𝔐⁻¹ (T − 𝔆): 𝔐⁻¹ into ws.mass_matrix_inverse, 𝔆 (with
// gravity) by Newton–Euler. O(𝔑²); allocates nothing.
template <typename S>
void minv_fd(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
             const VecIn<S>& tau, VecOut<S> qdd);

}  // namespace soadyn
