// Rigid transforms between link frames: rotation + offset, never a dense 6×6.
//
// A Transform is the pose of a child frame C in a parent frame P:
//   x_P = R x_C + p.
// Between neighbouring links (storage i−1 → i, paper k+1 → k) p is the paper's
// l(k+1, k) expressed in the parent frame and R carries the change of axes, so
//   force_to_parent  = φ(k+1, k)  : f(k) in C  →  its effect at O_{k+1} in P,
//   motion_to_child  = φ*(k+1, k) : V(k+1) in P →  the same motion at O_k in C.
#pragma once

#include <Eigen/Geometry>

#include "core/spatial.hpp"

namespace soadyn {

template <typename S>
struct Transform {
  Mat3<S> R = Mat3<S>::Identity();
  Vec3<S> p = Vec3<S>::Zero();

  static Transform identity() { return {}; }

  // this ∘ other: pose of other's child frame in this transform's parent frame.
  Transform operator*(const Transform& other) const { return {R * other.R, p + R * other.p}; }

  Transform inverse() const { return {R.transpose(), -(R.transpose() * p)}; }

  Vec3<S> point_to_parent(const Vec3<S>& x) const { return R * x + p; }

  // φ*(k+1, k) V(k+1) (Eq. 4): ω_C = Rᵀ ω, v_C = Rᵀ (v + ω × p).
  Vec6<S> motion_to_child(const Vec6<S>& V) const {
    const Vec3<S> w = angular(V);
    return spatial<S>(R.transpose() * w, R.transpose() * (linear(V) + w.cross(p)));
  }

  // φ(k+1, k) f(k) (Eq. 4): F_P = R F, N_P = R N + p × F_P.
  Vec6<S> force_to_parent(const Vec6<S>& f) const {
    const Vec3<S> F = R * linear(f);
    return spatial<S>(R * angular(f) + p.cross(F), F);
  }

  // φ(k+1, k) applied column by column to a 6 × r block (e.g. X(k) in Eq. 28).
  template <typename Block>
  JointMatrix<S> force_block_to_parent(const Block& X) const {
    JointMatrix<S> out(6, X.cols());
    for (Eigen::Index c = 0; c < X.cols(); ++c) out.col(c) = force_to_parent(X.col(c));
    return out;
  }

  // The 6×6 matrix of φ(k+1, k) in these frames: [[R, p̃ R], [0, R]].
  Mat6<S> phi() const {
    Mat6<S> m = Mat6<S>::Zero();
    m.template block<3, 3>(0, 0) = R;
    m.template block<3, 3>(0, 3) = skew(p) * R;
    m.template block<3, 3>(3, 3) = R;
    return m;
  }

  // φ(k+1, k) P φ*(k+1, k): a child-frame inertia seen about the parent origin
  // (Eq. 24, 42). Reference form, one 6×6 congruence.
  Mat6<S> inertia_to_parent(const Mat6<S>& P) const {
    const Mat6<S> Phi = phi();
    return Phi * P * Phi.transpose();
  }

  template <typename T>
  Transform<T> cast() const {
    return {R.template cast<T>(), p.template cast<T>()};
  }
};

// URDF's roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll).
template <typename S>
Mat3<S> rotation_from_rpy(S roll, S pitch, S yaw) {
  using AA = Eigen::AngleAxis<S>;
  return (AA(yaw, Vec3<S>::UnitZ()) * AA(pitch, Vec3<S>::UnitY()) * AA(roll, Vec3<S>::UnitX()))
      .toRotationMatrix();
}

}  // namespace soadyn
