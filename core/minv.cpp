#include "core/minv.hpp"

#include <string>

#include "core/error.hpp"
#include "core/innovations.hpp"
#include "core/kinematics.hpp"
#include "core/rnea.hpp"

namespace soadyn {

namespace {

template <typename S>
void check_square(const Chain<S>& model, const MatOut<S>& m, const char* what) {
  if (m.rows() != model.nv() || m.cols() != model.nv())
    throw InputError(std::string(what) + " must be " + std::to_string(model.nv()) + " x " +
                     std::to_string(model.nv()));
}

// X ← τ̄(k) X = X − G(k) H(k) X, for a 6 × r block X in link k's frame.
template <typename S>
void apply_tau_bar(const Workspace<S>& ws, int i, JointMatrix<S>& X) {
  const SmallMat<S> HX = ws.H[i].transpose() * X;
  X -= ws.G[i] * HX;
}

// Column block b of the ψ recursion, towards the base (paper: i = k+1 … n):
// X = ψ(i, k+1) K(k+1, k) for links a = b−1 … 0, starting from G(b) and
// stepping with ψ(i+1, i) = φ(i+1, i) τ̄(i); visit(a, X) reads each X.
template <typename S, typename Visit>
void psi_column_to_base(const Workspace<S>& ws, int b, Visit visit) {
  JointMatrix<S> X = ws.G[b];
  for (int a = b - 1; a >= 0; --a) {
    X = ws.X[a + 1].force_block_to_parent(X);
    visit(a, X);
    apply_tau_bar(ws, a, X);
  }
}

}  // namespace

template <typename S>
void inverse_innovations_factor(const Chain<S>& model, const Workspace<S>& ws,
                                MatOut<S> factor_inverse) {
  check_square(model, factor_inverse, "factor_inverse");
  factor_inverse.setZero();
  for (int b = 0; b < model.n_links(); ++b) {
    const Joint<S>& jb = model.link(b).joint;
    factor_inverse.block(jb.iv, jb.iv, jb.nv, jb.nv).setIdentity();
    // [I − HψK](i, k) = −H(i) ψ(i, k+1) K(k+1, k)
    psi_column_to_base(ws, b, [&](int a, const JointMatrix<S>& X) {
      const Joint<S>& ja = model.link(a).joint;
      factor_inverse.block(ja.iv, jb.iv, ja.nv, jb.nv) = -(ws.H[a].transpose() * X);
    });
  }
}

template <typename S>
void mass_matrix_inverse(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                         MatOut<S> minv) {
  check_vector<S>(q, model.nq(), "q");
  check_square(model, minv, "minv");
  update_joint_frames(model, ws, q);
  // Eq. 45: D(k), G(k), τ̄(k) = I − G(k) H(k)
  articulated_body_inertias(model, ws);
  const int n = model.n_links();

  // base-to-tip (paper: k = n … 1), ϒ(n+1) = 0: the diagonal blocks and the row factors Z(k)
  Mat6<S> Upsilon = Mat6<S>::Zero();
  for (int i = 0; i < n; ++i) {
    const Joint<S>& j = model.link(i).joint;
    const JointMatrix<S>& H = ws.H[i];
    const JointMatrix<S>& G = ws.G[i];
    // ϒ⁺(k) = φ*(k+1, k) ϒ(k+1) φ(k+1, k)
    const Mat6<S> Phi = ws.X[i].phi();
    const Mat6<S> Upsilon_plus = Phi.transpose() * Upsilon * Phi;
    const Mat6<S> tau_bar = Mat6<S>::Identity() - G * H.transpose();
    // 𝔐⁻¹(k, k) = D⁻¹(k) + G*(k) ϒ⁺(k) G(k), symmetrised against rounding
    const SmallMat<S> diagonal = ws.Dinv[i] + G.transpose() * Upsilon_plus * G;
    minv.block(j.iv, j.iv, j.nv, j.nv) = S(0.5) * (diagonal + diagonal.transpose());
    // Z*(k) = −H*(k) D⁻¹(k) + τ̄*(k) ϒ⁺(k) G(k)
    ws.Z_minv[i] = -(H * ws.Dinv[i]) + tau_bar.transpose() * Upsilon_plus * G;
    // ϒ(k) = τ̄*(k) ϒ⁺(k) τ̄(k) + H*(k) D⁻¹(k) H(k)
    Upsilon = tau_bar.transpose() * Upsilon_plus * tau_bar + H * ws.Dinv[i] * H.transpose();
  }
  // Off-diagonal blocks, column by column (the walk of inverse_innovations_factor).
  for (int b = 0; b < n; ++b) {
    const Joint<S>& jb = model.link(b).joint;
    // 𝔐⁻¹(i, k) = Z(i) ψ(i, k+1) K(k+1, k) = 𝔐⁻¹*(k, i)
    psi_column_to_base(ws, b, [&](int a, const JointMatrix<S>& X) {
      const Joint<S>& ja = model.link(a).joint;
      minv.block(ja.iv, jb.iv, ja.nv, jb.nv) = ws.Z_minv[a].transpose() * X;
      minv.block(jb.iv, ja.iv, jb.nv, ja.nv) = minv.block(ja.iv, jb.iv, ja.nv, jb.nv).transpose();
    });
  }
}

template <typename S>
void minv_fd(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
             const VecIn<S>& tau, VecOut<S> qdd) {
  check_vector<S>(tau, model.nv(), "tau");
  check_size(qdd.size(), model.nv(), "qdd");
  // T̄ = T − 𝔆 (𝔆 with gravity: Newton–Euler with β̇ = 0)
  subtract_bias_force(model, ws, q, v, tau, ws.bias);
  mass_matrix_inverse(model, ws, q, ws.sized(ws.mass_matrix_inverse));
  // Eq. 56: β̇ = 𝔐⁻¹ T̄
  qdd.noalias() = ws.mass_matrix_inverse * ws.bias;
}

#define SOADYN_INSTANTIATE(S)                                                                    \
  template void inverse_innovations_factor(const Chain<S>&, const Workspace<S>&, MatOut<S>);     \
  template void mass_matrix_inverse(const Chain<S>&, Workspace<S>&, const VecIn<S>&, MatOut<S>); \
  template void minv_fd(const Chain<S>&, Workspace<S>&, const VecIn<S>&, const VecIn<S>&,        \
                        const VecIn<S>&, VecOut<S>);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
