// Forward kinematics and the per-link kinematic terms shared by the
// algorithms: link-to-link transforms φ(k+1, k), joint matrices H*(k), link
// velocities V(k) (Eq. 17a) and the Coriolis term a(k) (Eq. 14).
#pragma once

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

// Fills ws.X (link in parent) and ws.H for configuration q (size nq). O(n).
template <typename S>
void update_joint_frames(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q);
// The same for links [first, last) only (the two-thread CRB splits them).
template <typename S>
void update_joint_frames(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, int first,
                         int last);

// update_joint_frames, then ws.X_world: each link's pose in the base frame.
template <typename S>
void forward_kinematics(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q);

// Pose in the base frame of frame `frame_index` of model.frames(); needs
// forward_kinematics first.
template <typename S>
Transform<S> frame_pose(const Chain<S>& model, const Workspace<S>& ws, int frame_index);

// base-to-tip (paper: k = n … 1), Eq. 17a and 14, after update_joint_frames:
//   V(k) = φ*(k+1, k) V(k+1) + H*(k) β(k),   a(k) = φ̇*(k+1, k) V(k+1) + Ḣ*(k) β(k).
template <typename S>
void velocities_and_coriolis(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                             const VecIn<S>& v);

// a(k) of Eq. 14 in link k's frame, for parent velocity V_parent (parent frame),
// the joint's relative velocity dV = H*(k) β(k) and its Ḣ*(k) β(k) term.
// With ω = Rᵀ ω(k+1), l = Rᵀ l(k+1, k), ΔV = [ω_r; v_r]:
//   φ̇*(k+1,k) V(k+1) = [0; ω × (ω × l + v_r)]
//   Ḣ*(k) β(k)        = [ω × ω_r; (ω + ω_r) × v_r] + the joint's own rate term.
template <typename S>
Vec6<S> coriolis_term(const Transform<S>& X, const Vec6<S>& V_parent, const Vec6<S>& dV,
                      const Vec6<S>& joint_rate_term);

// The spatial acceleration of the base: α(n+1) = [0; −g] (gravity as a base acceleration).
template <typename S>
Vec6<S> base_acceleration(const Chain<S>& model) {
  return spatial<S>(Vec3<S>::Zero(), -model.gravity());
}

// Throws InputError unless `actual` == `expected`; `what` names the argument.
void check_size(Eigen::Index actual, Eigen::Index expected, const char* what);

// Throws InputError unless x has `size` finite entries; `what` names the argument.
template <typename S>
void check_vector(const VecIn<S>& x, Eigen::Index size, const char* what);

}  // namespace soadyn
