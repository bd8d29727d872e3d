// The paper's stacked spatial operators (Sec. II, III, VI) as dense matrices,
// for small chains: tests of the operator identities (Eq. 20–27, 41, 42, 53,
// 59, Lemmas 3–7) against the O(n) recursions, and documentation. Nothing in
// the algorithms uses them.
//
// Ordering — the paper's, not storage's: 6-block k − 1 (0-based) of every
// stacked operator belongs to paper link k = 1 … n, numbered tip → base, which
// is storage link i = n − k. So E_φ is block sub-diagonal exactly as printed in
// Eq. 19, with φ(k+1, k) in block row k+1, column k, and φ, ψ are block lower
// triangular (Eq. 20, 55). Joint-space (𝔑) vectors follow the same order, the
// tip joint's β(1) first; `joint_permutation` Π converts the model's storage
// order (base joint first, offsets Joint::iv):
//   β_paper = Π β,   T_paper = Π T,   𝔐_paper = Π 𝔐 Πᵀ.
//
// Frames: each 6-block is in its own link's frame, as in the O(n) code, so
// φ(k+1, k) carries the rotation between the two link frames (Transform::phi).
//
// The operators are built from the joint frames and joint matrices
// (core/kinematics) and computed from their defining recursions here — R by
// Eq. 25, P by Eq. 40, D, G, τ̄ by Eq. 39/54, φ and ψ by the block products of
// Eq. 20 and 55 — independently of core/crba and core/aba, so an identity test
// cross-checks those.
//
// Scope: a and b are the velocity terms of Eq. 14 and 16 only. Gravity is not
// a paper operator (it is the base acceleration α(n+1) = −g of the O(n) code;
// compare on model.with_gravity(0), or add φ*(n+1, n) α(n+1) to a(n)). The
// paper has no joint armature either, so a model with armature is rejected.
//
// Cost: O(n²) memory, O(n³) time, allocates; for chains of a few links.
#pragma once

#include "core/chain.hpp"

namespace soadyn {

template <typename S>
struct StackedOperators {
  int n = 0;                  // number of links
  int dofs = 0;               // 𝔑 (Eq. 12)
  MatX<S> joint_permutation;  // Π, 𝔑 × 𝔑: storage-order joint vector → paper order

  // Sec. II (Eq. 18–21), 6n × 6n unless noted.
  MatX<S> E_phi;  // Eq. 19: block (k+1, k) = φ(k+1, k), nilpotent
  MatX<S> phi;    // Eq. 20: (I − E_φ)⁻¹, block (i, j) = φ(i, j) for i ≥ j
  MatX<S> H;      // 𝔑 × 6n, block diagonal H(k)
  MatX<S> M;      // block diagonal link inertias M(k) (Eq. 10)
  VecX<S> V;      // 6n: link velocities V = φ* H* β (Eq. 21)
  VecX<S> a;      // 6n: Coriolis terms a(k) (Eq. 14)
  VecX<S> b;      // 6n: gyroscopic forces b(k) (Eq. 16)

  // Sec. III: block diagonal composite-body inertias R(k) (Eq. 25).
  MatX<S> R;

  // Sec. V–VI (Eq. 40, 54, 55).
  MatX<S> P;        // block diagonal articulated-body inertias P(k) (Eq. 40)
  MatX<S> D;        // 𝔑 × 𝔑, block diagonal D(k) = H(k) P(k) H*(k)
  MatX<S> G;        // 6n × 𝔑, block diagonal G(k) = P(k) H*(k) D⁻¹(k)
  MatX<S> K;        // 6n × 𝔑, K = E_φ G: block (k+1, k) = K(k+1, k)
  MatX<S> tau_bar;  // block diagonal τ̄(k) = I − G(k) H(k) (Eq. 39)
  MatX<S> E_psi;    // E_ψ = E_φ τ̄: block (k+1, k) = ψ(k+1, k) (Eq. 42)
  MatX<S> psi;      // Eq. 55: (I − E_ψ)⁻¹, block (i, j) = ψ(i, j) for i ≥ j
};

// Builds every operator above at configuration q (nq) and velocity v (nv,
// storage order). Throws InputError on bad sizes or non-finite input,
// ModelError for a model with joint armature, NumericalError naming the joint
// if a D(k) is not positive definite.
template <typename S>
StackedOperators<S> stacked_operators(const Chain<S>& model, const VecIn<S>& q, const VecIn<S>& v);

}  // namespace soadyn
