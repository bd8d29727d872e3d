#include "core/workspace.hpp"

namespace soadyn {

template <typename S>
Workspace<S>::Workspace(const Chain<S>& model) {
  const std::size_t n = model.links().size();
  for (auto* v : {&X, &X_world}) v->resize(n);
  l_base.assign(n, Vec3<S>::Zero());
  for (auto* v : {&V, &alpha, &a, &b, &f, &y, &z, &zplus}) v->assign(n, Vec6<S>::Zero());
  for (auto* v : {&R, &P, &Pplus}) v->assign(n, Mat6<S>::Zero());
  for (const Link<S>& l : model.links()) {
    const int r = l.joint.nv;
    for (auto* v : {&H, &H_base, &G, &Z_minv}) v->emplace_back(JointMatrix<S>::Zero(6, r));
    for (auto* v : {&D, &Dinv, &Lambda_inv}) v->emplace_back(SmallMat<S>::Zero(r, r));
    nu.emplace_back(SmallVec<S>::Zero(r));
  }
  for (VecX<S>* v : {&zero_nv, &bias, &unit, &cg_r, &cg_z, &cg_p, &cg_Mp})
    *v = VecX<S>::Zero(model.nv());
}

template struct Workspace<float>;
template struct Workspace<double>;
template struct Workspace<long double>;

}  // namespace soadyn
