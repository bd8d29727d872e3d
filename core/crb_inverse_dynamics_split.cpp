#include "core/crb_inverse_dynamics_split.hpp"

#include <type_traits>

#include "core/inertia_parameters.hpp"
#include "core/kinematics.hpp"

namespace soadyn {

namespace {

// H*(k) β(k) for the joint rates β = rate[0 … r_v): [a β; 0] for a revolute
// joint, [0; a β] for a prismatic one (their H* = [a; 0], [0; a]: the entries
// of the 6 × 1 product), the 6 × r_v product otherwise.
template <typename S>
[[gnu::always_inline]] inline Vec6<S> joint_rate_motion(const Joint<S>& j, const JointMatrix<S>& H,
                                                        const VecIn<S>& rate) {
  const S* r = rate.data() + j.iv;
  if (j.type == JointType::kRevolute) return spatial<S>(r[0] * j.axis, Vec3<S>::Zero());
  if (j.type == JointType::kPrismatic) return spatial<S>(Vec3<S>::Zero(), r[0] * j.axis);
  return H * rate.segment(j.iv, j.nv);
}

// The dense 6×6 R(k) with the interface of InertiaParameters: pass B's
// composite inertia in long double (see the NOTE below).
template <typename S>
struct DenseInertia {
  Mat6<S> M = Mat6<S>::Zero();
  static DenseInertia from_matrix(const Mat6<S>& M) { return {M}; }
  void to_matrix(Mat6<S>& out) const { out = M; }
  DenseInertia to_parent(const Transform<S>& X) const { return {X.inertia_to_parent(M)}; }
  DenseInertia& operator+=(const DenseInertia& o) {
    M += o.M;
    return *this;
  }
};

// Pass B's R(k): the 10 inertial parameters in float and double (Eq. 25 in
// ≈ 80 operations instead of the ≈ 860 of the dense 6×6 congruence), written
// out to ws.R as the 6×6 matrix for the products R x of y_q and the meet (the
// dense product is the cheaper one there: callgrind, docs/parallel.md).
// NOTE(deviation): the 10-parameter congruence takes the rotations of φ as
// orthogonal (m R Rᵀ = m I); a model read in double and cast to long double
// has rotations orthogonal to 1e-16 only, which long double resolves, so there
// R stays the dense congruence (as core/crba.cpp does), equal to the other
// long double routes to long double rounding.
template <typename S>
using CompositeInertia =
    std::conditional_t<std::is_same_v<S, long double>, DenseInertia<S>, InertiaParameters<S>>;

}  // namespace

template <typename S>
CrbSplitScratch<S>::CrbSplitScratch(const Chain<S>& model) {
  const auto n = static_cast<std::size_t>(model.n_links());
  alpha_b.resize(n);
  f_link.resize(n);
  f_bias.resize(n);
}

template <typename S>
void crb_split_base_to_tip(const Chain<S>& model, Workspace<S>& ws, CrbSplitScratch<S>& scratch,
                           const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& qdd, int first,
                           int last) {
  // base-to-tip (paper: k = n … 1)
  for (int i = first; i < last; ++i) {
    const Link<S>& l = model.link(i);
    const Joint<S>& j = l.joint;
    const Transform<S>& X = ws.X[i];
    // V(n+1) = 0, α_b(n+1) = −g, α_q(n+1) = 0
    const Vec6<S> V_parent = i > 0 ? ws.V[i - 1] : Vec6<S>::Zero();
    const Vec6<S> alpha_b_parent = i > 0 ? scratch.alpha_b[i - 1] : base_acceleration(model);
    const Vec6<S> alpha_q_parent = i > 0 ? ws.alpha[i - 1] : Vec6<S>::Zero();
    const Vec6<S> dV = joint_rate_motion(j, ws.H[i], v);  // ΔV(k) = H*(k) β(k)
    // Eq. 17a: V(k) = φ*(k+1, k) V(k+1) + H*(k) β(k)
    ws.V[i] = X.motion_to_child(V_parent) + dV;
    // Eq. 14: a(k) = φ̇*(k+1, k) V(k+1) + Ḣ*(k) β(k)
    const Vec6<S> a = coriolis_term(
        X, V_parent, dV, joint_matrix_rate_times_velocity(j, q.data() + j.iq, v.data() + j.iv));
    // Eq. 16: b(k), the gyroscopic force about O_k
    const Vec6<S> b = l.inertia.gyroscopic_force(angular(ws.V[i]));
    // α_b(k) = φ*(k+1, k) α_b(k+1) + a(k)
    scratch.alpha_b[i] = X.motion_to_child(alpha_b_parent) + a;
    // Eq. 17b's link term: M(k) α_b(k) + b(k)
    scratch.f_link[i] = l.M * scratch.alpha_b[i] + b;
    // Eq. 29b: α_q(k) = φ*(k+1, k) α_q(k+1) + H*(k) β̇(k)
    ws.alpha[i] = X.motion_to_child(alpha_q_parent) + joint_rate_motion(j, ws.H[i], qdd);
  }
}

template <typename S>
void crb_split_tip_to_base(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& qdd, int first,
                           int last) {
  using Inertia = CompositeInertia<S>;
  const int n = model.n_links();
  // R(k−1) of the link outboard of the range, from its ws.R (from_matrix
  // reads back exactly what to_matrix wrote); R(0) = 0 at the tip
  Inertia R_outboard = last < n ? Inertia::from_matrix(ws.R[last]) : Inertia{};
  // tip-to-base (paper: k = 1 … n), y_q(1) = 0
  for (int i = last - 1; i >= first; --i) {
    Inertia R = Inertia::from_matrix(model.link(i).M);
    if (i + 1 < n) {
      const Transform<S>& X = ws.X[i + 1];
      // Eq. 25: R(k) = φ(k, k−1) R(k−1) φ*(k, k−1) + M(k)
      R += R_outboard.to_parent(X);
      // Eq. 29a: y_q(k) = φ(k, k−1) [y_q(k−1) + R(k−1) H*(k−1) β̇(k−1)]
      const Vec6<S> x = joint_rate_motion(model.link(i + 1).joint, ws.H[i + 1], qdd);
      ws.y[i] = X.force_to_parent(ws.y[i + 1] + ws.R[i + 1] * x);
    } else {
      ws.y[i].setZero();
    }
    R.to_matrix(ws.R[i]);
    R_outboard = R;
  }
}

template <typename S>
void crb_split_meet(Workspace<S>& ws, int first, int last) {
  // f_q(k) = R(k) α_q(k) + y_q(k)
  for (int i = first; i < last; ++i) ws.f[i] = ws.R[i] * ws.alpha[i] + ws.y[i];
}

template <typename S>
void crb_split_tail(const Chain<S>& model, Workspace<S>& ws, CrbSplitScratch<S>& scratch,
                    const VecIn<S>& qdd, VecOut<S> tau, int first, int last) {
  const int n = model.n_links();
  // tip-to-base (paper: k = 1 … n), f_b(0) = 0
  for (int i = last - 1; i >= first; --i) {
    const Joint<S>& j = model.link(i).joint;
    // Eq. 17b: f_b(k) = φ(k, k−1) f_b(k−1) + M(k) α_b(k) + b(k)
    scratch.f_bias[i] = scratch.f_link[i];
    if (i + 1 < n) scratch.f_bias[i] += ws.X[i + 1].force_to_parent(scratch.f_bias[i + 1]);
    // f(k) = f_q(k) + f_b(k),  T(k) = H(k) f(k) + armature·β̇(k)
    ws.f[i] += scratch.f_bias[i];
    tau.segment(j.iv, j.nv) =
        ws.H[i].transpose() * ws.f[i] +
        model.armature().segment(j.iv, j.nv).cwiseProduct(qdd.segment(j.iv, j.nv));
  }
}

template <typename S>
void check_inverse_dynamics_inputs(const Chain<S>& model, const VecIn<S>& q, const VecIn<S>& v,
                                   const VecIn<S>& qdd, Eigen::Index tau_size) {
  check_vector<S>(q, model.nq(), "q");
  check_vector<S>(v, model.nv(), "v");
  check_vector<S>(qdd, model.nv(), "qdd");
  check_size(tau_size, model.nv(), "tau");
}

template <typename S>
void crb_inverse_dynamics_split(const Chain<S>& model, Workspace<S>& ws,
                                CrbSplitScratch<S>& scratch, const VecIn<S>& q, const VecIn<S>& v,
                                const VecIn<S>& qdd, VecOut<S> tau) {
  check_inverse_dynamics_inputs(model, q, v, qdd, tau.size());
  const int n = model.n_links();
  update_joint_frames(model, ws, q, 0, n);
  crb_split_base_to_tip(model, ws, scratch, q, v, qdd, 0, n);
  crb_split_tip_to_base(model, ws, qdd, 0, n);
  crb_split_meet(ws, 0, n);
  crb_split_tail(model, ws, scratch, qdd, tau, 0, n);
}

#define SOADYN_INSTANTIATE(S)                                                                     \
  template struct CrbSplitScratch<S>;                                                             \
  template void crb_split_base_to_tip(const Chain<S>&, Workspace<S>&, CrbSplitScratch<S>&,        \
                                      const VecIn<S>&, const VecIn<S>&, const VecIn<S>&, int,     \
                                      int);                                                       \
  template void crb_split_tip_to_base(const Chain<S>&, Workspace<S>&, const VecIn<S>&, int, int); \
  template void crb_split_meet(Workspace<S>&, int, int);                                          \
  template void crb_split_tail(const Chain<S>&, Workspace<S>&, CrbSplitScratch<S>&,               \
                               const VecIn<S>&, VecOut<S>, int, int);                             \
  template void check_inverse_dynamics_inputs(const Chain<S>&, const VecIn<S>&, const VecIn<S>&,  \
                                              const VecIn<S>&, Eigen::Index);                     \
  template void crb_inverse_dynamics_split(const Chain<S>&, Workspace<S>&, CrbSplitScratch<S>&,   \
                                           const VecIn<S>&, const VecIn<S>&, const VecIn<S>&,     \
                                           VecOut<S>);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
