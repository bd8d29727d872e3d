// The innovations factorization of the mass matrix (Lemma 4, Eq. 45, 54) and
// the O(𝔑²) forward dynamics by triangular solves (Sec. IV):
//   𝔐 = [I + HφK] D [I + HφK]*,
// with D = H P H* block diagonal and K(k+1, k) = φ(k+1, k) G(k) on the first
// sub-diagonal, from the articulated-body Riccati recursion of Eq. 45.
//
// Index map: storage i = paper k = n − i (base → tip). The factor is lower
// block triangular in the paper's tip-to-base numbering, so in storage order
// (rows and columns base → tip) it is UPPER block triangular:
//   [I + HφK](a, b) = H(a) φ(a, b) G(b)  for a inboard of b (storage a < b),
//                     I on the diagonal blocks, 0 below.
// Its diagonal blocks are identities, so it is unit upper triangular entry by
// entry. Joint armature enters D(k) = H P H* + armature, which keeps the
// factorization exact for 𝔐 with armature on its diagonal (the proof of
// Lemma 4 goes through with D − armature in place of H P H*).
#pragma once

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

// tip-to-base (paper: k = 1 … n), Eq. 45:
//   P(k) = φ(k, k−1) P⁺(k−1) φ*(k, k−1) + M(k),  D(k) = H(k) P(k) H*(k),
//   G(k) = P(k) H*(k) D⁻¹(k),  P⁺(k) = τ̄(k) P(k) = P(k) − G(k) H(k) P(k)
// into ws.P, ws.D, ws.Dinv, ws.G, ws.Pplus. K(k+1, k) = φ(k+1, k) G(k) is
// applied where needed, never stored. Needs update_joint_frames. O(n).
// Throws NumericalError naming the joint if a D(k) is not positive definite.
template <typename S>
void articulated_body_inertias(const Chain<S>& model, Workspace<S>& ws);

// The 𝔑 × 𝔑 factor [I + HφK] of Lemma 4, column by column: X = G(b), then
// towards the base X ← φ(a, a+1) X and [I + HφK](a, b) = H(a) X, as the CRB
// method does with R H*. O(𝔑²); needs articulated_body_inertias.
template <typename S>
void innovations_factor(const Chain<S>& model, const Workspace<S>& ws, MatOut<S> factor);

// 𝔐 β̇ = rhs with the factor in ws.factor and ws.Dinv:
//   (a) [I + HφK] w = rhs  (w = D x),  x = D⁻¹ w,   (b) [I + HφK]* β̇ = x.
// O(𝔑²); rhs may alias qdd.
template <typename S>
void innovations_solve(const Chain<S>& model, const Workspace<S>& ws, const VecIn<S>& rhs,
                       VecOut<S> qdd);

// Forward dynamics: T̄ = T − 𝔆 (Newton–Euler with β̇ = 0, gravity included),
// Eq. 45, the factor into ws.factor, innovations_solve. O(𝔑²); allocates
// nothing. q: nq, v: nv, tau: nv; qdd: nv (output).
template <typename S>
void innovations_fd(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
                    const VecIn<S>& tau, VecOut<S> qdd);

}  // namespace soadyn
