// Per-call scratch memory for the reference algorithms, one Workspace per
// thread, made once from a model.
//
// The per-link records of the O(n) recursions (kinematics, Newton–Euler,
// composite and articulated-body inertias, each family's own block below) are
// sized at construction, so ABA, RNEA, CRB and CG allocate nothing. The dense
// 𝔑 × 𝔑 matrices of the O(𝔑²) and O(𝔑³) methods are sized by the first call
// that needs them (sized()): a workspace that only ever runs ABA never holds
// them, and copying a fresh workspace copies no dense storage. After their
// first call those methods allocate nothing either (Eigen reuses the storage;
// the dense Cholesky factorises in place). A Workspace holds data only — what
// an algorithm does with it (e.g. whose product 𝔐p CG uses) is passed to the
// algorithm, never stored here.
#pragma once

#include <vector>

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
  // Composite-body inertias R(k) (Eq. 25); the CRB inverse dynamics' (Eq. 29)
  // correction force y(k); the preconditioner blocks of PCG (Eq. 30)
  // Λ⁻¹(k) = [H(k) R(k) H*(k)]⁻¹.
  std::vector<Mat6<S>> R;
  std::vector<Vec6<S>> y;
  std::vector<SmallMat<S>> Lambda_inv;
  // CRB mass matrix (core/crba.cpp): H*(k) and l(k+1, k) (the offset of link i
  // from link i−1) in the base frame's axes.
  std::vector<JointMatrix<S>> H_base;
  std::vector<Vec3<S>> l_base;
  // Articulated-body quantities (Eq. 45, 46, 61): P, P⁺, z, z⁺, D(k) = H P H*,
  // D⁻¹, G, ν; and the row factors Z*(k), 6 × r_v, of 𝔐⁻¹ (Lemma 6,
  // core/minv.hpp).
  std::vector<Mat6<S>> P, Pplus;
  std::vector<Vec6<S>> z, zplus;
  std::vector<SmallMat<S>> D, Dinv;
  std::vector<JointMatrix<S>> G, Z_minv;
  std::vector<SmallVec<S>> nu;
  // Joint-space vectors (𝔑 each): zeros, the bias 𝔆 or T − 𝔆, a unit
  // acceleration e_c (the mass-matrix columns of Eq. 23) and the CG iterates
  // r, z, p, 𝔐 p.
  VecX<S> zero_nv, bias, unit, cg_r, cg_z, cg_p, cg_Mp;
  // Dense 𝔑 × 𝔑 scratch, empty until sized(): 𝔐 (Eq. 22, 23, 28), the
  // triangular factor [I + HφK] (Lemma 4) and 𝔐⁻¹ (Lemma 6).
  MatX<S> mass_matrix, factor, mass_matrix_inverse;

  // One of the dense matrices above, sized 𝔑 × 𝔑 (allocates on first use only).
  MatX<S>& sized(MatX<S>& dense) {
    dense.resize(bias.size(), bias.size());
    return dense;
  }
};

}  // namespace soadyn
