// The ten inertial parameters of a rigid or composite body about a frame's
// origin O: mass m, first moment h = m p(O, C) and rotational inertia 𝔍(O),
// i.e. the spatial inertia (Eq. 10)
//   M(O) = [[𝔍(O), h̃], [−h̃, m I]]
// in 10 numbers instead of 36, with the congruence of Eq. 25,
// φ(k+1, k) M φ*(k+1, k), done on them directly (≈ 80 operations against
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
  // 𝔍(O), all nine entries: a model's M(k) is symmetric only to its own
  // rounding, and 𝔍 is used as given (as the 6×6 M(k) would be), so that the
  // results equal those of the dense form to rounding in every precision.
  Mat3<S> J = Mat3<S>::Zero();

  // The parameters of a spatial inertia matrix M(O) (its blocks as above).
  static InertiaParameters from_matrix(const Mat6<S>& M) {
    return {M(3, 3), Vec3<S>(M(2, 4), M(0, 5), M(1, 3)), M.template topLeftCorner<3, 3>()};
  }

  // M(O) as a 6×6 matrix.
  void to_matrix(Mat6<S>& M) const {
    const Mat3<S> h_tilde = skew(h);
    M.template topLeftCorner<3, 3>() = J;
    M.template topRightCorner<3, 3>() = h_tilde;
    M.template bottomLeftCorner<3, 3>() = -h_tilde;
    M.template bottomRightCorner<3, 3>() = m * Mat3<S>::Identity();
  }

  InertiaParameters& operator+=(const InertiaParameters& o) {
    m += o.m;
    h += o.h;
    J += o.J;
    return *this;
  }

  // φ M φ* for the transform X = (R, p) of this frame in its parent (Eq. 25),
  // the same body about the parent's origin in the parent's axes. With
  // b = R h:  m' = m,  h' = b + m p,
  //   𝔍' = R 𝔍 Rᵀ − p̃ h̃' − b̃ p̃ = R 𝔍 Rᵀ + (p·h' + p·b) I − h' pᵀ − p bᵀ.
  InertiaParameters to_parent(const Transform<S>& X) const {
    const Mat3<S>& R = X.R;
    const Vec3<S>& p = X.p;
    const Vec3<S> b = R * h;
    const Vec3<S> h_parent = b + m * p;
    Mat3<S> J_parent = R * J * R.transpose();
    J_parent -= h_parent * p.transpose() + p * b.transpose();
    J_parent.diagonal().array() += p.dot(h_parent) + p.dot(b);
    return {m, h_parent, J_parent};
  }

  // M(O) x = [𝔍 ω + h × v; m v − h × ω] for x = [ω; v].
  Vec6<S> operator*(const Vec6<S>& x) const {
    const Vec3<S> w = angular(x), v = linear(x);
    return spatial<S>(J * w + h.cross(v), m * v - h.cross(w));
  }
};

}  // namespace soadyn
