#include "core/mass_matrix.hpp"

#include <string>

#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/kinematics.hpp"

namespace soadyn {

namespace {

template <typename S>
void check_mass_matrix_shape(const Chain<S>& model, const MatOut<S>& mass_matrix) {
  if (mass_matrix.rows() != model.nv() || mass_matrix.cols() != model.nv())
    throw InputError("mass_matrix must be " + std::to_string(model.nv()) + " x " +
                     std::to_string(model.nv()));
}

}  // namespace

template <typename S>
void rest_inverse_dynamics(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& qdd, int first,
                           VecOut<S> tau) {
  const int n = model.n_links();
  // base-to-tip (paper: k = n − first … 1), Eq. 17a with a(k) = 0
  Vec6<S> alpha_parent = Vec6<S>::Zero();  // the sub-chain's base is at rest
  for (int i = first; i < n; ++i) {
    const Joint<S>& j = model.link(i).joint;
    // α(k) = φ*(k+1, k) α(k+1) + H*(k) β̇(k)
    ws.alpha[i] = ws.X[i].motion_to_child(alpha_parent) + ws.H[i] * qdd.segment(j.iv, j.nv);
    alpha_parent = ws.alpha[i];
  }
  // tip-to-base (paper: k = 1 … n − first), Eq. 17b with b(k) = 0
  for (int i = n - 1; i >= first; --i) {
    const Joint<S>& j = model.link(i).joint;
    // f(k) = φ(k, k−1) f(k−1) + M(k) α(k)
    ws.f[i] = model.link(i).M * ws.alpha[i];
    if (i + 1 < n) ws.f[i] += ws.X[i + 1].force_to_parent(ws.f[i + 1]);
    // T̄(k) = H(k) f(k) + armature·β̇(k)
    tau.segment(j.iv, j.nv) =
        ws.H[i].transpose() * ws.f[i] +
        model.armature().segment(j.iv, j.nv).cwiseProduct(qdd.segment(j.iv, j.nv));
  }
}

template <typename S>
void mass_matrix_direct(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                        MatOut<S> mass_matrix) {
  check_vector<S>(q, model.nq(), "q");
  check_mass_matrix_shape(model, mass_matrix);
  update_joint_frames(model, ws, q);
  for (int c = 0; c < model.nv(); ++c) {
    // Eq. 23: β̇ = e_c,  𝔐(:, c) = T̄(e_c)
    ws.unit[c] = S(1);
    rest_inverse_dynamics(model, ws, ws.unit, 0, mass_matrix.col(c));
    ws.unit[c] = S(0);
  }
}

template <typename S>
void mass_matrix_symmetric(const Chain<S>& model, Workspace<S>& ws, const VecIn<S>& q,
                           MatOut<S> mass_matrix) {
  check_vector<S>(q, model.nq(), "q");
  check_mass_matrix_shape(model, mass_matrix);
  update_joint_frames(model, ws, q);
  for (int i = 0; i < model.n_links(); ++i) {
    const Joint<S>& j = model.link(i).joint;
    for (int c = j.iv; c < j.iv + j.nv; ++c) {
      // β̇ = e_c moves only the links outboard of joint i: the sub-chain i … n−1
      // gives 𝔐(r, c) for the rows r ≥ iv of its joints (the paper's upper triangle).
      ws.unit[c] = S(1);
      rest_inverse_dynamics(model, ws, ws.unit, i, mass_matrix.col(c));
      ws.unit[c] = S(0);
      // 𝔐(r, c) = 𝔐(c, r) for the inboard rows r < iv, computed with column r.
      mass_matrix.col(c).head(j.iv) = mass_matrix.row(c).head(j.iv).transpose();
    }
  }
}

std::string_view mass_matrix_method_name(MassMatrixMethod method) {
  switch (method) {
    case MassMatrixMethod::kCrb: return "crb";
    case MassMatrixMethod::kDirect: return "direct";
    case MassMatrixMethod::kSymmetric: return "symmetric";
  }
  return "?";
}

const std::vector<MassMatrixMethod>& all_mass_matrix_methods() {
  static const std::vector<MassMatrixMethod> methods = {
      MassMatrixMethod::kCrb, MassMatrixMethod::kDirect, MassMatrixMethod::kSymmetric};
  return methods;
}

MassMatrixMethod parse_mass_matrix_method(std::string_view name) {
  std::string known;
  for (MassMatrixMethod m : all_mass_matrix_methods()) {
    if (mass_matrix_method_name(m) == name) return m;
    known += (known.empty() ? "" : "|") + std::string(mass_matrix_method_name(m));
  }
  throw InputError("unknown mass matrix method '" + std::string(name) + "' (expected " + known +
                   ")");
}

template <typename S>
void compute_mass_matrix(MassMatrixMethod method, const Chain<S>& model, Workspace<S>& ws,
                         const VecIn<S>& q, MatOut<S> mass_matrix) {
  switch (method) {
    case MassMatrixMethod::kCrb: crba(model, ws, q, mass_matrix); return;
    case MassMatrixMethod::kDirect: mass_matrix_direct(model, ws, q, mass_matrix); return;
    case MassMatrixMethod::kSymmetric: mass_matrix_symmetric(model, ws, q, mass_matrix); return;
  }
}

#define SOADYN_INSTANTIATE(S)                                                                      \
  template void rest_inverse_dynamics(const Chain<S>&, Workspace<S>&, const VecIn<S>&, int,        \
                                      VecOut<S>);                                                  \
  template void mass_matrix_direct(const Chain<S>&, Workspace<S>&, const VecIn<S>&, MatOut<S>);    \
  template void mass_matrix_symmetric(const Chain<S>&, Workspace<S>&, const VecIn<S>&, MatOut<S>); \
  template void compute_mass_matrix(MassMatrixMethod, const Chain<S>&, Workspace<S>&,              \
                                    const VecIn<S>&, MatOut<S>);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
