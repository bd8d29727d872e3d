// Armstrong's O(n) forward dynamics for chains of spherical joints (Sec. V,
// Eq. 47–50). It postulates linear decompositions of the angular acceleration
// and the linear joint force in terms of the linear acceleration v̇(k) of O_k:
//   ω̇(k) = Ω_ω(k) v̇(k) + Υ_ω(k),    F(k) = Ω_F(k) v̇(k) + Υ_F(k)      (Eq. 47)
// computes the 3 × 3 coefficients tip to base (Eq. 48) and the accelerations
// base to tip. It is the AB algorithm specialised to H*(k) = [I; 0] (Eq. 49,
// 50): a spherical joint passes its moment N(k) = T(k) whole, so the
// articulated inertia across it, P⁺(k) = diag(0, Ω_F(k)), has only a linear
// block. With l = l(k, k−1), 𝒥(k) the rotational inertia about O_k, m(k), p(k)
// the mass and centre of mass (Eq. 10):
//   Γ(k)   = [𝒥(k) − l̃ Ω_F(k−1) l̃]⁻¹
//   ℒ(k)   = −[l̃ Ω_F(k−1) + m(k) p̃(k)]
//   Ω_ω(k) = Γ(k) ℒ(k)
//   Υ_ω(k) = Γ(k) [−l̃ Υ_F(k−1) + N(k) − N(k−1)]
//   Ω_F(k) = Ω_F(k−1) + m(k) I − ℒ*(k) Γ(k) ℒ(k)
//   Υ_F(k) = Υ_F(k−1) − ℒ*(k) Υ_ω(k)
// NOTE(deviation): the transcription's first form of the Υ_F line,
// "Υ_F(k) = ℒ*(k) Υ_ω(k)", drops Υ_F(k−1) and the sign; we use its second form,
// which agrees with Eq. 50.
// Frames: each link's quantities in its own frame, so Ω_F(k−1), Υ_F(k−1) and
// N(k−1) are rotated into link k's frame (R Ω_F Rᵀ, R Υ_F, R N) before use,
// and l = l(k, k−1) is the child's origin in link k's frame.
//
// Like the paper's Sec. V, the recursion works with T̄ = T − 𝔆 at rest
// (α(n+1) = 0); 𝔆 with gravity comes from Newton–Euler first. Joint armature
// would break the zero angular block of P⁺(k) and is rejected.
// Storage i = paper k = n − i. O(n); allocates nothing.
#pragma once

#include <vector>

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

// The per-link coefficients kept for the base-to-tip pass.
template <typename S>
struct ArmstrongWorkspace {
  explicit ArmstrongWorkspace(const Chain<S>& model)
      : Omega_omega(model.links().size()), Upsilon_omega(model.links().size()) {}
  std::vector<Mat3<S>> Omega_omega;    // Ω_ω(k)
  std::vector<Vec3<S>> Upsilon_omega;  // Υ_ω(k)
};

// Throws ModelError unless every joint is spherical without armature;
// InputError on wrong sizes or non-finite inputs; NumericalError if a Γ(k)
// does not exist. q: nq, v: nv, tau: nv; qdd: nv (output, body-frame ω̇ rates).
template <typename S>
void armstrong_fd(const Chain<S>& model, Workspace<S>& ws, ArmstrongWorkspace<S>& aws,
                  const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau, VecOut<S> qdd);

}  // namespace soadyn
