#include "core/innovations.hpp"

#include <string>

#include "core/aba.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/rnea.hpp"

namespace soadyn {

template <typename S>
void articulated_body_inertias(const Chain<S>& model, Workspace<S>& ws) {
  // tip-to-base (paper: k = 1 … n), P⁺(0) = 0
  for (int i = model.n_links() - 1; i >= 0; --i) articulated_body_step(model, ws, i);
}

template <typename S>
void innovations_factor(const Chain<S>& model, const Workspace<S>& ws, MatOut<S> factor) {
  if (factor.rows() != model.nv() || factor.cols() != model.nv())
    throw InputError("factor must be " + std::to_string(model.nv()) + " x " +
                     std::to_string(model.nv()));
  factor.setZero();
  for (int b = 0; b < model.n_links(); ++b) {
    const Joint<S>& jb = model.link(b).joint;
    factor.block(jb.iv, jb.iv, jb.nv, jb.nv).setIdentity();
    JointMatrix<S> X = ws.G[b];
    // towards the base (paper: i = k+1 … n): X = φ(i, k) G(k) = φ(i, i−1) X,
    // [I + HφK](i, k) = H(i) φ(i, k+1) K(k+1, k) = H(i) X
    for (int a = b - 1; a >= 0; --a) {
      const Joint<S>& ja = model.link(a).joint;
      X = ws.X[a + 1].force_block_to_parent(X);
      factor.block(ja.iv, jb.iv, ja.nv, jb.nv) = ws.H[a].transpose() * X;
    }
  }
}

template <typename S>
void innovations_solve(const Chain<S>& model, const Workspace<S>& ws, const VecIn<S>& rhs,
                       VecOut<S> qdd) {
  const int n = model.n_links();
  const int nv = model.nv();
  const MatX<S>& L = ws.factor;
  qdd = rhs;
  // (a) [I + HφK] w = T̄, tip-to-base (paper: k = 1 … n), forward substitution
  // in the paper's order: w(k) = T̄(k) − Σ_{j<k} [HφK](k, j) w(j)
  for (int i = n - 1; i >= 0; --i) {
    const Joint<S>& j = model.link(i).joint;
    const int outboard = j.iv + j.nv;
    qdd.segment(j.iv, j.nv).noalias() -=
        L.block(j.iv, outboard, j.nv, nv - outboard) * qdd.tail(nv - outboard);
  }
  // x = D⁻¹ w
  for (int i = 0; i < n; ++i) {
    const Joint<S>& j = model.link(i).joint;
    const SmallVec<S> w = qdd.segment(j.iv, j.nv);
    qdd.segment(j.iv, j.nv) = ws.Dinv[i] * w;
  }
  // (b) [I + HφK]* β̇ = x, base-to-tip (paper: k = n … 1):
  // β̇(k) = x(k) − Σ_{i>k} [HφK]*(k, i) β̇(i)
  for (int i = 0; i < n; ++i) {
    const Joint<S>& j = model.link(i).joint;
    qdd.segment(j.iv, j.nv).noalias() -= L.block(0, j.iv, j.iv, j.nv).transpose() * qdd.head(j.iv);
  }
}

template <typename S>
void innovations_fd(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
                    const VecIn<S>& tau, VecOut<S> qdd) {
  check_vector<S>(tau, model.nv(), "tau");
  check_size(qdd.size(), model.nv(), "qdd");
  // T̄ = T − 𝔆 (𝔆 with gravity: Newton–Euler with β̇ = 0)
  subtract_bias_force(model, ws, q, v, tau, ws.bias);
  update_joint_frames(model, ws, q);
  // Eq. 45: D(k), G(k); Lemma 4: the factor [I + HφK]
  articulated_body_inertias(model, ws);
  innovations_factor(model, ws, ws.sized(ws.factor));
  innovations_solve(model, ws, ws.bias, qdd);
}

#define SOADYN_INSTANTIATE(S)                                                                    \
  template void articulated_body_inertias(const Chain<S>&, Workspace<S>&);                       \
  template void innovations_factor(const Chain<S>&, const Workspace<S>&, MatOut<S>);             \
  template void innovations_solve(const Chain<S>&, const Workspace<S>&, const VecIn<S>&,         \
                                  VecOut<S>);                                                    \
  template void innovations_fd(const Chain<S>&, Workspace<S>&, const VecIn<S>&, const VecIn<S>&, \
                               const VecIn<S>&, VecOut<S>);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
