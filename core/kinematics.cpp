#include "core/kinematics.hpp"

#include <string>

#include "core/error.hpp"

namespace soadyn {

void check_size(Eigen::Index actual, Eigen::Index expected, const char* what) {
  if (actual != expected)
    throw InputError(std::string(what) + " has " + std::to_string(actual) + " entries, expected " +
                     std::to_string(expected));
}

template <typename S>
void check_vector(const VecIn<S>& x, Eigen::Index size, const char* what) {
  check_size(x.size(), size, what);
  for (Eigen::Index i = 0; i < size; ++i) {
    if (!std::isfinite(static_cast<double>(x[i])))
      throw InputError(std::string(what) + "[" + std::to_string(i) + "] is not a finite number");
  }
}

template <typename S>
void update_joint_frames(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q) {
  update_joint_frames(model, ws, q, 0, model.n_links());
}

template <typename S>
void update_joint_frames(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, int first,
                         int last) {
  using std::cos;
  using std::sin;
  for (int i = first; i < last; ++i) {
    const Link<S>& l = model.link(i);
    const S* qi = q.data() + l.joint.iq;
    const Vec3<S>& a = l.joint.axis;
    // 1-DOF joints written out (the bits of the general path below, without
    // its 6-column joint motion): X = X_tree X_J, H* = [a; 0] or [0; a].
    if (l.joint.type == JointType::kRevolute) {
      // X_J = Rot(a, θ) = c I + (1 − c) a aᵀ + s ã (Rodrigues), no offset
      const S c = cos(qi[0]), s = sin(qi[0]);
      const Mat3<S> R_J = c * Mat3<S>::Identity() + (S(1) - c) * a * a.transpose() + s * skew(a);
      ws.X[i] = {l.X_tree.R * R_J, l.X_tree.p};
      ws.H[i] = spatial<S>(a, Vec3<S>::Zero());
    } else if (l.joint.type == JointType::kPrismatic) {
      // X_J = (I, a θ)
      ws.X[i] = {l.X_tree.R, l.X_tree.p + l.X_tree.R * Vec3<S>(qi[0] * a)};
      ws.H[i] = spatial<S>(Vec3<S>::Zero(), a);
    } else {
      Transform<S> X_J;
      joint_transform_and_matrix(l.joint, qi, X_J, ws.H[i]);
      ws.X[i] = l.X_tree * X_J;
    }
  }
}

template <typename S>
void forward_kinematics(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q) {
  check_vector<S>(q, model.nq(), "q");
  update_joint_frames(model, ws, q);
  for (int i = 0; i < model.n_links(); ++i)
    ws.X_world[i] = i == 0 ? ws.X[0] : ws.X_world[i - 1] * ws.X[i];
}

template <typename S>
Transform<S> frame_pose(const Chain<S>& model, const Workspace<S>& ws, int frame_index) {
  const Frame<S>& fr = model.frames().at(static_cast<size_t>(frame_index));
  return fr.link < 0 ? fr.X : ws.X_world[fr.link] * fr.X;
}

template <typename S>
Vec6<S> coriolis_term(const Transform<S>& X, const Vec6<S>& V_parent, const Vec6<S>& dV,
                      const Vec6<S>& joint_rate_term) {
  const Vec3<S> w = X.R.transpose() * angular(V_parent);
  const Vec3<S> l = X.R.transpose() * X.p;
  const Vec3<S> w_r = angular(dV);
  const Vec3<S> v_r = linear(dV);
  // φ̇*(k+1,k) V(k+1) + Ḣ*(k) β(k), both in link k's frame (Eq. 14).
  const Vec6<S> phi_dot_V = spatial<S>(Vec3<S>::Zero(), w.cross(w.cross(l) + v_r));
  const Vec6<S> H_dot_beta = spatial<S>(w.cross(w_r), (w + w_r).cross(v_r));
  return phi_dot_V + H_dot_beta + joint_rate_term;
}

template <typename S>
void velocities_and_coriolis(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                             const VecIn<S>& v) {
  Vec6<S> V_parent = Vec6<S>::Zero();  // V(n+1) = 0: the base is fixed
  // base-to-tip (paper: k = n … 1)
  for (int i = 0; i < model.n_links(); ++i) {
    const Joint<S>& j = model.link(i).joint;
    const Vec6<S> dV = ws.H[i] * v.segment(j.iv, j.nv);  // ΔV(k) = H*(k) β(k)
    // Eq. 17a: V(k) = φ*(k+1, k) V(k+1) + H*(k) β(k)
    ws.V[i] = ws.X[i].motion_to_child(V_parent) + dV;
    // Eq. 14: a(k) = φ̇*(k+1, k) V(k+1) + Ḣ*(k) β(k)
    ws.a[i] = coriolis_term(ws.X[i], V_parent, dV,
                            joint_matrix_rate_times_velocity(j, q.data() + j.iq, v.data() + j.iv));
    // Eq. 16: b(k), the gyroscopic force about O_k
    ws.b[i] = model.link(i).inertia.gyroscopic_force(angular(ws.V[i]));
    V_parent = ws.V[i];
  }
}

#define SOADYN_INSTANTIATE(S)                                                                   \
  template void check_vector<S>(const VecIn<S>&, Eigen::Index, const char*);                    \
  template void update_joint_frames(const Chain<S>&, Workspace<S>&, const VecIn<S>&);           \
  template void update_joint_frames(const Chain<S>&, Workspace<S>&, const VecIn<S>&, int, int); \
  template void forward_kinematics(const Chain<S>&, Workspace<S>&, const VecIn<S>&);            \
  template Transform<S> frame_pose(const Chain<S>&, const Workspace<S>&, int);                  \
  template Vec6<S> coriolis_term(const Transform<S>&, const Vec6<S>&, const Vec6<S>&,           \
                                 const Vec6<S>&);                                               \
  template void velocities_and_coriolis(const Chain<S>&, Workspace<S>&, const VecIn<S>&,        \
                                        const VecIn<S>&);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
