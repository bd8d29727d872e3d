// The gravity torque kernel g(θ) = rnea(θ, 0, 0) on W lanes at once: the
// Newton–Euler recursions of Eq. 17 with the chain at rest (β = 0, β̇ = 0).
// Storage index i = paper k = n − i. Arguments: in q (nq rows); out g (nv).
// Allocates nothing: the records live in the caller's scratch.
//
// At rest V(k) = 0, so the Coriolis and gyroscopic terms a(k), b(k) vanish
// and the base-to-tip pass (Eq. 17a) is
//   α(k) = φ*(k+1, k) α(k+1),  α(n+1) = [0; −g]:
// its angular part stays 0, so α(k) = [0; a(k)] with a(k) = R(k+1, k)ᵀ a(k+1)
// (one 3-vector rotation per link, no velocity step). Tip-to-base (Eq. 17b),
// f(k) = φ(k, k−1) f(k−1) + M(k) α(k) with M(k) α(k) = [m c × a; m a] (Eq. 10)
// sums to
//   f(k) = [s(k) × a(k); m(k) a(k)],
// m(k) the mass and s(k) = Σ m_j (c_j − O_k) the first moment of the
// composite body outboard of joint k (kernel_model.hpp, outboard_mass), in
// link k's frame, carried tip to base as s(k) = R s(k−1) + m(k−1) p + m c(k)
// over φ(k, k−1) = (R, p). T(k) = H(k) f(k): for a revolute joint about z
// (s × a)_z, for a prismatic one along z m(k) a_z. Per fast link about 25
// operations plus the sin/cos of the joint frame, per lane.
#pragma once

#include "simd/kernels/driver.hpp"
#include "simd/kernels/link_kernel.hpp"

namespace soadyn::simd::SOADYN_SIMD_NS {

// s ← R s + m p over link i's transform φ(k+1, k) = (R, p), m = m(k) the
// mass outboard of link i's joint: the first moment about the parent's origin.
template <typename T>
SOADYN_SIMD_INLINE Vec3T<T> first_moment_to_parent(const LinkConstants<ScalarOf<T>>& L, T* records,
                                                   const Vec3T<T>& s) {
  const T m(L.outboard_mass);
  if (L.fast) {
    const FastFrame<T> X = fast_frame(L, fast_record(records, L));
    return X.to_parent(s) + m * X.p;
  }
  const FullFrame<T> X = full_frame(general_record(records, L));
  return X.to_parent(s) + m * X.p;
}

// One block of W states; always returns −1 (nothing is divided).
template <typename T>
int gravity_block(const KernelModel<ScalarOf<T>>& model, T* records,
                  const BlockArgs<ScalarOf<T>>& io) {
  const int n = model.n_links;
  // base-to-tip (paper: k = n … 1): the joint frames and a(k); the record's
  // a slot holds α(k) = [0; a(k)] (its angular part is not written)
  const Vec3T<T> g = broadcast<T>(model.gravity);
  Vec3T<T> a_parent{{T(0) - g[0], T(0) - g[1], T(0) - g[2]}};  // α(n+1) = [0; −g]
  for (int i = 0; i < n; ++i) {
    const LinkConstants<ScalarOf<T>>& L = model.links[i];
    if (L.fast) {
      FastRecord<T>& rec = fast_record(records, L);
      fast_frame_step(L, rec, load_row<T>(io.in[0], L.iq));
      // a(k) = R(k+1, k)ᵀ a(k+1): φ* of a motion with no angular part
      rec.a.lin = fast_frame(L, rec).to_child(a_parent);
      a_parent = rec.a.lin;
    } else {
      GeneralRecord<T>& rec = general_record(records, L);
      general_frame_step<T>(L, rec, io, nullptr);
      rec.a.lin = full_frame(rec).to_child(a_parent);
      a_parent = rec.a.lin;
    }
  }

  // tip-to-base (paper: k = 1 … n): s(k), then T(k) = H(k) [s × a; m a]
  Vec3T<T> s{{T(0), T(0), T(0)}};
  for (int i = n - 1; i >= 0; --i) {
    const LinkConstants<ScalarOf<T>>& L = model.links[i];
    if (i + 1 < n) s = first_moment_to_parent(model.links[i + 1], records, s);
    s = s + broadcast<T>(L.mc);
    if (L.fast) {
      const Vec3T<T>& a = fast_record(records, L).a.lin;
      const T tau =
          L.joint == JointType::kRevolute ? s[0] * a[1] - s[1] * a[0] : T(L.outboard_mass) * a[2];
      store_row<T>(io.out[0], L.iv, tau);
    } else {
      const GeneralRecord<T>& rec = general_record(records, L);
      const Vec3T<T>& a = rec.a.lin;
      const Vec6T<T> f{cross(s, a), T(L.outboard_mass) * a};
      for (int r = 0; r < L.nv; ++r) store_row<T>(io.out[0], L.iv + r, dot(rec.H[r], f));
    }
  }
  return -1;
}

// g(θ) over all lanes of `call`.
template <typename T>
int gravity_lanes(const KernelModel<ScalarOf<T>>& model, const KernelCall<ScalarOf<T>>& call) {
  return run_blocks<T>(model, call, [&](T* records, const BlockArgs<ScalarOf<T>>& io) {
    return gravity_block<T>(model, records, io);
  });
}

}  // namespace soadyn::simd::SOADYN_SIMD_NS
