#include "core/cg_fd.hpp"

#include <sstream>

#include <Eigen/Cholesky>

#include "core/crb_inverse_dynamics.hpp"
#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/rnea.hpp"

namespace soadyn {

template <typename S>
void crb_diagonal_preconditioner(const Chain<S>& model, Workspace<S>& ws) {
  for (int i = 0; i < model.n_links(); ++i) {
    const Joint<S>& j = model.link(i).joint;
    // Λ(k) = H(k) R(k) H*(k) + armature = 𝔐(k, k) (Eq. 28)
    SmallMat<S> Lambda = ws.H[i].transpose() * ws.R[i] * ws.H[i];
    Lambda.diagonal() += model.armature().segment(j.iv, j.nv);
    const Eigen::LLT<SmallMat<S>> llt(Lambda);
    if (llt.info() != Eigen::Success || !Lambda.allFinite()) {
      std::ostringstream msg;
      msg << "joint '" << model.link(i).joint_name << "' (link '" << model.link(i).name
          << "'): preconditioner block H R H* is not positive definite";
      throw NumericalError(msg.str());
    }
    ws.Lambda_inv[i] = llt.solve(SmallMat<S>::Identity(j.nv, j.nv));
  }
}

namespace {

// 𝔐 p by the caller's product if one is given, else the one-thread CRB product.
template <typename S>
void mass_times(const Chain<S>& model, Workspace<S>& ws, MassProduct<S>* product, const VecIn<S>& p,
                VecOut<S> out) {
  if (product)
    product->mass_times(model, ws, p, out);
  else
    crb_mass_times(model, ws, p, out);
}

}  // namespace

template <typename S>
CgResult cg_solve(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& rhs, VecOut<S> qdd,
                  const CgOptions& options, MassProduct<S>* product) {
  const bool preconditioned = options.preconditioner == Preconditioner::kCrbDiagonal;
  const S tolerance = S(options.tolerance > 0 ? options.tolerance : default_cg_tolerance<S>());
  const int max_iterations =
      options.max_iterations > 0 ? options.max_iterations : default_cg_max_iterations(model.nv());
  VecX<S>& r = ws.cg_r;
  VecX<S>& z = ws.cg_z;
  VecX<S>& p = ws.cg_p;
  VecX<S>& Mp = ws.cg_Mp;

  CgResult result;
  const S rhs_norm = rhs.norm();
  // β̇_0 = 0, r_0 = T̄, p_0 = 0
  qdd.setZero();
  if (rhs_norm == S(0)) return result;
  const S target = tolerance * rhs_norm;
  r = rhs;
  p.setZero();
  S rz_previous = S(1);
  bool confirmed = false;  // r is the true residual of qdd
  for (int k = 1; k <= max_iterations; ++k) {
    if (r.norm() <= target) {
      // The updated r_k drifts from T̄ − 𝔐 β̇_k in finite precision: confirm with
      // the true residual, and carry on from it if it misses (residual replacement).
      mass_times(model, ws, product, qdd, Mp);
      r = rhs - Mp;
      confirmed = true;
      if (r.norm() <= target) break;
    }
    // solve r_{k−1} = Λ z_{k−1}
    if (preconditioned) {
      for (int i = 0; i < model.n_links(); ++i) {
        const Joint<S>& j = model.link(i).joint;
        z.segment(j.iv, j.nv) = ws.Lambda_inv[i] * r.segment(j.iv, j.nv);
      }
    } else {
      z = r;
    }
    // γ_k = z*_{k−1} r_{k−1} / z*_{k−2} r_{k−2}  (γ_1 = 0),  p_k = z_{k−1} + γ_k p_{k−1}
    const S rz = z.dot(r);
    const S gamma = k == 1 ? S(0) : rz / rz_previous;
    p = z + gamma * p;
    // 𝔐 p_k in O(N) by the CRB inverse dynamics (Eq. 29), R fixed
    mass_times(model, ws, product, p, Mp);
    const S pMp = p.dot(Mp);
    if (!(pMp > S(0))) break;  // 𝔐 not numerically positive definite along p
    // s_k = z*_{k−1} r_{k−1} / p*_k 𝔐 p_k,  β̇_k = β̇_{k−1} + s_k p_k,  r_k = r_{k−1} − s_k 𝔐 p_k
    const S s = rz / pMp;
    qdd += s * p;
    r -= s * Mp;
    rz_previous = rz;
    confirmed = false;
    result.iterations = k;
  }
  if (!confirmed) {
    mass_times(model, ws, product, qdd, Mp);
    r = rhs - Mp;
  }
  result.residual = static_cast<double>(r.norm() / rhs_norm);
  result.converged = r.norm() <= target;
  return result;
}

template <typename S>
CgResult cg_fd(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
               const VecIn<S>& tau, VecOut<S> qdd, const CgOptions& options,
               MassProduct<S>* product) {
  check_vector<S>(tau, model.nv(), "tau");
  check_size(qdd.size(), model.nv(), "qdd");
  // T̄ = T − 𝔆 (𝔆 with gravity: Newton–Euler with β̇ = 0)
  subtract_bias_force(model, ws, q, v, tau, ws.bias);
  // Eq. 25: R(k), fixed for every 𝔐 p of the iteration
  update_joint_frames(model, ws, q);
  composite_inertias(model, ws);
  if (options.preconditioner == Preconditioner::kCrbDiagonal)
    crb_diagonal_preconditioner(model, ws);
  return cg_solve(model, ws, ws.bias, qdd, options, product);
}

#define SOADYN_INSTANTIATE(S)                                                               \
  template void crb_diagonal_preconditioner(const Chain<S>&, Workspace<S>&);                \
  template CgResult cg_solve(const Chain<S>&, Workspace<S>&, const VecIn<S>&, VecOut<S>,    \
                             const CgOptions&, MassProduct<S>*);                            \
  template CgResult cg_fd(const Chain<S>&, Workspace<S>&, const VecIn<S>&, const VecIn<S>&, \
                          const VecIn<S>&, VecOut<S>, const CgOptions&, MassProduct<S>*);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
