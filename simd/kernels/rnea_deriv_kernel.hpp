// The derivatives of Newton–Euler inverse dynamics (Eq. 17) on W lanes at
// once: T, ∂T/∂θ (tangent space), ∂T/∂β and ∂T/∂β̇ = 𝔐, by the recursions of
// docs/derivatives.md with every quantity in ONE set of axes, the base's (as
// Carpentier and Mansard do in the world frame, RSS 2018), each link's taken
// about its own origin O_k: moving a quantity between links is then a shift
// by their offset (one cross product, no rotation), composite inertias add
// after that shift, and the O(n²) part is two shifts and 6-vector dot products
// per pair of joints. The origins stay at the links so that no product cancels
// digits against a lever arm to a far origin. Gravity is the base acceleration
// A(n+1) = [0; −g]. Storage index i = paper k = n − i; r(k) = O_k − O_{k+1},
// in the base's axes.
//
// base-to-tip (paper: k = n … 1), per link its rotation R(k) = R(k+1) R(k+1, k),
// the joint columns J(k) = R(k) H*(k), V⁺ = [ω; v + ω × r] of V(k+1), A⁺ of A(k+1), and
//   Ḣ(k) = V⁺ × J(k),  Ḧ(k) = A⁺ × J(k) + V⁺ × Ḣ(k),
//   V(k) = V⁺ + J β(k),  A(k) = A⁺ + J β̇(k) + Ḣ(k) β(k)              (Eq. 17a)
//   Γ(k) = Ḣ(k) + V(k) × J(k) = 2 Ḣ(k) + (J β(k)) × J(k),
// and link k's own M(k), f(k) = M A + V ×* M V and B(k);
// tip-to-base (paper: k = 1 … n): T(k) = J(k)ᵀ f(k) (Eq. 17b), then per joint b
// the blocks R J, Bᵀ J, R Ḧ + B Ḣ (+ J ×* f) and R Γ + B J give the rows and
// columns of joint b against every joint a inboard of it: with J(a) moved to
// O_b and R J moved to O_a (one shift each by O_b − O_a), one dot product per
// entry; f(k), R(k) (Eq. 25) and B(k) are shifted by r(k) and added into the
// parent's.
//
// B(k) = V ×* M − M V× + (M V)⊼ annihilates pure translations: it is
// [[S − k̃, 0], [−2 g̃, 0]] with (k; g) = M V and S symmetric (12 numbers,
// not 36; velocity_inertia below), and shifts as S' = S + 2 (r·g) 1 − (g rᵀ +
// r gᵀ), k' = k + r × g.
//
// The universal joint (whose H*(k) varies with θ) is not handled: the public
// call refuses such models (simd/batch_derivatives.hpp). Cost: O(n) 3 × 3
// work per link and, per pair of joints, two shifts and five dot products
// (half of them 3-vector ones on the fast path); measured in instructions per
// Panda state in docs/derivatives.md.
//
// Arguments: in θ (nq rows), β (nv), β̇ (nv); out T (nv rows), ∂T/∂θ and
// ∂T/∂β (nv² rows each, row r · nv + c holds ∂T(r)/∂x(c)), and 𝔐 (nv² rows);
// T and 𝔐 may have no data (not written). Allocates nothing: past the link records and
// the staged rows, the scratch holds rnea_deriv_slots(model) lane values of
// per-link derivative records. Always returns −1 (divides by nothing).
#pragma once

#include <type_traits>

#include "simd/kernels/driver.hpp"
#include "simd/kernels/link_kernel.hpp"
#include "simd/kernels/rnea_deriv_slots.hpp"

namespace soadyn::simd::SOADYN_SIMD_NS {

// A link frame in the base frame: x_base = R x + p.
template <typename T>
struct BasePose {
  Mat3T<T> R;
  Vec3T<T> p;
};

// A spatial inertia about a link's origin in the base's axes, M = [[I, h̃],
// [−h̃, m 1]] (Eq. 10 with the first moment h = m c).
template <typename T>
struct Inertia {
  Sym3T<T> I;
  Vec3T<T> h;
  T m;
};

// B = [[S − k̃, 0], [−2 g̃, 0]] (S symmetric), about a link's origin.
template <typename T>
struct VelocityInertia {
  Sym3T<T> S;
  Vec3T<T> k, g;
};

// The derivative records: per link, then per degree of freedom.
template <typename T>
struct DerivLinkRecord {
  BasePose<T> X;         // R(k), O_k
  Vec6T<T> V, A, f;      // V(k), A(k), f(k)
  Inertia<T> R;          // R(k), composite
  VelocityInertia<T> B;  // B(k), composite
};

template <typename T>
struct DerivJointColumns {
  Vec6T<T> J, H_dot, H_ddot, Gamma;  // J(k), Ḣ(k), Ḧ(k), Γ(k): one column each
};

// Lane values of the derivative records of a model.
template <typename S>
int rnea_deriv_slots(const KernelModel<S>& model) {
  return kRneaDerivLinkSlots * model.n_links + kRneaDerivColumnSlots * model.nv;
}

// The records of link i, its columns after them.
template <typename T>
SOADYN_SIMD_INLINE DerivLinkRecord<T>& deriv_link(T* deriv, int i,
                                                  const LinkConstants<ScalarOf<T>>& L) {
  static_assert(sizeof(DerivLinkRecord<T>) == kRneaDerivLinkSlots * sizeof(T));
  return *reinterpret_cast<DerivLinkRecord<T>*>(deriv + kRneaDerivLinkSlots * i +
                                                kRneaDerivColumnSlots * L.iv);
}

template <typename T>
SOADYN_SIMD_INLINE DerivJointColumns<T>* deriv_columns(T* deriv, int i,
                                                       const LinkConstants<ScalarOf<T>>& L) {
  static_assert(sizeof(DerivJointColumns<T>) == kRneaDerivColumnSlots * sizeof(T));
  return reinterpret_cast<DerivJointColumns<T>*>(&deriv_link(deriv, i, L) + 1);
}

// Design constraint of issue 16: the recursions go through the parent
// relation, today parent(i) = i − 1 (−1: the base).
SOADYN_SIMD_INLINE int parent_of(int i) {
  return i - 1;
}

// ---- spatial algebra the derivatives add ----------------------------------

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> scaled(const T& k, const Vec6T<T>& x) {
  return {k * x.ang, k * x.lin};
}

// V × u, the motion cross product: [ω × u_ω; v × u_ω + ω × u_v].
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> motion_cross(const Vec6T<T>& V, const Vec6T<T>& u) {
  return {cross(V.ang, u.ang), cross(V.lin, u.ang) + cross(V.ang, u.lin)};
}

// V ×* f, the force cross product: [ω × N + v × F; ω × F].
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> force_cross(const Vec6T<T>& V, const Vec6T<T>& f) {
  return {cross(V.ang, f.ang) + cross(V.lin, f.lin), cross(V.ang, f.lin)};
}

// S x for a symmetric 3 × 3 (9 operations).
template <typename T>
SOADYN_SIMD_INLINE Vec3T<T> operator*(const Sym3T<T>& S, const Vec3T<T>& x) {
  Vec3T<T> y;
  SOADYN_SIMD_UNROLL
  for (int r = 0; r < 3; ++r) y[r] = S(r, 0) * x[0] + S(r, 1) * x[1] + S(r, 2) * x[2];
  return y;
}

// M x = [I x_ω + h × x_v; m x_v − h × x_ω] (27 operations).
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> operator*(const Inertia<T>& M, const Vec6T<T>& x) {
  return {M.I * x.ang + cross(M.h, x.lin), M.m * x.lin - cross(M.h, x.ang)};
}

// B x = [S x_ω + x_ω × k; 2 x_ω × g] (24 operations).
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> operator*(const VelocityInertia<T>& B, const Vec6T<T>& x) {
  return {B.S * x.ang + cross(x.ang, B.k), T(2) * cross(x.ang, B.g)};
}

// Bᵀ x = [S x_ω + k × x_ω + 2 g × x_v; 0]: the angular part (24 operations).
template <typename T>
SOADYN_SIMD_INLINE Vec3T<T> transpose_times(const VelocityInertia<T>& B, const Vec6T<T>& x) {
  return B.S * x.ang + cross(B.k, x.ang) + T(2) * cross(B.g, x.lin);
}

template <typename T>
SOADYN_SIMD_INLINE void add_to(Sym3T<T>& P, const Sym3T<T>& X) {
  SOADYN_SIMD_UNROLL
  for (int k = 0; k < 6; ++k) P.s[k] = P.s[k] + X.s[k];
}

// ---- poses, shifts and inertias -----------------------------------------------

// X(k) = X(k+1) φ(k+1, k) for a fast link: R = R⁺ Rx(β) Rz(θ) by turning
// pairs of columns (24 operations); the offset r = R⁺ p(k+1, k) of O_k from
// O_{k+1}, in the base's axes, and p = p⁺ + r.
template <typename T>
SOADYN_SIMD_INLINE void fast_pose(const BasePose<T>& P, const LinkConstants<ScalarOf<T>>& L,
                                  const FastRecord<T>& rec, BasePose<T>& W, Vec3T<T>& r) {
  const FastFrame<T> X = fast_frame(L, rec);
  SOADYN_SIMD_UNROLL
  for (int i = 0; i < 3; ++i) {
    const T c1 = X.rx.c * P.R.m[i][1] + X.rx.s * P.R.m[i][2];
    W.R.m[i][2] = X.rx.c * P.R.m[i][2] - X.rx.s * P.R.m[i][1];
    W.R.m[i][0] = X.rz.c * P.R.m[i][0] + X.rz.s * c1;
    W.R.m[i][1] = X.rz.c * c1 - X.rz.s * P.R.m[i][0];
  }
  r = rotate(P.R, X.p);
  W.p = P.p + r;
}

// The same for a general link's full R and p (36 operations).
template <typename T>
SOADYN_SIMD_INLINE void general_pose(const BasePose<T>& P, const GeneralRecord<T>& rec,
                                     BasePose<T>& W, Vec3T<T>& r) {
  W.R = P.R * rec.R;
  r = rotate(P.R, rec.p);
  W.p = P.p + r;
}

// A motion vector moved to the point r from its origin: [ω; v + ω × r].
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> shift_motion(const Vec6T<T>& u, const Vec3T<T>& r) {
  return {u.ang, u.lin + cross(u.ang, r)};
}

// A force moved to the point −r from its origin: [N + r × F; F].
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> shift_force(const Vec6T<T>& f, const Vec3T<T>& r) {
  return {f.ang + cross(r, f.lin), f.lin};
}

// P ← P + 2 (r·q) 1 − (q rᵀ + r qᵀ), the shift of a second moment (15 operations).
template <typename T>
SOADYN_SIMD_INLINE void add_shift(Sym3T<T>& P, const Vec3T<T>& r, const Vec3T<T>& q) {
  const T rq2 = T(2) * dot(r, q);
  SOADYN_SIMD_UNROLL
  for (int i = 0; i < 3; ++i) {
    SOADYN_SIMD_UNROLL
    for (int j = i; j < 3; ++j) P(i, j) = P(i, j) - (q[i] * r[j] + r[i] * q[j]);
    P(i, i) = P(i, i) + rq2;
  }
}

// P ← P + X* M X⁻¹, M moved to the point −r from its origin (Eq. 3 without
// rotation, ≈ 30 operations): h' = h + m r and, with q = h + m r / 2,
// I' = I + 2 (r·q) 1 − (q rᵀ + r qᵀ).
template <typename T>
SOADYN_SIMD_INLINE void add_shifted(Inertia<T>& P, const Inertia<T>& M, const Vec3T<T>& r) {
  Sym3T<T> I = M.I;
  add_shift(I, r, M.h + (T(0.5) * M.m) * r);
  add_to(P.I, I);
  P.h = P.h + M.h + M.m * r;
  P.m = P.m + M.m;
}

// P ← P + X* B X⁻¹, B moved to the point −r (≈ 25 operations):
// S' = S + 2 (r·g) 1 − (g rᵀ + r gᵀ),  k' = k + r × g,  g' = g.
template <typename T>
SOADYN_SIMD_INLINE void add_shifted(VelocityInertia<T>& P, const VelocityInertia<T>& B,
                                    const Vec3T<T>& r) {
  Sym3T<T> S = B.S;
  add_shift(S, r, B.g);
  add_to(P.S, S);
  P.k = P.k + B.k + cross(r, B.g);
  P.g = P.g + B.g;
}

// M(k) about O_k in the base's axes: I = R 𝔍(O) Rᵀ, h = R m c (54 operations).
template <typename T>
SOADYN_SIMD_INLINE Inertia<T> link_inertia(const LinkConstants<ScalarOf<T>>& L, const Mat3T<T>& R) {
  Sym3T<T> I_O;
  SOADYN_SIMD_UNROLL
  for (int k = 0; k < 6; ++k) I_O.s[k] = T(L.I_O[k]);
  return {rotate_symmetric(R, I_O), rotate(R, broadcast<T>(L.mc)), T(L.mass)};
}

// B(k) of one link (core/inverse_dynamics_derivatives.cpp, velocity_inertia):
//   B u = V ×* M u − M (V × u) + u ×* M V
// in closed form (≈ 45 operations): with M V = (k; g),
//   B = [[S − k̃, 0], [−2 g̃, 0]],  S = W + Wᵀ − (h vᵀ + v hᵀ) + 2 (v·h) 1,  W = ω̃ I.
template <typename T>
SOADYN_SIMD_INLINE void velocity_inertia(const Inertia<T>& M, const Vec6T<T>& V, const Vec6T<T>& MV,
                                         VelocityInertia<T>& B) {
  Mat3T<T> W;  // column c: ω × I(:, c)
  SOADYN_SIMD_UNROLL
  for (int c = 0; c < 3; ++c) {
    const Vec3T<T> w = cross(V.ang, Vec3T<T>{{M.I(0, c), M.I(1, c), M.I(2, c)}});
    SOADYN_SIMD_UNROLL
    for (int r = 0; r < 3; ++r) W.m[r][c] = w[r];
  }
  Sym3T<T> S;
  SOADYN_SIMD_UNROLL
  for (int r = 0; r < 3; ++r) {
    SOADYN_SIMD_UNROLL
    for (int c = r; c < 3; ++c) S(r, c) = W.m[r][c] + W.m[c][r];
  }
  add_shift(S, V.lin, M.h);
  // lane by lane: GCC (12) compiled the aggregate copies into 16-byte pieces
  // through the stack, ≈ 0.1 k instructions a Panda state
  SOADYN_SIMD_UNROLL
  for (int k = 0; k < 6; ++k) B.S.s[k] = S.s[k];
  SOADYN_SIMD_UNROLL
  for (int k = 0; k < 3; ++k) {
    B.k[k] = MV.ang[k];
    B.g[k] = MV.lin[k];
  }
}

// ---- products with the joint columns ---------------------------------------------

// A fast link's column is J = [z; 0] (revolute) or [0; z] (prismatic): the
// products below skip its zero half; a general link's columns are full.
enum class ColumnKind { kAngular, kLinear, kGeneral };

template <typename S>
SOADYN_SIMD_INLINE ColumnKind column_kind(const LinkConstants<S>& L) {
  if (!L.fast) return ColumnKind::kGeneral;
  return L.joint == JointType::kRevolute ? ColumnKind::kAngular : ColumnKind::kLinear;
}

// fn(kind) with the link's ColumnKind as a compile-time constant, so that the
// fast path's products and its one-DOF loops fold.
template <typename S, typename Fn>
SOADYN_SIMD_INLINE void with_column_kind(const LinkConstants<S>& L, Fn&& fn) {
  switch (column_kind(L)) {
    case ColumnKind::kAngular:
      fn(std::integral_constant<ColumnKind, ColumnKind::kAngular>{});
      break;
    case ColumnKind::kLinear: fn(std::integral_constant<ColumnKind, ColumnKind::kLinear>{}); break;
    case ColumnKind::kGeneral:
      fn(std::integral_constant<ColumnKind, ColumnKind::kGeneral>{});
      break;
  }
}

// Jᵀ f
template <typename T>
SOADYN_SIMD_INLINE T joint_dot(ColumnKind kind, const Vec6T<T>& J, const Vec6T<T>& f) {
  if (kind == ColumnKind::kAngular) return dot(J.ang, f.ang);
  if (kind == ColumnKind::kLinear) return dot(J.lin, f.lin);
  return dot(J, f);
}

// V × J = [ω × J_ω; v × J_ω + ω × J_v]
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> cross_joint(ColumnKind kind, const Vec6T<T>& V, const Vec6T<T>& J) {
  if (kind == ColumnKind::kAngular) return {cross(V.ang, J.ang), cross(V.lin, J.ang)};
  if (kind == ColumnKind::kLinear) return {{{T(0), T(0), T(0)}}, cross(V.ang, J.lin)};
  return motion_cross(V, J);
}

// J ×* f = [J_ω × N + J_v × F; J_ω × F]
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> joint_cross_force(ColumnKind kind, const Vec6T<T>& J,
                                              const Vec6T<T>& f) {
  if (kind == ColumnKind::kAngular) return {cross(J.ang, f.ang), cross(J.ang, f.lin)};
  if (kind == ColumnKind::kLinear) return {cross(J.lin, f.lin), {{T(0), T(0), T(0)}}};
  return force_cross(J, f);
}

// M J
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> times_joint(ColumnKind kind, const Inertia<T>& M, const Vec6T<T>& J) {
  if (kind == ColumnKind::kAngular) return {M.I * J.ang, cross(J.ang, M.h)};
  if (kind == ColumnKind::kLinear) return {cross(M.h, J.lin), M.m * J.lin};
  return M * J;
}

// B J (B annihilates pure translations) and the angular part of Bᵀ J
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> times_joint(ColumnKind kind, const VelocityInertia<T>& B,
                                        const Vec6T<T>& J) {
  if (kind == ColumnKind::kLinear) return zero_motion<T>();
  return B * J;
}

template <typename T>
SOADYN_SIMD_INLINE Vec3T<T> transpose_times_joint(ColumnKind kind, const VelocityInertia<T>& B,
                                                  const Vec6T<T>& J) {
  if (kind == ColumnKind::kAngular) return B.S * J.ang + cross(B.k, J.ang);
  if (kind == ColumnKind::kLinear) return T(2) * cross(B.g, J.lin);
  return transpose_times(B, J);
}

// One block of W states; always returns −1.
template <typename T>
int rnea_deriv_block(const KernelModel<ScalarOf<T>>& model, T* records, T* deriv,
                     const BlockArgs<ScalarOf<T>>& io) {
  using S = ScalarOf<T>;
  const int n = model.n_links;
  const KernelArg<S>& tau_arg = io.out[0];
  const KernelArg<S>& dq_arg = io.out[1];
  const KernelArg<S>& dv_arg = io.out[2];
  const KernelArg<S>& mass_arg = io.out[3];
  const bool with_tau = tau_arg.data != nullptr;
  const Vec3T<T> g = broadcast<T>(model.gravity);
  const Vec6T<T> base_acceleration{{{T(0), T(0), T(0)}},
                                   {{T(0) - g[0], T(0) - g[1], T(0) - g[2]}}};  // A(n+1) = −g
  const BasePose<T> base_pose{{{{T(1), T(0), T(0)}, {T(0), T(1), T(0)}, {T(0), T(0), T(1)}}},
                              {{T(0), T(0), T(0)}}};

  // base-to-tip (paper: k = n … 1)
  for (int i = 0; i < n; ++i)
    with_column_kind(model.links[i], [&](auto kind_constant) {
      constexpr ColumnKind kind = decltype(kind_constant)::value;
      const LinkConstants<S>& L = model.links[i];
      const int r_v = kind == ColumnKind::kGeneral ? L.nv : 1;
      const int p = parent_of(i);
      const DerivLinkRecord<T>* dp = p >= 0 ? &deriv_link(deriv, p, model.links[p]) : nullptr;
      DerivLinkRecord<T>& d = deriv_link(deriv, i, L);
      DerivJointColumns<T>* cols = deriv_columns(deriv, i, L);
      // X(k), the offset r of O_k from O_{k+1} and J(k) = R(k) H*(k)
      Vec3T<T> r;
      if constexpr (kind != ColumnKind::kGeneral) {
        FastRecord<T>& rec = fast_record(records, L);
        fast_frame_step(L, rec, load_row<T>(io.in[0], L.iq));
        fast_pose(dp ? dp->X : base_pose, L, rec, d.X, r);
        const Vec3T<T> z{{d.X.R.m[0][2], d.X.R.m[1][2], d.X.R.m[2][2]}};
        const Vec3T<T> zero{{T(0), T(0), T(0)}};
        cols[0].J = kind == ColumnKind::kAngular ? Vec6T<T>{z, zero} : Vec6T<T>{zero, z};
      } else {
        GeneralRecord<T>& rec = general_record(records, L);
        general_frame_step<T>(L, rec, io, nullptr);
        general_pose(dp ? dp->X : base_pose, rec, d.X, r);
        for (int c = 0; c < r_v; ++c)
          cols[c].J = {rotate(d.X.R, rec.H[c].ang), rotate(d.X.R, rec.H[c].lin)};
      }
      // V⁺, A⁺: the parent's motion at O_k;  V(n+1) = 0, A(n+1) = [0; −g]
      const Vec6T<T> V_plus = dp ? shift_motion(dp->V, r) : zero_motion<T>();
      const Vec6T<T> A_plus = shift_motion(dp ? dp->A : base_acceleration, r);
      // Ḣ = V⁺ × J,  Ḧ = A⁺ × J + V⁺ × Ḣ;  Eq. 17a: V = V⁺ + J β,
      // A = A⁺ + J β̇ + V × J β = A⁺ + Σ (J β̇ + Ḣ β)  (since (J β) × (J β) = 0)
      Vec6T<T> dV = zero_motion<T>(), dA = zero_motion<T>();
      for (int c = 0; c < r_v; ++c) {
        DerivJointColumns<T>& col = cols[c];
        col.H_dot = cross_joint(kind, V_plus, col.J);
        col.H_ddot = cross_joint(kind, A_plus, col.J) + motion_cross(V_plus, col.H_dot);
        const T beta = load_row<T>(io.in[1], L.iv + c);
        dV = dV + scaled(beta, col.J);
        dA = dA + scaled(load_row<T>(io.in[2], L.iv + c), col.J) + scaled(beta, col.H_dot);
      }
      d.V = V_plus + dV;
      d.A = A_plus + dA;
      // Γ = Ḣ + V × J = 2 Ḣ + (J β) × J, the last term 0 for one DOF
      for (int c = 0; c < r_v; ++c) {
        cols[c].Gamma = cols[c].H_dot + cols[c].H_dot;
        if constexpr (kind == ColumnKind::kGeneral)
          cols[c].Gamma = cols[c].Gamma + motion_cross(dV, cols[c].J);
      }
      // link k's own M(k), f(k) = M A + V ×* M V and B(k)
      d.R = link_inertia(L, d.X.R);
      const Vec6T<T> MV = d.R * d.V;
      d.f = d.R * d.A + force_cross(d.V, MV);
      velocity_inertia(d.R, d.V, MV, d.B);
    });

  // tip-to-base (paper: k = 1 … n): at link b its outboard links are folded
  // into f(b), R(b), B(b).
  for (int b = n - 1; b >= 0; --b)
    with_column_kind(model.links[b], [&](auto kind_constant) {
      constexpr ColumnKind kind = decltype(kind_constant)::value;
      // Locals, not captures: a store through an output row may alias any
      // memory (the vector stores are may_alias), so GCC reloaded the captured
      // rows' pointers and strides, nv, the records' and the links' addresses
      // after every one (3.11 k → 2.93 k instructions a Panda state, AVX2).
      const KernelArg<S> tau_out = tau_arg, dq_out = dq_arg, dv_out = dv_arg, mass_out = mass_arg;
      const int nv = model.nv;
      const bool with_mass = mass_out.data != nullptr;
      T* const link_records = deriv;
      const LinkConstants<S>* const links = model.links;
      const LinkConstants<S>& Lb = links[b];
      const int ib = Lb.iv, rb = kind == ColumnKind::kGeneral ? Lb.nv : 1;
      DerivLinkRecord<T>& d = deriv_link(link_records, b, Lb);
      const DerivJointColumns<T>* cols = deriv_columns(link_records, b, Lb);
      Vec6T<T> Y_M[6], Y_q[6], Y_v[6];
      Vec3T<T> Y_B[6];  // Bᵀ J has no linear part
      for (int c = 0; c < rb; ++c) {
        const Vec6T<T>& J = cols[c].J;
        // Eq. 17b: T(k) = H(k) f(k) + armature β̇ = J(k)ᵀ f(k) + armature β̇
        if (with_tau)
          store_row<T>(tau_out, ib + c,
                       joint_dot(kind, J, d.f) + T(Lb.armature[c]) * load_row<T>(io.in[2], ib + c));
        Y_M[c] = times_joint(kind, d.R, J);
        Y_B[c] = transpose_times_joint(kind, d.B, J);
        Y_q[c] = d.R * cols[c].H_ddot + d.B * cols[c].H_dot;
        Y_v[c] = d.R * cols[c].Gamma + times_joint(kind, d.B, J);
      }
      for (int c = 0; c < rb; ++c) {
        for (int r = 0; r < rb; ++r) {
          store_row<T>(dq_out, (ib + r) * nv + ib + c, joint_dot(kind, cols[r].J, Y_q[c]));
          store_row<T>(dv_out, (ib + r) * nv + ib + c, joint_dot(kind, cols[r].J, Y_v[c]));
          // Eq. 28: 𝔐(b, b) = H R H* + armature (the upper triangle, mirrored)
          if (with_mass && r <= c) {
            T m = joint_dot(kind, cols[r].J, Y_M[c]);
            if (r == c) m = m + T(Lb.armature[r]);
            store_row<T>(mass_out, (ib + r) * nv + ib + c, m);
            if (r != c) store_row<T>(mass_out, (ib + c) * nv + ib + r, m);
          }
        }
        // rows inboard of b also see f(b) turned by the twist J(b) δ
        Y_q[c] = Y_q[c] + joint_cross_force(kind, cols[c].J, d.f);
      }
      // every joint a inboard of b, with r = O_b − O_a: J(a) moved to O_b
      // (J(a)ᵀ X* Y = (X⁻¹ J(a))ᵀ Y) for the entries of rows a, R(b) J(b) moved
      // to O_a for those of rows b (Bᵀ J is a pure moment); one dot product each
      for (int a = parent_of(b); a >= 0; a = parent_of(a)) {
        const LinkConstants<S>& La = links[a];
        const DerivJointColumns<T>* cols_a = deriv_columns(link_records, a, La);
        const Vec3T<T> r_ab = d.X.p - deriv_link(link_records, a, La).X.p;
        if (column_kind(La) == ColumnKind::kAngular) {
          // the fast path, a revolute: J(a) = [z; 0] moved to O_b is [z; z × r]
          const DerivJointColumns<T>& ca = cols_a[0];
          const Vec3T<T>& z = ca.J.ang;
          const Vec3T<T> w = cross(z, r_ab);
          const int row = La.iv;
          for (int c = 0; c < rb; ++c) {
            const int col = ib + c;
            store_row<T>(dq_out, row * nv + col, dot(z, Y_q[c].ang) + dot(w, Y_q[c].lin));
            store_row<T>(dv_out, row * nv + col, dot(z, Y_v[c].ang) + dot(w, Y_v[c].lin));
            const Vec6T<T> M_c = shift_force(Y_M[c], r_ab);
            store_row<T>(dq_out, col * nv + row, dot(M_c, ca.H_ddot) + dot(Y_B[c], ca.H_dot.ang));
            store_row<T>(dv_out, col * nv + row, dot(M_c, ca.Gamma) + dot(Y_B[c], z));
            if (with_mass) {
              const T m = dot(z, M_c.ang);
              store_row<T>(mass_out, row * nv + col, m);
              store_row<T>(mass_out, col * nv + row, m);
            }
          }
          continue;
        }
        for (int r = 0; r < La.nv; ++r) {
          const DerivJointColumns<T>& ca = cols_a[r];
          const Vec6T<T> J_ab = shift_motion(ca.J, r_ab);
          const int row = La.iv + r;
          for (int c = 0; c < rb; ++c) {
            const int col = ib + c;
            // joint a inboard of the moved joint b
            store_row<T>(dq_out, row * nv + col, dot(J_ab, Y_q[c]));
            store_row<T>(dv_out, row * nv + col, dot(J_ab, Y_v[c]));
            // joint b outboard of the moved joint a
            const Vec6T<T> M_c = shift_force(Y_M[c], r_ab);
            store_row<T>(dq_out, col * nv + row, dot(M_c, ca.H_ddot) + dot(Y_B[c], ca.H_dot.ang));
            store_row<T>(dv_out, col * nv + row, dot(M_c, ca.Gamma) + dot(Y_B[c], ca.J.ang));
            // Eq. 28: 𝔐(a, b) = H(a) φ(a, b) R(b) H*(b) = 𝔐*(b, a)
            if (with_mass) {
              const T m = dot(J_ab, Y_M[c]);
              store_row<T>(mass_out, row * nv + col, m);
              store_row<T>(mass_out, col * nv + row, m);
            }
          }
        }
      }
      const int p = parent_of(b);
      if (p >= 0) {
        // Eq. 17b, 25: f(k+1) += φ f(k), R(k+1) += φ R(k) φ*, B(k+1) += φ B(k) φ*,
        // φ a shift alone (one set of axes)
        DerivLinkRecord<T>& dp = deriv_link(link_records, p, links[p]);
        const Vec3T<T> r = d.X.p - dp.X.p;
        dp.f = dp.f + shift_force(d.f, r);
        add_shifted(dp.R, d.R, r);
        add_shifted(dp.B, d.B, r);
      }
    });
  return -1;
}

// ∇ID over all lanes of `call`; the derivative records follow the staged rows.
template <typename T>
int rnea_deriv_lanes(const KernelModel<ScalarOf<T>>& model, const KernelCall<ScalarOf<T>>& call) {
  int staged_rows = 0;
  for (int a = 0; a < call.n_in; ++a) staged_rows += call.in[a].rows;
  for (int a = 0; a < call.n_out; ++a) staged_rows += call.out[a].rows;
  // one staged row of W scalars is one lane value
  T* deriv = static_cast<T*>(call.scratch) + model.record_slots + staged_rows;
  assert(sizeof(T) *
             static_cast<std::size_t>(model.record_slots + staged_rows + rnea_deriv_slots(model)) <=
         call.scratch_bytes);
  return run_blocks<T>(model, call, [&](T* records, const BlockArgs<ScalarOf<T>>& io) {
    return rnea_deriv_block<T>(model, records, deriv, io);
  });
}

}  // namespace soadyn::simd::SOADYN_SIMD_NS
