#include "core/operators.hpp"

#include <Eigen/Cholesky>
#include <string>
#include <vector>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/workspace.hpp"

namespace soadyn {

namespace {

// I + E + E² + … for a block sub-diagonal E (Eq. 20, 55), built block by block:
// T(i, i) = I, T(i, j) = E(i, i−1) T(i−1, j) for i > j.
template <typename S>
MatX<S> transition_operator(const MatX<S>& E, int n) {
  MatX<S> T = MatX<S>::Identity(6 * n, 6 * n);
  for (int j = 0; j < n; ++j)
    for (int i = j + 1; i < n; ++i)
      T.template block<6, 6>(6 * i, 6 * j) =
          E.template block<6, 6>(6 * i, 6 * (i - 1)) * T.template block<6, 6>(6 * (i - 1), 6 * j);
  return T;
}

}  // namespace

template <typename S>
StackedOperators<S> stacked_operators(const Chain<S>& model, const VecIn<S>& q, const VecIn<S>& v) {
  check_vector<S>(q, model.nq(), "q");
  check_vector<S>(v, model.nv(), "v");
  if (model.nv() > 0 && model.armature().cwiseAbs().maxCoeff() > S(0))
    throw ModelError("stacked_operators: the paper's operators have no joint armature; model '" +
                     model.name() + "' has some");
  const int n = model.n_links();
  const int N = model.nv();
  Workspace<S> ws(model);
  update_joint_frames(model, ws, q);  // ws.X[i] gives φ(k+1, k), ws.H[i] gives H*(k)

  // Paper block p = k − 1 (k = 1 … n, tip → base) is storage link i = n − 1 − p.
  auto link_of = [n](int p) { return n - 1 - p; };
  std::vector<int> dof(static_cast<size_t>(n));  // offset of β(k) in paper order
  for (int p = 0, off = 0; p < n; ++p) {
    dof[static_cast<size_t>(p)] = off;
    off += model.link(link_of(p)).joint.nv;
  }

  StackedOperators<S> op;
  op.n = n;
  op.dofs = N;
  op.joint_permutation = MatX<S>::Zero(N, N);
  op.E_phi = MatX<S>::Zero(6 * n, 6 * n);
  op.H = MatX<S>::Zero(N, 6 * n);
  op.M = MatX<S>::Zero(6 * n, 6 * n);
  for (int p = 0; p < n; ++p) {
    const Link<S>& l = model.link(link_of(p));
    const int r = l.joint.nv;
    const int d = dof[static_cast<size_t>(p)];
    op.joint_permutation.block(d, l.joint.iv, r, r).setIdentity();
    op.H.block(d, 6 * p, r, 6) = ws.H[link_of(p)].transpose();
    op.M.template block<6, 6>(6 * p, 6 * p) = l.M;
    // Eq. 19: E_φ(k+1, k) = φ(k+1, k), the map from link k to its inboard neighbour
    if (p + 1 < n) op.E_phi.template block<6, 6>(6 * (p + 1), 6 * p) = ws.X[link_of(p)].phi();
  }
  // Eq. 20: φ = (I − E_φ)⁻¹ = I + E_φ + … + E_φⁿ⁻¹
  op.phi = transition_operator(op.E_phi, n);

  // Eq. 21: V = φ* H* β; then a(k) by Eq. 14 and b(k) by Eq. 16, link by link
  const VecX<S> beta = op.joint_permutation * v;
  op.V = op.phi.transpose() * (op.H.transpose() * beta);
  op.a = VecX<S>::Zero(6 * n);
  op.b = VecX<S>::Zero(6 * n);
  for (int p = 0; p < n; ++p) {
    const int i = link_of(p);
    const Joint<S>& j = model.link(i).joint;
    const Vec6<S> V_parent =
        p + 1 < n ? Vec6<S>(op.V.template segment<6>(6 * (p + 1))) : Vec6<S>::Zero();  // V(n+1) = 0
    const Vec6<S> dV = op.H.block(dof[static_cast<size_t>(p)], 6 * p, j.nv, 6).transpose() *
                       beta.segment(dof[static_cast<size_t>(p)], j.nv);
    op.a.template segment<6>(6 * p) =
        coriolis_term(ws.X[i], V_parent, dV,
                      joint_matrix_rate_times_velocity(j, q.data() + j.iq, v.data() + j.iv));
    op.b.template segment<6>(6 * p) =
        model.link(i).inertia.gyroscopic_force(op.V.template segment<3>(6 * p));
  }

  op.R = MatX<S>::Zero(6 * n, 6 * n);
  op.P = MatX<S>::Zero(6 * n, 6 * n);
  op.D = MatX<S>::Zero(N, N);
  op.G = MatX<S>::Zero(6 * n, N);
  op.tau_bar = MatX<S>::Identity(6 * n, 6 * n);
  // tip-to-base (paper: k = 1 … n)
  for (int p = 0; p < n; ++p) {
    const int i = link_of(p);
    const int d = dof[static_cast<size_t>(p)];
    const int r = model.link(i).joint.nv;
    const Mat6<S>& Mk = model.link(i).M;
    auto R = op.R.template block<6, 6>(6 * p, 6 * p);
    auto P = op.P.template block<6, 6>(6 * p, 6 * p);
    if (p == 0) {
      // R(1) = P(1) = M(1): the tip link has no outboard links
      R = Mk;
      P = Mk;
    } else {
      const Mat6<S> phi_k = op.E_phi.template block<6, 6>(6 * p, 6 * (p - 1));  // φ(k, k−1)
      // Eq. 25: R(k) = φ(k, k−1) R(k−1) φ*(k, k−1) + M(k)
      R = phi_k * op.R.template block<6, 6>(6 * (p - 1), 6 * (p - 1)) * phi_k.transpose() + Mk;
      // Eq. 40: P(k) = φ(k, k−1) P(k−1) τ̄*(k−1) φ*(k, k−1) + M(k)
      P = phi_k * op.P.template block<6, 6>(6 * (p - 1), 6 * (p - 1)) *
              op.tau_bar.template block<6, 6>(6 * (p - 1), 6 * (p - 1)).transpose() *
              phi_k.transpose() +
          Mk;
    }
    const MatX<S> Hk = op.H.block(d, 6 * p, r, 6);
    // Eq. 32, 33: D(k) = H(k) P(k) H*(k),  G(k) = P(k) H*(k) D⁻¹(k)
    const MatX<S> Dk = Hk * P * Hk.transpose();
    const Eigen::LLT<MatX<S>> llt(Dk);
    if (llt.info() != Eigen::Success)
      throw NumericalError("stacked_operators: D(k) of joint '" + model.link(i).joint_name +
                           "' is not positive definite");
    op.D.block(d, d, r, r) = Dk;
    op.G.block(6 * p, d, 6, r) = llt.solve(Hk * P).transpose();  // D symmetric: (D⁻¹ H P)ᵀ
    // Eq. 39: τ̄(k) = I − G(k) H(k)
    op.tau_bar.template block<6, 6>(6 * p, 6 * p) -= op.G.block(6 * p, d, 6, r) * Hk;
  }
  // Eq. 54: K = E_φ G,  E_ψ = E_φ τ̄;  Eq. 55: ψ = (I − E_ψ)⁻¹
  op.K = op.E_phi * op.G;
  op.E_psi = op.E_phi * op.tau_bar;
  op.psi = transition_operator(op.E_psi, n);
  return op;
}

#define SOADYN_INSTANTIATE(S) \
  template StackedOperators<S> stacked_operators(const Chain<S>&, const VecIn<S>&, const VecIn<S>&);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
