// The composite-rigid-body mass matrix (Eq. 25, 28): 𝔐 = H φ M φ* H*, built
// from the CRB inertias R(k) without forming φ. Joint armature is added to the
// diagonal.
//
// q: nq; mass_matrix: nv × nv (output, pre-sized, any outer stride), full
// symmetric: the upper triangle (storage rows of inboard joints) is computed,
// the lower one mirrored. Leaves ws.X, ws.H (update_joint_frames) and ws.R
// (the composite inertias, equal to composite_inertias' to rounding) current.
// Allocates nothing.
//
// Cost: per link, R(k) by the 10-parameter congruence of
// core/inertia_parameters.hpp (≈ 130 operations against ≈ 860 dense) and
// the link's pose, H*(k) and offset in the base frame's axes; per entry above
// the diagonal one moment shift N ← N + l × F (9 operations: in the base axes
// φ does not rotate) and, for a 1-DOF joint, one 3-dot H(j) X(j). O(n²) with
// that constant. Long double keeps each link's axes and the dense congruence
// (30 and ≈ 860 operations; crba.cpp says why). Fills ws.X_world and the
// crba-only ws.H_base, ws.l_base on the way (float, double).
#pragma once

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

// tip-to-base (paper: k = 1 … n), Eq. 25: R(k) = φ(k, k−1) R(k−1) φ*(k, k−1) + M(k).
// Fills ws.R with the dense 6×6 congruence (the reference form the CRB inverse
// dynamics and the preconditioners use); needs update_joint_frames first.
template <typename S>
void composite_inertias(const Chain<S>& model, Workspace<S>& ws);

template <typename S>
void crba(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, MatOut<S> mass_matrix);

}  // namespace soadyn
