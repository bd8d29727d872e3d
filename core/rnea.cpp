#include "core/rnea.hpp"

#include "core/kinematics.hpp"

namespace soadyn {

template <typename S>
void rnea(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
          const VecIn<S>& qdd, VecOut<S> tau) {
  check_vector<S>(q, model.nq(), "q");
  check_vector<S>(v, model.nv(), "v");
  check_vector<S>(qdd, model.nv(), "qdd");
  check_size(tau.size(), model.nv(), "tau");
  const int n = model.n_links();
  update_joint_frames(model, ws, q);
  velocities_and_coriolis(model, ws, q, v);

  // base-to-tip (paper: k = n … 1), Eq. 17a
  Vec6<S> alpha_parent = base_acceleration(model);  // α(n+1) = −g
  for (int i = 0; i < n; ++i) {
    const Joint<S>& j = model.link(i).joint;
    // α(k) = φ*(k+1, k) α(k+1) + H*(k) β̇(k) + a(k)
    ws.alpha[i] =
        ws.X[i].motion_to_child(alpha_parent) + ws.H[i] * qdd.segment(j.iv, j.nv) + ws.a[i];
    alpha_parent = ws.alpha[i];
  }
  // tip-to-base (paper: k = 1 … n), Eq. 17b
  for (int i = n - 1; i >= 0; --i) {
    const Joint<S>& j = model.link(i).joint;
    // f(k) = φ(k, k−1) f(k−1) + M(k) α(k) + b(k)
    ws.f[i] = model.link(i).M * ws.alpha[i] + ws.b[i];
    if (i + 1 < n) ws.f[i] += ws.X[i + 1].force_to_parent(ws.f[i + 1]);
    // T(k) = H(k) f(k)
    tau.segment(j.iv, j.nv) = ws.H[i].transpose() * ws.f[i];
  }
  tau += model.armature().cwiseProduct(qdd);
}

template <typename S>
void bias_force(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
                VecOut<S> bias) {
  rnea(model, ws, q, v, ws.zero_nv, bias);
}

template <typename S>
void subtract_bias_force(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                         const VecIn<S>& v, const VecIn<S>& tau, VecOut<S> tbar) {
  bias_force(model, ws, q, v, tbar);
  tbar = tau - tbar;
}

#define SOADYN_INSTANTIATE(S)                                                                \
  template void rnea(const Chain<S>&, Workspace<S>&, const VecIn<S>&, const VecIn<S>&,       \
                     const VecIn<S>&, VecOut<S>);                                            \
  template void bias_force(const Chain<S>&, Workspace<S>&, const VecIn<S>&, const VecIn<S>&, \
                           VecOut<S>);                                                       \
  template void subtract_bias_force(const Chain<S>&, Workspace<S>&, const VecIn<S>&,         \
                                    const VecIn<S>&, const VecIn<S>&, VecOut<S>);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
