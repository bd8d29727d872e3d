// The derivatives of Newton–Euler inverse dynamics (Eq. 17) on W lanes at
// once: T, ∂T/∂θ (tangent space), ∂T/∂β and ∂T/∂β̇ = 𝔐, by the recursions of
// core/inverse_dynamics_derivatives.hpp (derivation in docs/derivatives.md),
// in the kernels' frames (simd/README.md) with gravity as the base
// acceleration A(n+1) = [0; −g]. Storage index i = paper k = n − i.
//
// base-to-tip (paper: k = n … 1), V⁺ = φ*(k+1, k) V(k+1), A⁺ = φ*(k+1, k) A(k+1):
//   V(k) = V⁺ + H*(k) β(k),  A(k) = A⁺ + H*(k) β̇(k) + V(k) × H*(k) β(k)
//   Ḣ(k) = V⁺ × H*(k),  Ḧ(k) = A⁺ × H*(k) + V⁺ × Ḣ(k),  Γ(k) = Ḣ(k) + V(k) × H*(k)
// tip-to-base (paper: k = 1 … n): f(k), R(k) (Eq. 17b, 25) and
//   B(k) = φ(k, k−1) B(k−1) φ*(k, k−1) + V ×* M − M V× + (M V)⊼,
// then per joint b the four 6 × r_v blocks R H*, Bᵀ H*, R Ḧ + B Ḣ (+ H* ×* f)
// and R Γ + B H* carried towards the base, one φ(a, a−1) per link, giving the
// rows and columns of joint b against every joint a inboard of it.
//
// The universal joint (whose H*(k) varies with θ) is not handled: the public
// call refuses such models (simd/batch_derivatives.hpp). Cost: O(n) 6 × 6
// work per link (B(k)'s transport, twelve force transforms, is the largest
// part) and four force transforms per pair of joints; measured 10.0 k
// instructions per Panda state in double on AVX2 (docs/derivatives.md).
//
// Arguments: in θ (nq rows), β (nv), β̇ (nv); out T (nv rows), ∂T/∂θ and
// ∂T/∂β (nv² rows each, row r · nv + c holds ∂T(r)/∂x(c)), and 𝔐 (nv² rows);
// T and 𝔐 may have no data (not written). Allocates nothing: past the link records and
// the staged rows, the scratch holds rnea_deriv_slots(model) lane values of
// per-link derivative records. Always returns −1 (divides by nothing).
#pragma once

#include "simd/kernels/driver.hpp"
#include "simd/kernels/link_kernel.hpp"

namespace soadyn::simd::SOADYN_SIMD_NS {

// A general 6 × 6 (motion to force), by columns.
template <typename T>
struct Dense6T {
  Vec6T<T> col[6];
};

// The derivative records: per link, then per degree of freedom.
template <typename T>
struct DerivLinkRecord {
  Vec6T<T> V, A;  // V(k), A(k)
  Sym6T<T> R;     // R(k), composite
  Dense6T<T> B;   // B(k), composite
};

template <typename T>
struct DerivJointColumns {
  Vec6T<T> H_dot, H_ddot, Gamma;  // Ḣ(k), Ḧ(k), Γ(k): one column each
};

template <typename S>
constexpr int kDerivLinkSlots = 6 + 6 + 21 + 36;
template <typename S>
constexpr int kDerivColumnSlots = 18;

// Lane values of the derivative records of a model.
template <typename S>
int rnea_deriv_slots(const KernelModel<S>& model) {
  return kDerivLinkSlots<S> * model.n_links + kDerivColumnSlots<S> * model.nv;
}

// The records of link i at deriv + 69 i + 18 iv, its columns after them.
template <typename T>
SOADYN_SIMD_INLINE DerivLinkRecord<T>& deriv_link(T* deriv, int i,
                                                  const LinkConstants<ScalarOf<T>>& L) {
  static_assert(sizeof(DerivLinkRecord<T>) == kDerivLinkSlots<ScalarOf<T>> * sizeof(T));
  return *reinterpret_cast<DerivLinkRecord<T>*>(deriv + kDerivLinkSlots<ScalarOf<T>> * i +
                                                kDerivColumnSlots<ScalarOf<T>> * L.iv);
}

template <typename T>
SOADYN_SIMD_INLINE DerivJointColumns<T>* deriv_columns(T* deriv, int i,
                                                       const LinkConstants<ScalarOf<T>>& L) {
  static_assert(sizeof(DerivJointColumns<T>) == kDerivColumnSlots<ScalarOf<T>> * sizeof(T));
  return reinterpret_cast<DerivJointColumns<T>*>(&deriv_link(deriv, i, L) + 1);
}

// Design constraint of issue 16: the recursions go through the parent
// relation, today parent(i) = i − 1 (−1: the base).
SOADYN_SIMD_INLINE int parent_of(int i) {
  return i - 1;
}

// ---- spatial algebra the derivatives add ----------------------------------

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> operator-(const Vec6T<T>& a, const Vec6T<T>& b) {
  return {a.ang - b.ang, a.lin - b.lin};
}

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> scaled(const T& k, const Vec6T<T>& x) {
  return {k * x.ang, k * x.lin};
}

template <typename T>
SOADYN_SIMD_INLINE const T& component(const Vec6T<T>& x, int k) {
  return k < 3 ? x.ang[k] : x.lin[k - 3];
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

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> operator*(const Dense6T<T>& B, const Vec6T<T>& x) {
  Vec6T<T> y = scaled(x.ang[0], B.col[0]);
  SOADYN_SIMD_UNROLL
  for (int k = 1; k < 6; ++k) y = y + scaled(component(x, k), B.col[k]);
  return y;
}

// Bᵀ h
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> transpose_times(const Dense6T<T>& B, const Vec6T<T>& h) {
  return {{{dot(B.col[0], h), dot(B.col[1], h), dot(B.col[2], h)}},
          {{dot(B.col[3], h), dot(B.col[4], h), dot(B.col[5], h)}}};
}

template <typename T>
SOADYN_SIMD_INLINE Dense6T<T> transposed(const Dense6T<T>& B) {
  Dense6T<T> C;
  SOADYN_SIMD_UNROLL
  for (int r = 0; r < 6; ++r) SOADYN_SIMD_UNROLL
  for (int c = 0; c < 6; ++c) {
    T& dst = c < 3 ? C.col[r].ang[c] : C.col[r].lin[c - 3];
    dst = component(B.col[c], r);
  }
  return C;
}

template <typename T>
SOADYN_SIMD_INLINE void add_to(Sym6T<T>& P, const Sym6T<T>& X) {
  SOADYN_SIMD_UNROLL
  for (int k = 0; k < 6; ++k) {
    P.A.s[k] = P.A.s[k] + X.A.s[k];
    P.C.s[k] = P.C.s[k] + X.C.s[k];
  }
  SOADYN_SIMD_UNROLL
  for (int r = 0; r < 3; ++r) SOADYN_SIMD_UNROLL
  for (int c = 0; c < 3; ++c) P.B.m[r][c] = P.B.m[r][c] + X.B.m[r][c];
}

// x × e_j and e_j × x for a unit 3-vector e_j: components moved, no products.
template <typename T>
SOADYN_SIMD_INLINE Vec3T<T> cross_unit(const Vec3T<T>& x, int j) {
  if (j == 0) return {{T(0), x[2], T(0) - x[1]}};
  if (j == 1) return {{T(0) - x[2], T(0), x[0]}};
  return {{x[1], T(0) - x[0], T(0)}};
}

template <typename T>
SOADYN_SIMD_INLINE Vec3T<T> unit_cross(int j, const Vec3T<T>& x) {
  if (j == 0) return {{T(0), T(0) - x[2], x[1]}};
  if (j == 1) return {{x[2], T(0), T(0) - x[0]}};
  return {{T(0) - x[1], x[0], T(0)}};
}

// V × e_k and e_k ×* f for the unit spatial vector e_k (k = 0 … 5).
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> motion_cross_unit(const Vec6T<T>& V, int k) {
  if (k < 3) return {cross_unit(V.ang, k), cross_unit(V.lin, k)};
  return {{{T(0), T(0), T(0)}}, cross_unit(V.ang, k - 3)};
}

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> unit_force_cross(int k, const Vec6T<T>& f) {
  if (k < 3) return {unit_cross(k, f.ang), unit_cross(k, f.lin)};
  return {unit_cross(k - 3, f.lin), {{T(0), T(0), T(0)}}};
}

// Column k of a symmetric 6 × 6.
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> column(const Sym6T<T>& P, int k) {
  if (k < 3)
    return {{{P.A(0, k), P.A(1, k), P.A(2, k)}}, {{P.B.m[k][0], P.B.m[k][1], P.B.m[k][2]}}};
  return {{{P.B.m[0][k - 3], P.B.m[1][k - 3], P.B.m[2][k - 3]}},
          {{P.C(0, k - 3), P.C(1, k - 3), P.C(2, k - 3)}}};
}

// B(k) of link k alone (core/inverse_dynamics_derivatives.cpp, velocity_inertia):
//   B e_k = V ×* (M e_k) − M (V × e_k) + e_k ×* h,  h = M V,
// column by column (≈ 75 operations each).
template <typename T>
Dense6T<T> velocity_inertia(const LinkConstants<ScalarOf<T>>& L, const Vec6T<T>& V,
                            const Vec6T<T>& h) {
  const Sym6T<T> M = rigid_inertia<T>(L);
  Dense6T<T> B;
  SOADYN_SIMD_UNROLL
  for (int k = 0; k < 6; ++k)
    B.col[k] = force_cross(V, column(M, k)) - rigid_times(L, motion_cross_unit(V, k)) +
               unit_force_cross(k, h);
  return B;
}

// Applies fn(frame) with link i's transform φ(k+1, k) in its form.
template <typename T, typename Fn>
SOADYN_SIMD_INLINE void with_frame(const LinkConstants<ScalarOf<T>>& L, T* records, Fn&& fn) {
  if (L.fast)
    fn(fast_frame(L, fast_record(records, L)));
  else
    fn(full_frame(general_record(records, L)));
}

// B ← φ B φ* = (φ (φ B)ᵀ)ᵀ: twelve force transforms.
template <typename Frame, typename T>
SOADYN_SIMD_INLINE Dense6T<T> dense_to_parent(const Frame& X, const Dense6T<T>& B) {
  Dense6T<T> Y;
  for (int k = 0; k < 6; ++k) Y.col[k] = force_to_parent(X, B.col[k]);
  Y = transposed(Y);
  for (int k = 0; k < 6; ++k) Y.col[k] = force_to_parent(X, Y.col[k]);
  return transposed(Y);
}

// The joint matrix H*(k) column by column: on a fast link the unit vector
// e_k with k = 2 (revolute: e_z) or 5 (prismatic: [0; e_z]), whose products
// below are component picks; on a general link the record's columns.
template <typename S>
SOADYN_SIMD_INLINE int fast_axis(const LinkConstants<S>& L) {
  return L.joint == JointType::kRevolute ? 2 : 5;
}

// H(k) row r times a force: one component on a fast link.
template <typename T>
SOADYN_SIMD_INLINE T joint_row_times(const LinkConstants<ScalarOf<T>>& L, T* records, int r,
                                     const Vec6T<T>& f) {
  if (!L.fast) return dot(general_record(records, L).H[r], f);
  return component(f, fast_axis(L));
}

// R H*(k) column r (R symmetric), B H*(k) and Bᵀ H*(k) column r.
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> times_joint_column(const Sym6T<T>& R,
                                               const LinkConstants<ScalarOf<T>>& L, T* records,
                                               int r) {
  if (!L.fast) return R * general_record(records, L).H[r];
  return column(R, fast_axis(L));
}

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> times_joint_column(const Dense6T<T>& B,
                                               const LinkConstants<ScalarOf<T>>& L, T* records,
                                               int r) {
  if (!L.fast) return B * general_record(records, L).H[r];
  return B.col[fast_axis(L)];
}

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> transpose_times_joint_column(const Dense6T<T>& B,
                                                         const LinkConstants<ScalarOf<T>>& L,
                                                         T* records, int r) {
  if (!L.fast) return transpose_times(B, general_record(records, L).H[r]);
  const int k = fast_axis(L);
  return {{{component(B.col[0], k), component(B.col[1], k), component(B.col[2], k)}},
          {{component(B.col[3], k), component(B.col[4], k), component(B.col[5], k)}}};
}

// V × H*(k) column r and H*(k) column r ×* f.
template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> cross_joint_column(const Vec6T<T>& V,
                                               const LinkConstants<ScalarOf<T>>& L, T* records,
                                               int r) {
  if (!L.fast) return motion_cross(V, general_record(records, L).H[r]);
  return motion_cross_unit(V, fast_axis(L));
}

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T> joint_column_force_cross(const LinkConstants<ScalarOf<T>>& L,
                                                     T* records, int r, const Vec6T<T>& f) {
  if (!L.fast) return force_cross(general_record(records, L).H[r], f);
  return unit_force_cross(fast_axis(L), f);
}

template <typename T>
SOADYN_SIMD_INLINE Vec6T<T>& own_force(const LinkConstants<ScalarOf<T>>& L, T* records) {
  return L.fast ? fast_record(records, L).f : general_record(records, L).f;
}

// One block of W states; always returns −1.
template <typename T>
int rnea_deriv_block(const KernelModel<ScalarOf<T>>& model, T* records, T* deriv,
                     const BlockArgs<ScalarOf<T>>& io) {
  using S = ScalarOf<T>;
  const int n = model.n_links;
  const int nv = model.nv;
  const KernelArg<S>& tau_out = io.out[0];
  const KernelArg<S>& dq_out = io.out[1];
  const KernelArg<S>& dv_out = io.out[2];
  const KernelArg<S>& mass_out = io.out[3];
  const bool with_tau = tau_out.data != nullptr;
  const bool with_mass = mass_out.data != nullptr;
  const Vec3T<T> g = broadcast<T>(model.gravity);
  const Vec6T<T> base_acceleration{{{T(0), T(0), T(0)}},
                                   {{T(0) - g[0], T(0) - g[1], T(0) - g[2]}}};  // A(n+1) = −g

  // base-to-tip (paper: k = n … 1)
  for (int i = 0; i < n; ++i) {
    const LinkConstants<S>& L = model.links[i];
    if (L.fast)
      fast_frame_step(L, fast_record(records, L), load_row<T>(io.in[0], L.iq));
    else
      general_frame_step<T>(L, general_record(records, L), io, nullptr);
    const int p = parent_of(i);
    DerivLinkRecord<T>& d = deriv_link(deriv, i, L);
    // V⁺(k) = φ*(k+1, k) V(k+1),  A⁺(k) = φ*(k+1, k) A(k+1);  V(n+1) = 0
    const Vec6T<T> V_plus =
        p >= 0 ? motion_to_child(L, records, deriv_link(deriv, p, model.links[p]).V)
               : zero_motion<T>();
    const Vec6T<T> A_plus = motion_to_child(
        L, records, p >= 0 ? deriv_link(deriv, p, model.links[p]).A : base_acceleration);
    Vec6T<T> dV = zero_motion<T>(), dA = zero_motion<T>();
    if (L.fast) {
      const int k = fast_axis(L);
      (k < 3 ? dV.ang : dV.lin)[k % 3] = load_row<T>(io.in[1], L.iv);
      (k < 3 ? dA.ang : dA.lin)[k % 3] = load_row<T>(io.in[2], L.iv);
    } else {
      for (int r = 0; r < L.nv; ++r) {
        const Vec6T<T>& h = general_record(records, L).H[r];
        dV = dV + scaled(load_row<T>(io.in[1], L.iv + r), h);
        dA = dA + scaled(load_row<T>(io.in[2], L.iv + r), h);
      }
    }
    // Eq. 17a: V(k) = V⁺ + H* β;  A(k) = A⁺ + H* β̇ + V(k) × H* β
    d.V = V_plus + dV;
    d.A = A_plus + dA + motion_cross(d.V, dV);
    // link k's own f(k) = M A + V ×* M V, R(k) = M(k), B(k)
    const Vec6T<T> h = rigid_times(L, d.V);
    own_force(L, records) = rigid_times(L, d.A) + force_cross(d.V, h);
    d.R = rigid_inertia<T>(L);
    d.B = velocity_inertia(L, d.V, h);
    DerivJointColumns<T>* cols = deriv_columns(deriv, i, L);
    for (int r = 0; r < L.nv; ++r) {
      // Ḣ = V⁺ × H*,  Ḧ = A⁺ × H* + V⁺ × Ḣ,  Γ = Ḣ + V(k) × H*
      cols[r].H_dot = cross_joint_column(V_plus, L, records, r);
      cols[r].H_ddot =
          cross_joint_column(A_plus, L, records, r) + motion_cross(V_plus, cols[r].H_dot);
      cols[r].Gamma = cols[r].H_dot + cross_joint_column(d.V, L, records, r);
    }
  }

  // tip-to-base (paper: k = 1 … n): at link b its outboard links are folded
  // into f(b), R(b), B(b).
  for (int b = n - 1; b >= 0; --b) {
    const LinkConstants<S>& Lb = model.links[b];
    const int ib = Lb.iv, rb = Lb.nv;
    DerivLinkRecord<T>& d = deriv_link(deriv, b, Lb);
    const DerivJointColumns<T>* cols = deriv_columns(deriv, b, Lb);
    const Vec6T<T> f = own_force(Lb, records);
    Vec6T<T> Y_M[6], Y_B[6], Y_q[6], Y_v[6];
    for (int c = 0; c < rb; ++c) {
      // Eq. 17b: T(k) = H(k) f(k) + armature β̇
      if (with_tau)
        store_row<T>(
            tau_out, ib + c,
            joint_row_times(Lb, records, c, f) + T(Lb.armature[c]) * load_row<T>(io.in[2], ib + c));
      Y_M[c] = times_joint_column(d.R, Lb, records, c);
      Y_B[c] = transpose_times_joint_column(d.B, Lb, records, c);
      Y_q[c] = d.R * cols[c].H_ddot + d.B * cols[c].H_dot;
      Y_v[c] = d.R * cols[c].Gamma + times_joint_column(d.B, Lb, records, c);
    }
    for (int c = 0; c < rb; ++c) {
      for (int r = 0; r < rb; ++r) {
        store_row<T>(dq_out, (ib + r) * nv + ib + c, joint_row_times(Lb, records, r, Y_q[c]));
        store_row<T>(dv_out, (ib + r) * nv + ib + c, joint_row_times(Lb, records, r, Y_v[c]));
        // Eq. 28: 𝔐(b, b) = H R H* + armature (the upper triangle, mirrored)
        if (with_mass && r <= c) {
          T m = joint_row_times(Lb, records, r, Y_M[c]);
          if (r == c) m = m + T(Lb.armature[r]);
          store_row<T>(mass_out, (ib + r) * nv + ib + c, m);
          if (r != c) store_row<T>(mass_out, (ib + c) * nv + ib + r, m);
        }
      }
      // rows inboard of b also see f(b) turned by the twist H*(b) δ
      Y_q[c] = Y_q[c] + joint_column_force_cross(Lb, records, c, f);
    }
    // towards the base: φ(a, b) one link at a time
    for (int l = b, a = parent_of(b); a >= 0; l = a, a = parent_of(a)) {
      with_frame(model.links[l], records, [&](const auto& X) {
        for (int c = 0; c < rb; ++c) {
          Y_M[c] = force_to_parent(X, Y_M[c]);
          Y_B[c] = force_to_parent(X, Y_B[c]);
          Y_q[c] = force_to_parent(X, Y_q[c]);
          Y_v[c] = force_to_parent(X, Y_v[c]);
        }
      });
      const LinkConstants<S>& La = model.links[a];
      const DerivJointColumns<T>* cols_a = deriv_columns(deriv, a, La);
      for (int r = 0; r < La.nv; ++r) {
        const int row = La.iv + r;
        for (int c = 0; c < rb; ++c) {
          const int col = ib + c;
          // joint a inboard of the moved joint b
          store_row<T>(dq_out, row * nv + col, joint_row_times(La, records, r, Y_q[c]));
          store_row<T>(dv_out, row * nv + col, joint_row_times(La, records, r, Y_v[c]));
          // joint b outboard of the moved joint a
          store_row<T>(dq_out, col * nv + row,
                       dot(Y_M[c], cols_a[r].H_ddot) + dot(Y_B[c], cols_a[r].H_dot));
          store_row<T>(dv_out, col * nv + row,
                       dot(Y_M[c], cols_a[r].Gamma) + joint_row_times(La, records, r, Y_B[c]));
          // Eq. 28: 𝔐(a, b) = H(a) φ(a, b) R(b) H*(b) = 𝔐*(b, a)
          if (with_mass) {
            const T m = joint_row_times(La, records, r, Y_M[c]);
            store_row<T>(mass_out, row * nv + col, m);
            store_row<T>(mass_out, col * nv + row, m);
          }
        }
      }
    }
    const int p = parent_of(b);
    if (p >= 0) {
      // Eq. 17b, 25: f(k+1) += φ f(k),  R(k+1) += φ R(k) φ*,  B(k+1) += φ B(k) φ*
      DerivLinkRecord<T>& dp = deriv_link(deriv, p, model.links[p]);
      with_frame(Lb, records, [&](const auto& X) {
        own_force(model.links[p], records) =
            own_force(model.links[p], records) + force_to_parent(X, f);
        Sym6T<T> R = d.R;
        inertia_to_parent(X, R);
        add_to(dp.R, R);
        const Dense6T<T> B = dense_to_parent(X, d.B);
        for (int k = 0; k < 6; ++k) dp.B.col[k] = dp.B.col[k] + B.col[k];
      });
    }
  }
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
