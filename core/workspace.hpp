// Per-call scratch memory for the reference algorithms, sized once from a
// model. One Workspace per thread; the algorithms never allocate once it
// exists (except the dense mass-matrix solvers' Eigen factorisations, which
// reuse their storage).
#pragma once

#include <functional>
#include <vector>

#include <Eigen/Cholesky>

#include "core/chain.hpp"

namespace soadyn {

// A Cholesky factorization used as scratch. Eigen 3.4's LLT leaves its
// status uninitialised until compute(), so copying an unused one reads an
// indeterminate enum (UBSan: "not a valid value for type
// 'ComputationInfo'"); a copy gets storage of the same size and no factor,
// and assignment keeps the target's own (it is scratch).
template <typename S>
struct ScratchLlt : Eigen::LLT<MatX<S>> {
  explicit ScratchLlt(Eigen::Index n) : Eigen::LLT<MatX<S>>(n), n_(n) {}
  ScratchLlt(const ScratchLlt& other) : ScratchLlt(other.n_) {}
  ScratchLlt& operator=(const ScratchLlt&) { return *this; }

 private:
  Eigen::Index n_;
};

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
  ScratchLlt<S> llt;
  // CRB inverse dynamics (Eq. 29): the correction force y(k).
  std::vector<Vec6<S>> y;
  // Innovations factorization (Eq. 45, 54): D(k) = H P H*.
  std::vector<SmallMat<S>> D;
  // 𝔐⁻¹ in O(N²) (Lemma 6, core/minv.hpp): the row factors Z*(k), 6 × r_v.
  std::vector<JointMatrix<S>> Z_minv;
  // Preconditioned CG (Eq. 30): the blocks Λ⁻¹(k) = [H(k) R(k) H*(k)]⁻¹.
  std::vector<SmallMat<S>> Lambda_inv;
  // Joint-space vectors of the O(N²) methods: a unit acceleration e_c (the
  // mass-matrix columns of Eq. 23) and the CG iterates r, z, p, 𝔐 p.
  VecX<S> unit, cg_r, cg_z, cg_p, cg_Mp;
  // When set, CG takes its products 𝔐 p from here instead of the one-thread
  // crb_mass_times (the two-thread CRB product of parallel/two_thread_crb.hpp).
  std::function<void(const VecIn<S>& p, VecOut<S> out)> mass_product;
  // The triangular factor [I + HφK] (Lemma 4) and 𝔐⁻¹ (Lemma 6).
  MatX<S> factor, mass_matrix_inverse;
};

}  // namespace soadyn
