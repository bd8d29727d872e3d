#include "core/cholesky_fd.hpp"

#include <Eigen/Cholesky>

#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/rnea.hpp"

namespace soadyn {

template <typename S>
void solve_mass_matrix(Workspace<S>& ws, const VecIn<S>& rhs, VecOut<S> qdd) {
  // factorised in place: no storage beyond ws.mass_matrix
  const Eigen::LLT<Eigen::Ref<MatX<S>>> llt(ws.mass_matrix);
  if (llt.info() != Eigen::Success)
    throw NumericalError("mass matrix is not numerically positive definite (Cholesky breakdown)");
  qdd = llt.solve(rhs);
}

template <typename S>
void cholesky_fd(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
                 const VecIn<S>& tau, VecOut<S> qdd) {
  check_vector<S>(tau, model.nv(), "tau");
  check_size(qdd.size(), model.nv(), "qdd");
  // 𝔆 (and gravity) by Newton–Euler with β̇ = 0; T̄ = T − 𝔆
  subtract_bias_force(model, ws, q, v, tau, ws.bias);
  crba(model, ws, q, ws.sized(ws.mass_matrix));
  // Eq. 22: 𝔐 β̇ = T̄
  solve_mass_matrix(ws, ws.bias, qdd);
}

#define SOADYN_INSTANTIATE(S)                                                                 \
  template void cholesky_fd(const Chain<S>&, Workspace<S>&, const VecIn<S>&, const VecIn<S>&, \
                            const VecIn<S>&, VecOut<S>);                                      \
  template void solve_mass_matrix(Workspace<S>&, const VecIn<S>&, VecOut<S>);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
