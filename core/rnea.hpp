// Newton–Euler inverse dynamics (Eq. 17): T = 𝔐(θ) β̇ + 𝔆(θ, β), with gravity
// entering as the base acceleration α(n+1) = −g and joint armature adding
// armature·β̇ to T. O(n); allocates nothing.
//
// q: nq, v: nv, qdd: nv (β̇), tau: nv (output, pre-sized). Throws InputError on
// wrong sizes or non-finite inputs.
#pragma once

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

template <typename S>
void rnea(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
          const VecIn<S>& qdd, VecOut<S> tau);

// 𝔆(θ, β) of Eq. 21 plus the gravity torque: rnea with β̇ = 0.
template <typename S>
void bias_force(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
                VecOut<S> bias);

// T̄ = T − 𝔆 (with gravity), the right-hand side of Eq. 22 𝔐 β̇ = T̄ that every
// forward-dynamics method starts from. tbar (nv) must not alias tau.
template <typename S>
void subtract_bias_force(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                         const VecIn<S>& v, const VecIn<S>& tau, VecOut<S> tbar);

}  // namespace soadyn
