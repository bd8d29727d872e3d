// The ten inertial parameters of a rigid or composite body about a frame's
// origin O: mass m, first moment h = m p(O, C) and rotational inertia 𝔍(O),
// i.e. the spatial inertia (Eq. 10)
//   M(O) = [[𝔍(O), h̃], [−h̃, m I]]
// in 10 numbers instead of 36, with the congruence of Eq. 25,
// φ(k+1, k) M φ*(k+1, k), done on them directly (≈ 130 operations against
// ≈ 860 for Transform::inertia_to_parent's dense 6×6 products). Header-only,
// no allocation; used by the composite inertias of core/crba.cpp.
#pragma once

#include "core/spatial.hpp"
#include "core/transform.hpp"

namespace soadyn {

template <typename S>
struct InertiaParameters {
  S m = S(0);
  Vec3<S> h = Vec3<S>::Zero();
  // 𝔍(O), symmetric: xx, yy, zz, xy, xz, yz (from_matrix reads the upper
  // triangle of M(O); a model's M(k) is symmetric to its own rounding)
  S J[6] = {S(0), S(0), S(0), S(0), S(0), S(0)};

  // The parameters of a spatial inertia matrix M(O) (its blocks as above).
  static InertiaParameters from_matrix(const Mat6<S>& M) {
    return {M(3, 3),
            Vec3<S>(M(2, 4), M(0, 5), M(1, 3)),
            {M(0, 0), M(1, 1), M(2, 2), M(0, 1), M(0, 2), M(1, 2)}};
  }

  // M(O) as a 6×6 matrix.
  void to_matrix(Mat6<S>& M) const {
    M << J[0], J[3], J[4], S(0), -h.z(), h.y(),  //
        J[3], J[1], J[5], h.z(), S(0), -h.x(),   //
        J[4], J[5], J[2], -h.y(), h.x(), S(0),   //
        S(0), h.z(), -h.y(), m, S(0), S(0),      //
        -h.z(), S(0), h.x(), S(0), m, S(0),      //
        h.y(), -h.x(), S(0), S(0), S(0), m;
  }

  InertiaParameters& operator+=(const InertiaParameters& o) {
    m += o.m;
    h += o.h;
    for (int k = 0; k < 6; ++k) J[k] += o.J[k];
    return *this;
  }

  // φ M φ* for the transform X = (R, p) of this frame in its parent (Eq. 25),
  // the same body about the parent's origin in the parent's axes. With
  // b = R h:  m' = m,  h' = b + m p,
  //   𝔍' = R 𝔍 Rᵀ − p̃ h̃' − b̃ p̃ = R 𝔍 Rᵀ + (p·h' + p·b) I − h' pᵀ − p bᵀ
  // (symmetric: h' pᵀ + p bᵀ = b pᵀ + p bᵀ + m p pᵀ). Written on scalars,
  // ≈ 130 operations.
  InertiaParameters to_parent(const Transform<S>& X) const {
    const Mat3<S>& R = X.R;
    const S p0 = X.p[0], p1 = X.p[1], p2 = X.p[2];
    const S b0 = R(0, 0) * h[0] + R(0, 1) * h[1] + R(0, 2) * h[2];
    const S b1 = R(1, 0) * h[0] + R(1, 1) * h[1] + R(1, 2) * h[2];
    const S b2 = R(2, 0) * h[0] + R(2, 1) * h[1] + R(2, 2) * h[2];
    InertiaParameters out;
    out.m = m;
    const S g0 = b0 + m * p0, g1 = b1 + m * p1, g2 = b2 + m * p2;  // h'
    out.h = Vec3<S>(g0, g1, g2);
    // T = R 𝔍, row by row
    const S xx = J[0], yy = J[1], zz = J[2], xy = J[3], xz = J[4], yz = J[5];
    S T[3][3];
    for (int r = 0; r < 3; ++r) {
      T[r][0] = R(r, 0) * xx + R(r, 1) * xy + R(r, 2) * xz;
      T[r][1] = R(r, 0) * xy + R(r, 1) * yy + R(r, 2) * yz;
      T[r][2] = R(r, 0) * xz + R(r, 1) * yz + R(r, 2) * zz;
    }
    // (T Rᵀ)(r, c) = T(r, ·) · R(c, ·)
    auto TRt = [&T, &R](int r, int c) {
      return T[r][0] * R(c, 0) + T[r][1] * R(c, 1) + T[r][2] * R(c, 2);
    };
    const S d = p0 * (g0 + b0) + p1 * (g1 + b1) + p2 * (g2 + b2);
    out.J[0] = TRt(0, 0) + d - (g0 * p0 + p0 * b0);
    out.J[1] = TRt(1, 1) + d - (g1 * p1 + p1 * b1);
    out.J[2] = TRt(2, 2) + d - (g2 * p2 + p2 * b2);
    out.J[3] = TRt(0, 1) - (g0 * p1 + p0 * b1);
    out.J[4] = TRt(0, 2) - (g0 * p2 + p0 * b2);
    out.J[5] = TRt(1, 2) - (g1 * p2 + p1 * b2);
    return out;
  }

  // M(O) x = [𝔍 ω + h × v; m v − h × ω] for x = [ω; v].
  Vec6<S> operator*(const Vec6<S>& x) const {
    const Vec3<S> w = angular(x), v = linear(x);
    const Vec3<S> Jw(J[0] * w.x() + J[3] * w.y() + J[4] * w.z(),
                     J[3] * w.x() + J[1] * w.y() + J[5] * w.z(),
                     J[4] * w.x() + J[5] * w.y() + J[2] * w.z());
    return spatial<S>(Jw + h.cross(v), m * v - h.cross(w));
  }
};

}  // namespace soadyn
