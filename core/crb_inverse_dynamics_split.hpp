// The CRB inverse dynamics (Lemma 2, Eq. 29) rescheduled as two independent
// passes, a short meeting step and a short tail — the one-thread reference of
// the two-thread schedule of parallel/two_thread_crb.hpp (docs/parallel.md,
// "Dependency graph").
//
// By linearity in α, f = f_q + f_b:
//   f_q = R α_q + y_q  (Eq. 29 at rest: α_q, y_q from β̇ alone — 𝔐 β̇),
//   f_b = the Newton–Euler link forces with β̇ = 0 (Eq. 17 with the bias
//         terms a, b and gravity α(n+1) = −g — 𝔆).
// R and φ depend on q alone; only V, a, b and α_b need v. The work splits:
//   frames, any order: φ(k+1, k), H*(k) into ws.X, ws.H (two threads: the
//     caller the base part, the partner the tip part, each before its pass);
//   pass A, base-to-tip (paper: k = n … 1), per link:
//     Eq. 17a, 14, 16: V(k), a(k), b(k);
//     α_b(k) = φ*(k+1, k) α_b(k+1) + a(k),   α_b(n+1) = −g;
//     f_link(k) = M(k) α_b(k) + b(k);
//     Eq. 29b: α_q(k) = φ*(k+1, k) α_q(k+1) + H*(k) β̇(k),   α_q(n+1) = 0.
//   pass B, tip-to-base (paper: k = 1 … n), per link:
//     Eq. 25: R(k) = φ(k, k−1) R(k−1) φ*(k, k−1) + M(k), on the 10 inertial
//       parameters (core/inertia_parameters.hpp) in float and double, the
//       dense 6×6 congruence in long double; stored as 6×6 in ws.R;
//     Eq. 29a: y_q(k) = φ(k, k−1) [y_q(k−1) + R(k−1) H*(k−1) β̇(k−1)].
//   meet, any link once both passes have passed it: f_q(k) = R(k) α_q(k) + y_q(k).
//   tail, tip-to-base, after pass A and the meetings:
//     f_b(k) = φ(k, k−1) f_b(k−1) + f_link(k),   f(k) = f_q(k) + f_b(k),
//     T(k) = H(k) f(k) + armature·β̇(k).
// A and B read nothing of each other but the frames. Every function below
// works on one range of links so that two threads can run the passes chunk by
// chunk; the values do not depend on who runs which link.
//
// Storage runs base → tip (storage i = paper k = n − i). q: nq, v: nv,
// qdd: nv (β̇), tau: nv (output, pre-sized). O(n); allocates nothing once the
// scratch exists. Results agree with rnea and crb_inverse_dynamics to rounding
// (the sums are grouped differently), not bitwise.
#pragma once

#include <vector>

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

// What the split schedule needs beyond the Workspace. The frames write ws.X,
// ws.H; pass A alpha_b, f_link (and ws.V, ws.alpha = α_q); pass B ws.R, ws.y
// (= y_q); the meeting ws.f (= f_q); the tail f_bias, ws.f (= f) and τ.
template <typename S>
struct CrbSplitScratch {
  explicit CrbSplitScratch(const Chain<S>& model);
  std::vector<Vec6<S>> alpha_b;  // α_b(k): the accelerations of the bias terms
  std::vector<Vec6<S>> f_link;   // M(k) α_b(k) + b(k)
  std::vector<Vec6<S>> f_bias;   // f_b(k)
};

// Pass A over links [first, last), base to tip; link first reads link first − 1.
// Needs the frames of [first, last).
template <typename S>
void crb_split_base_to_tip(const Chain<S>& model, Workspace<S>& ws, CrbSplitScratch<S>& scratch,
                           const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& qdd, int first,
                           int last);

// Pass B over links [first, last), tip to base; link last − 1 reads link last
// (its ws.R, ws.y). Needs the frames of [first, last + 1).
template <typename S>
void crb_split_tip_to_base(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& qdd, int first,
                           int last);

// The meeting at links [first, last): f_q = R α_q + y_q into ws.f. Needs both passes there.
template <typename S>
void crb_split_meet(Workspace<S>& ws, int first, int last);

// The tail over links [first, last), tip to base (link last − 1 reads
// f_bias[last]): f_b, f = f_q + f_b into ws.f and τ. Needs pass A over
// links ≥ first and the meetings at [first, last).
template <typename S>
void crb_split_tail(const Chain<S>& model, Workspace<S>& ws, CrbSplitScratch<S>& scratch,
                    const VecIn<S>& qdd, VecOut<S> tau, int first, int last);

// T = 𝔐 β̇ + 𝔆 by the split schedule on one thread: the frames, pass A,
// pass B, the meetings, the tail — the operations of the two-thread schedule in the same
// order for every value. Throws InputError on wrong sizes or non-finite inputs.
template <typename S>
void crb_inverse_dynamics_split(const Chain<S>& model, Workspace<S>& ws,
                                CrbSplitScratch<S>& scratch, const VecIn<S>& q, const VecIn<S>& v,
                                const VecIn<S>& qdd, VecOut<S> tau);

// The input checks of crb_inverse_dynamics_split (shared with the two-thread version).
template <typename S>
void check_inverse_dynamics_inputs(const Chain<S>& model, const VecIn<S>& q, const VecIn<S>& v,
                                   const VecIn<S>& qdd, Eigen::Index tau_size);

}  // namespace soadyn
