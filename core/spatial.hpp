// Spatial algebra of the paper (Sec. II), templated on the scalar type.
//
// Spatial vectors stack angular over linear (Eq. 2):
//   velocity V = [ω; v], acceleration α = [ω̇; v̇], force f = [N; F].
// α is the *conventional* acceleration of the reference point (ω̇ and the
// inertial acceleration v̇ of the point), as in the paper; it is not
// Featherstone's spatial acceleration. Each quantity is expressed in the frame
// of the link it belongs to (docs/conventions.md).
#pragma once

#include <type_traits>

#include <Eigen/Core>

namespace soadyn {

template <typename S>
using Vec3 = Eigen::Matrix<S, 3, 1>;
template <typename S>
using Mat3 = Eigen::Matrix<S, 3, 3>;
template <typename S>
using Vec6 = Eigen::Matrix<S, 6, 1>;
template <typename S>
using Mat6 = Eigen::Matrix<S, 6, 6>;
template <typename S>
using VecX = Eigen::Matrix<S, Eigen::Dynamic, 1>;
template <typename S>
using MatX = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic>;
// A joint matrix H*(k): 6 × r_v(k), at most 6 columns, never on the heap.
template <typename S>
using JointMatrix = Eigen::Matrix<S, 6, Eigen::Dynamic, 0, 6, 6>;
// A small joint-space block (D(k), a slice of T(k), …): at most 6 × 6.
template <typename S>
using SmallMat = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, 0, 6, 6>;
template <typename S>
using SmallVec = Eigen::Matrix<S, Eigen::Dynamic, 1, 0, 6, 1>;

// Argument types of the algorithms: Eigen::Ref views (so maps of caller
// memory pass without copies) in non-deduced form, so the scalar is taken
// from the model alone.
template <typename S>
using VecIn = std::type_identity_t<Eigen::Ref<const VecX<S>>>;
template <typename S>
using VecOut = std::type_identity_t<Eigen::Ref<VecX<S>>>;
template <typename S>
using MatOut = std::type_identity_t<Eigen::Ref<MatX<S>>>;

template <typename Derived>
auto angular(Eigen::MatrixBase<Derived>& x) {
  return x.template head<3>();
}
template <typename Derived>
auto angular(const Eigen::MatrixBase<Derived>& x) {
  return x.template head<3>();
}
template <typename Derived>
auto linear(Eigen::MatrixBase<Derived>& x) {
  return x.template tail<3>();
}
template <typename Derived>
auto linear(const Eigen::MatrixBase<Derived>& x) {
  return x.template tail<3>();
}

template <typename S>
Vec6<S> spatial(const Vec3<S>& angular_part, const Vec3<S>& linear_part) {
  Vec6<S> x;
  x << angular_part, linear_part;
  return x;
}

// l̃: the skew-symmetric cross-product matrix, l̃ x = l × x (Eq. 3).
template <typename S>
Mat3<S> skew(const Vec3<S>& l) {
  Mat3<S> m;
  m << S(0), -l.z(), l.y(),  //
      l.z(), S(0), -l.x(),   //
      -l.y(), l.x(), S(0);
  return m;
}

// φ(l) = [[I, l̃], [0, I]] (Eq. 3): shifts a spatial force from the far end of
// l to its near end, f(O) = φ[l(OC)] f(C); φ*(l) shifts velocities the other way.
template <typename S>
Mat6<S> phi_matrix(const Vec3<S>& l) {
  Mat6<S> m = Mat6<S>::Identity();
  m.template block<3, 3>(0, 3) = skew(l);
  return m;
}

}  // namespace soadyn
