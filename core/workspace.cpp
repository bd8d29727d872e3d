#include "core/workspace.hpp"

namespace soadyn {

template <typename S>
Workspace<S>::Workspace(const Chain<S>& model)
    : X(model.links().size()),
      X_world(model.links().size()),
      V(model.links().size()),
      alpha(model.links().size()),
      a(model.links().size()),
      b(model.links().size()),
      f(model.links().size()),
      R(model.links().size()),
      P(model.links().size()),
      Pplus(model.links().size()),
      z(model.links().size()),
      zplus(model.links().size()),
      zero_nv(VecX<S>::Zero(model.nv())),
      bias(model.nv()),
      mass_matrix(model.nv(), model.nv()),
      llt(model.nv()),
      y(model.links().size()),
      unit(VecX<S>::Zero(model.nv())),
      cg_r(model.nv()),
      cg_z(model.nv()),
      cg_p(model.nv()),
      cg_Mp(model.nv()),
      factor(model.nv(), model.nv()),
      mass_matrix_inverse(model.nv(), model.nv()) {
  for (const Link<S>& l : model.links()) {
    const int r = l.joint.nv;
    H.emplace_back(JointMatrix<S>::Zero(6, r));
    G.emplace_back(JointMatrix<S>::Zero(6, r));
    Dinv.emplace_back(SmallMat<S>::Zero(r, r));
    nu.emplace_back(SmallVec<S>::Zero(r));
    D.emplace_back(SmallMat<S>::Zero(r, r));
    Z_minv.emplace_back(JointMatrix<S>::Zero(6, r));
    Lambda_inv.emplace_back(SmallMat<S>::Zero(r, r));
  }
}

template struct Workspace<float>;
template struct Workspace<double>;
template struct Workspace<long double>;

}  // namespace soadyn
