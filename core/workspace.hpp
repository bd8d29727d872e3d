// Per-call scratch memory for the reference algorithms, sized once from a
// model. One Workspace per thread; the algorithms never allocate once it
// exists (except the dense mass-matrix solvers' Eigen factorisations, which
// reuse their storage).
#pragma once

#include <vector>

#include <Eigen/Cholesky>

#include "core/chain.hpp"

namespace soadyn {

template <typename S>
struct Workspace {
  explicit Workspace(const Chain<S>& model);

  // Kinematics (core/kinematics.hpp), storage order base → tip.
  std::vector<Transform<S>> X;        // link i in link i−1 (φ(k+1, k) of the paper)
  std::vector<Transform<S>> X_world;  // link i in the base frame
  std::vector<JointMatrix<S>> H;      // H*(k), link frame
  // Newton–Euler (Eq. 17).
  std::vector<Vec6<S>> V, alpha, a, b, f;
  // Composite-body inertias R(k) (Eq. 25).
  std::vector<Mat6<S>> R;
  // Articulated-body quantities (Eq. 45, 46, 61).
  std::vector<Mat6<S>> P, Pplus;
  std::vector<Vec6<S>> z, zplus;
  std::vector<SmallMat<S>> Dinv;
  std::vector<JointMatrix<S>> G;
  std::vector<SmallVec<S>> nu;
  // Joint-space scratch.
  VecX<S> zero_nv, bias;
  MatX<S> mass_matrix;
  Eigen::LLT<MatX<S>> llt;
};

}  // namespace soadyn
