// The articulated-body forward dynamics kernel (Eq. 45, 46 and 61) on W lanes
// at once: the same recursions as core/aba.cpp, with gravity as the base
// acceleration α(n+1) = −g and the joint armature added to D(k).
//
// Storage index i = paper k = n − i (links base → tip). Per fast link (1-DOF
// joint, R = Rx(β) Rz(θ)) the kernel spends about 75 operations on the
// velocity step, 270 tip-to-base and 35 base-to-tip, plus one sin/cos and one
// division, per lane (simd/README.md). Allocates nothing: the records live in
// the caller's scratch (KernelCall::scratch).
//
// Arguments: in q (nq rows), v (nv), τ (nv); out β̇ (nv) and, if given, the
// accuracy check (1 row): per lane the smallest margin over the joints of
//   D(k) − tiny_ratio · Λ̂(k),  Λ̂(k) ≥ λmax(H R H*(k))
// (D(k) exact for 1-DOF joints, ≥ 1/tr D⁻¹(k) for the others; Λ̂ from the
// composite-body bound of kernel_model.hpp LinkConstants). A lane whose margin
// is not > 0 is flagged: its β̇ may be less accurate than the reference
// promises (or D(k) is not positive), and the caller redoes it on the checked
// reference (simd/README.md, "Accuracy check"). About 24 operations per link.
#pragma once

#include "simd/kernels/driver.hpp"
#include "simd/kernels/link_kernel.hpp"

namespace soadyn::simd::SOADYN_SIMD_NS {

// D(k) for a general joint: Cholesky of D = Hᵀ P H + armature per lane, then
// D⁻¹. A lane with a pivot ≤ 0 gets a NaN D⁻¹ (the square root of the pivot).
template <typename T>
void invert_joint_inertia(int nv, const T (&D)[6][6], T (&Dinv)[6][6]) {
  T L[6][6];
  T Linv[6][6];
  for (int j = 0; j < nv; ++j) {
    T d = D[j][j];
    for (int k = 0; k < j; ++k) d = d - L[j][k] * L[j][k];
    L[j][j] = LaneOps<T>::sqrt(d);
    const T inv = T(1) / L[j][j];
    for (int i = j + 1; i < nv; ++i) {
      T x = D[i][j];
      for (int k = 0; k < j; ++k) x = x - L[i][k] * L[j][k];
      L[i][j] = x * inv;
    }
  }
  // L⁻¹ (lower triangular), then D⁻¹ = L⁻ᵀ L⁻¹
  for (int j = 0; j < nv; ++j) {
    Linv[j][j] = T(1) / L[j][j];
    for (int i = j + 1; i < nv; ++i) {
      T x = T(0);
      for (int k = j; k < i; ++k) x = x + L[i][k] * Linv[k][j];
      Linv[i][j] = T(0) - x / L[i][i];
    }
  }
  for (int r = 0; r < nv; ++r)
    for (int c = r; c < nv; ++c) {
      T x = T(0);
      for (int k = c; k < nv; ++k) x = x + Linv[k][r] * Linv[k][c];
      Dinv[r][c] = x;
      Dinv[c][r] = x;
    }
}

// The joint part of the tip-to-base step for a 1-DOF joint with H*(k) = e_K
// (K = 2: revolute about z, K = 5: prismatic along z). P, z hold P(k), z(k) on
// entry and P⁺(k), z⁺(k) on return. Returns D(k).
template <int K, typename T>
SOADYN_SIMD_INLINE T one_dof_tip_to_base(const LinkConstants<ScalarOf<T>>& L, FastRecord<T>& rec,
                                         const T& tau, Sym6T<T>& P, Vec6T<T>& z) {
  // D(k) = H(k) P(k) H*(k) + armature: H* = e_K picks column K of P
  const Vec6T<T> U = column<K>(P);  // P(k) H*(k)
  const T D = component<K>(U) + T(L.armature[0]);
  const T Dinv = T(1) / D;
  // G(k) = P(k) H*(k) D⁻¹(k)
  const Vec6T<T> G{Dinv * U.ang, Dinv * U.lin};
  // ε(k) = T(k) − H(k) z(k),  ν(k) = D⁻¹(k) ε(k)
  const T eps = tau - component<K>(z);
  rec.G = G;
  rec.nu = Dinv * eps;
  // P⁺(k) = P(k) − G(k) H(k) P(k),  z⁺(k) = z(k) + G(k) ε(k)
  subtract_outer(P, G, U);
  z = z + Vec6T<T>{eps * G.ang, eps * G.lin};
  return D;
}

// The joint part of the tip-to-base step for a general link (kept out of
// line: its small dense arrays would otherwise crowd the fast path's
// registers). P, z hold P(k), z(k) on entry and P⁺(k), z⁺(k) on return.
// Returns a lower bound on λmin(D(k)) = 1 / λmax(D⁻¹(k)) (NaN if D(k) is not
// positive definite): with μ = tr D⁻¹ / r and σ² = ‖D⁻¹ − μ I‖²_F / r,
// λmax(D⁻¹) ≤ μ + σ √(r − 1) (Wolkowicz and Styan, Linear Algebra Appl. 29,
// 1980), exact for r = 1 and tight when one eigenvalue of D⁻¹ dominates —
// the case of a small λmin(D).
template <typename T>
[[gnu::noinline]] T general_joint_tip_to_base(const LinkConstants<ScalarOf<T>>& L,
                                              GeneralRecord<T>& rec,
                                              const BlockArgs<ScalarOf<T>>& io, Sym6T<T>& P,
                                              Vec6T<T>& z) {
  const int nv = L.nv;
  Vec6T<T> U[6];
  T D[6][6];
  T Dinv[6][6];
  // D(k) = H(k) P(k) H*(k) + armature
  for (int c = 0; c < nv; ++c) U[c] = P * rec.H[c];
  for (int r = 0; r < nv; ++r)
    for (int c = 0; c < nv; ++c) D[r][c] = dot(rec.H[r], U[c]);
  for (int r = 0; r < nv; ++r) D[r][r] = D[r][r] + T(L.armature[r]);
  invert_joint_inertia(nv, D, Dinv);
  // G(k) = P(k) H*(k) D⁻¹(k)
  for (int c = 0; c < nv; ++c) {
    Vec6T<T> g = zero_motion<T>();
    for (int k = 0; k < nv; ++k) g = g + Vec6T<T>{Dinv[k][c] * U[k].ang, Dinv[k][c] * U[k].lin};
    rec.G[c] = g;
  }
  // ε(k) = T(k) − H(k) z(k),  ν(k) = D⁻¹(k) ε(k)
  T eps[6];
  for (int r = 0; r < nv; ++r) eps[r] = load_row<T>(io.in[2], L.iv + r) - dot(rec.H[r], z);
  for (int r = 0; r < nv; ++r) {
    T x = T(0);
    for (int k = 0; k < nv; ++k) x = x + Dinv[r][k] * eps[k];
    rec.nu[r] = x;
  }
  // P⁺(k) = P(k) − G(k) H(k) P(k),  z⁺(k) = z(k) + G(k) ε(k)
  for (int c = 0; c < nv; ++c) {
    subtract_outer(P, rec.G[c], U[c]);
    z = z + Vec6T<T>{eps[c] * rec.G[c].ang, eps[c] * rec.G[c].lin};
  }
  T mean = Dinv[0][0];
  for (int r = 1; r < nv; ++r) mean = mean + Dinv[r][r];
  mean = mean / T(ScalarOf<T>(nv));
  T spread = T(0);  // ‖D⁻¹ − μ I‖²_F, a sum of squares
  for (int r = 0; r < nv; ++r)
    for (int c = 0; c < nv; ++c) {
      const T x = r == c ? Dinv[r][c] - mean : Dinv[r][c];
      spread = spread + x * x;
    }
  const T sigma = LaneOps<T>::sqrt(spread / T(ScalarOf<T>(nv)));
  return T(1) / (mean + sigma * T(std::sqrt(static_cast<ScalarOf<T>>(nv - 1))));
}

// What aba_block does with each link's transform and velocity V(k) as its
// first base-to-tip pass computes them: nothing (the frames variant,
// kernels/aba_frames_kernel.hpp, passes a FramesPass instead).
struct NoFrames {
  template <typename T>
  SOADYN_SIMD_INLINE void at_link(int, const LinkConstants<ScalarOf<T>>&, T*, const Vec6T<T>&) {}
  template <typename T>
  SOADYN_SIMD_INLINE void poses(T*) {}
};

// One block of W states. Returns the storage index of the most outboard link
// flagged in some lane, or −1. `frames.at_link(i, L, records, V)` is called
// after link i's velocity step, `frames.poses(records)` after the pass (the
// records then hold every φ(k+1, k)).
template <typename T, typename Frames = NoFrames>
int aba_block(const KernelModel<ScalarOf<T>>& model, T* records, const BlockArgs<ScalarOf<T>>& io,
              Frames&& frames = {}) {
  const int n = model.n_links;
  int flagged_link = -1;

  // base-to-tip (paper: k = n … 1), Eq. 17a, 14 and 16: V(k), a(k), b(k)
  Vec6T<T> V_parent = zero_motion<T>();  // V(n+1) = 0
  for (int i = 0; i < n; ++i) {
    const LinkConstants<ScalarOf<T>>& L = model.links[i];
    Vec6T<T> V;
    if (L.fast) {
      FastRecord<T>& rec = fast_record(records, L);
      fast_velocity_step(L, rec, load_row<T>(io.in[0], L.iq), load_row<T>(io.in[1], L.iv), V_parent,
                         V, rec.a, rec.b);
    } else {
      GeneralRecord<T>& rec = general_record(records, L);
      general_velocity_step(L, rec, io, V_parent, V, rec.a, rec.b);
    }
    frames.at_link(i, L, records, V);
    V_parent = V;
  }
  frames.poses(records);

  // tip-to-base (paper: k = 1 … n), Eq. 45 and 46a with the bias terms of Eq. 61
  Sym6T<T> P;  // P⁺(k−1) of the outboard link, then P(k), then P⁺(k), in place
  Vec6T<T> z = zero_motion<T>();  // likewise z⁺(k−1), z(k), z⁺(k)
  // The accuracy check: first and second moments s, w of the bodies outboard
  // of the joint about its origin (kernel_model.hpp), the lanes' smallest margin.
  Vec3T<T> s = {{T(0), T(0), T(0)}};
  T w = T(0);
  T worst_margin = T(1);
  for (int i = n - 1; i >= 0; --i) {
    const LinkConstants<ScalarOf<T>>& L = model.links[i];
    const bool fast = L.fast;
    const Vec6T<T>& a = fast ? fast_record(records, L).a : general_record(records, L).a;
    const Vec6T<T>& b = fast ? fast_record(records, L).b : general_record(records, L).b;
    // P(k) = φ(k, k−1) P⁺(k−1) φ*(k, k−1) + M(k)
    // z(k) = φ(k, k−1) z⁺(k−1) + P(k) a(k) + b(k)   (Eq. 61)
    if (i + 1 < n) {
      const LinkConstants<ScalarOf<T>>& child = model.links[i + 1];
      articulated_to_parent(child, records, P, z, b);
      add_rigid_inertia(L, P);
      moments_to_parent(child, records, s, w);
    } else {
      P = rigid_inertia<T>(L);
      z = b;
    }
    z = z + P * a;
    s = s + broadcast<T>(L.mc);
    w = w + T(L.second_moment);
    T D_lower;  // ≤ λmin(D(k))
    if (fast) {
      FastRecord<T>& rec = fast_record(records, L);
      const T tau = load_row<T>(io.in[2], L.iv);
      D_lower = L.joint == JointType::kRevolute ? one_dof_tip_to_base<2>(L, rec, tau, P, z)
                                                : one_dof_tip_to_base<5>(L, rec, tau, P, z);
    } else {
      // through copies, so that P and z themselves never need an address
      Sym6T<T> P_general = P;
      Vec6T<T> z_general = z;
      D_lower = general_joint_tip_to_base(L, general_record(records, L), io, P_general, z_general);
      P = P_general;
      z = z_general;
    }
    // Λ̂(k) = bound_w w + bound_constant ≥ λmax(H R H*(k)) (+ armature),
    // margin = D(k) − tiny_ratio Λ̂(k)
    const T lambda_bound = T(L.bound_w) * w + T(L.bound_constant);
    const T margin = D_lower - T(model.tiny_ratio) * lambda_bound;
    worst_margin = LaneOps<T>::min(worst_margin, margin);
    if (flagged_link < 0 && LaneOps<T>::any_not_positive(margin)) flagged_link = i;
  }
  if (io.out[1].data != nullptr) store_row<T>(io.out[1], 0, worst_margin);

  // base-to-tip (paper: k = n … 1), Eq. 46b with Eq. 61
  const Vec3T<T> g = broadcast<T>(model.gravity);
  Vec6T<T> alpha_parent{{{T(0), T(0), T(0)}},
                        {{T(0) - g[0], T(0) - g[1], T(0) - g[2]}}};  // α(n+1) = −g
  for (int i = 0; i < n; ++i) {
    const LinkConstants<ScalarOf<T>>& L = model.links[i];
    // α⁺(k) = φ*(k+1, k) α(k+1)
    Vec6T<T> alpha = motion_to_child(L, records, alpha_parent);
    if (L.fast) {
      const FastRecord<T>& rec = fast_record(records, L);
      // β̇(k) = ν(k) − G*(k) α⁺(k)
      const T qdd = rec.nu - dot(rec.G, alpha);
      store_row<T>(io.out[0], L.iv, qdd);
      // α(k) = α⁺(k) + H*(k) β̇(k) + a(k)
      alpha = alpha + rec.a;
      if (L.joint == JointType::kRevolute)
        alpha.ang[2] = alpha.ang[2] + qdd;
      else
        alpha.lin[2] = alpha.lin[2] + qdd;
    } else {
      const GeneralRecord<T>& rec = general_record(records, L);
      T qdd[6];
      for (int r = 0; r < L.nv; ++r) {
        qdd[r] = rec.nu[r] - dot(rec.G[r], alpha);
        store_row<T>(io.out[0], L.iv + r, qdd[r]);
      }
      alpha = alpha + rec.a;
      for (int r = 0; r < L.nv; ++r)
        alpha = alpha + Vec6T<T>{qdd[r] * rec.H[r].ang, qdd[r] * rec.H[r].lin};
    }
    alpha_parent = alpha;
  }
  return flagged_link;
}

// ABA over all lanes of `call` (full blocks, then a staged partial block).
template <typename T>
int aba_lanes(const KernelModel<ScalarOf<T>>& model, const KernelCall<ScalarOf<T>>& call) {
  return run_blocks<T>(model, call, [&](T* records, const BlockArgs<ScalarOf<T>>& io) {
    return aba_block<T>(model, records, io);
  });
}

}  // namespace soadyn::simd::SOADYN_SIMD_NS
