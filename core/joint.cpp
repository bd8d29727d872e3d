#include "core/joint.hpp"

#include <cmath>

namespace soadyn {

int config_size(JointType type) {
  switch (type) {
    case JointType::kRevolute:
    case JointType::kPrismatic: return 1;
    case JointType::kCylindrical:
    case JointType::kUniversal: return 2;
    case JointType::kPlanar: return 3;
    case JointType::kSpherical: return 4;
    case JointType::kFree: return 7;
  }
  return 0;
}

int velocity_size(JointType type) {
  switch (type) {
    case JointType::kRevolute:
    case JointType::kPrismatic: return 1;
    case JointType::kCylindrical:
    case JointType::kUniversal: return 2;
    case JointType::kPlanar:
    case JointType::kSpherical: return 3;
    case JointType::kFree: return 6;
  }
  return 0;
}

std::string_view joint_type_name(JointType type) {
  switch (type) {
    case JointType::kRevolute: return "revolute";
    case JointType::kPrismatic: return "prismatic";
    case JointType::kCylindrical: return "cylindrical";
    case JointType::kUniversal: return "universal";
    case JointType::kSpherical: return "spherical";
    case JointType::kPlanar: return "planar";
    case JointType::kFree: return "free";
  }
  return "?";
}

bool parse_joint_type(std::string_view name, JointType& out) {
  for (JointType t :
       {JointType::kRevolute, JointType::kPrismatic, JointType::kCylindrical, JointType::kUniversal,
        JointType::kSpherical, JointType::kPlanar, JointType::kFree}) {
    if (joint_type_name(t) == name) {
      out = t;
      return true;
    }
  }
  return false;
}

namespace {

template <typename S>
Mat3<S> axis_rotation(const Vec3<S>& axis, S angle) {
  return Eigen::AngleAxis<S>(angle, axis).toRotationMatrix();
}

// Unit quaternion stored (w, x, y, z), normalised on use.
template <typename S>
Mat3<S> quaternion_rotation(const S* wxyz) {
  return Eigen::Quaternion<S>(wxyz[0], wxyz[1], wxyz[2], wxyz[3]).normalized().toRotationMatrix();
}

// sin(x)/x, also at x = 0 (below 1e-5 the series' remainder x⁴/120 < 1e-22).
template <typename S>
S sinc(S x) {
  using std::abs;
  using std::sin;
  return abs(x) < S(1e-5) ? S(1) - x * x / S(6) : sin(x) / x;
}

// exp of the rotation vector r as a unit quaternion: (cos(θ/2), sin(θ/2)/θ · r).
template <typename S>
Eigen::Quaternion<S> quaternion_exp(const Vec3<S>& r) {
  using std::cos;
  const S half = r.norm() / S(2);
  const S k = sinc(half) / S(2);
  return Eigen::Quaternion<S>(cos(half), k * r.x(), k * r.y(), k * r.z());
}

// q ← q ⊗ exp(ω dt) for a body-frame angular velocity; renormalised.
template <typename S>
void integrate_quaternion(const S* q, const Vec3<S>& w_dt, S* out) {
  Eigen::Quaternion<S> r = Eigen::Quaternion<S>(q[0], q[1], q[2], q[3]) * quaternion_exp(w_dt);
  r.normalize();
  out[0] = r.w();
  out[1] = r.x();
  out[2] = r.y();
  out[3] = r.z();
}

// Left Jacobian of SO(3): the body-frame displacement of exp over a constant twist,
//   J(r) = I + (1 − cos θ)/θ² r̃ + (θ − sin θ)/θ³ r̃².
// NOTE: 1 − cos θ is evaluated as 2 sin²(θ/2), and (θ − sin θ)/θ³ by its series
// below θ = 0.05 (remainder θ⁸/39916800, times |r̃²| = θ², < 1e-21): the direct
// forms cancel catastrophically for the small rotations of one time step.
template <typename S>
Mat3<S> so3_left_jacobian(const Vec3<S>& r) {
  using std::sin;
  const S t = r.norm();
  const Mat3<S> K = skew(r);
  const S s = sinc(t / S(2));
  const S c1 = s * s / S(2);
  const S t2 = t * t;
  const S c2 = t < S(0.05)
                   ? S(1) / S(6) - t2 * (S(1) / S(120) - t2 * (S(1) / S(5040) - t2 / S(362880)))
                   : (t - sin(t)) / (t2 * t);
  return Mat3<S>::Identity() + c1 * K + c2 * K * K;
}

}  // namespace

template <typename S>
Transform<S> joint_transform(const Joint<S>& j, const S* q) {
  Transform<S> X;
  switch (j.type) {
    case JointType::kRevolute: X.R = axis_rotation(j.axis, q[0]); break;
    case JointType::kPrismatic: X.p = j.axis * q[0]; break;
    case JointType::kCylindrical:
      X.R = axis_rotation(j.axis, q[0]);
      X.p = j.axis * q[1];
      break;
    case JointType::kUniversal:
      X.R = axis_rotation(j.axis, q[0]) * axis_rotation(j.axis2, q[1]);
      break;
    case JointType::kSpherical: X.R = quaternion_rotation(q); break;
    case JointType::kPlanar:
      X.R = axis_rotation<S>(Vec3<S>::UnitZ(), q[2]);
      X.p = Vec3<S>(q[0], q[1], S(0));
      break;
    case JointType::kFree:
      X.p = Vec3<S>(q[0], q[1], q[2]);
      X.R = quaternion_rotation(q + 3);
      break;
  }
  return X;
}

template <typename S>
JointMatrix<S> joint_matrix(const Joint<S>& j, const S* q) {
  JointMatrix<S> H = JointMatrix<S>::Zero(6, j.nv);
  switch (j.type) {
    case JointType::kRevolute: H.col(0).template head<3>() = j.axis; break;
    case JointType::kPrismatic: H.col(0).template tail<3>() = j.axis; break;
    case JointType::kCylindrical:
      H.col(0).template head<3>() = j.axis;
      H.col(1).template tail<3>() = j.axis;
      break;
    case JointType::kUniversal:
      // ω_rel = Rot(axis2, θ2)ᵀ axis θ̇1 + axis2 θ̇2, in the child frame.
      H.col(0).template head<3>() = axis_rotation(j.axis2, q[1]).transpose() * j.axis;
      H.col(1).template head<3>() = j.axis2;
      break;
    case JointType::kSpherical: H.template topRows<3>().setIdentity(); break;
    case JointType::kPlanar:
      H(2, 0) = S(1);
      H(3, 1) = S(1);
      H(4, 2) = S(1);
      break;
    case JointType::kFree: H.setIdentity(); break;
  }
  return H;
}

template <typename S>
Vec6<S> joint_matrix_rate_times_velocity(const Joint<S>& j, const S* q, const S* v) {
  Vec6<S> c = Vec6<S>::Zero();
  if (j.type == JointType::kUniversal) {
    // d/dt [Rot(axis2, θ2)ᵀ axis] θ̇1 = (Rot(axis2, θ2)ᵀ axis θ̇1) × (axis2 θ̇2)
    const Vec3<S> w1 = axis_rotation(j.axis2, q[1]).transpose() * j.axis * v[0];
    angular(c) = w1.cross(j.axis2 * v[1]);
  }
  return c;
}

template <typename S>
void integrate_configuration(const Joint<S>& j, const S* q, const S* v, S dt, S* out) {
  using std::cos;
  using std::sin;
  switch (j.type) {
    case JointType::kRevolute:
    case JointType::kPrismatic:
    case JointType::kCylindrical:
    case JointType::kUniversal:
      for (int i = 0; i < j.nq; ++i) out[i] = q[i] + v[i] * dt;
      break;
    case JointType::kSpherical:
      integrate_quaternion<S>(q, Vec3<S>(v[0] * dt, v[1] * dt, v[2] * dt), out);
      break;
    case JointType::kPlanar: {
      // SE(2) exponential of the body twist (ω_z, v_x, v_y)·dt.
      // sin(t)/t and (1 − cos t)/t = sin(t/2) · sinc(t/2), free of cancellation.
      const S t = v[0] * dt;
      const S sx = sinc(t);
      const S cx = sin(t / S(2)) * sinc(t / S(2));
      const S bx = (sx * v[1] - cx * v[2]) * dt;  // displacement in the body frame
      const S by = (cx * v[1] + sx * v[2]) * dt;
      const S c0 = cos(q[2]);
      const S s0 = sin(q[2]);
      out[0] = q[0] + c0 * bx - s0 * by;
      out[1] = q[1] + s0 * bx + c0 * by;
      out[2] = q[2] + t;
      break;
    }
    case JointType::kFree: {
      // SE(3) exponential of the body twist (ω, v)·dt.
      const Vec3<S> r = Vec3<S>(v[0], v[1], v[2]) * dt;
      const Vec3<S> d =
          quaternion_rotation(q + 3) * (so3_left_jacobian(r) * Vec3<S>(v[3], v[4], v[5]) * dt);
      for (int i = 0; i < 3; ++i) out[i] = q[i] + d[i];
      integrate_quaternion(q + 3, r, out + 3);
      break;
    }
  }
}

template <typename S>
void neutral_configuration(const Joint<S>& j, S* q) {
  for (int i = 0; i < j.nq; ++i) q[i] = S(0);
  if (j.type == JointType::kSpherical) q[0] = S(1);
  if (j.type == JointType::kFree) q[3] = S(1);
}

#define SOADYN_INSTANTIATE(S)                                                             \
  template Transform<S> joint_transform(const Joint<S>&, const S*);                       \
  template JointMatrix<S> joint_matrix(const Joint<S>&, const S*);                        \
  template Vec6<S> joint_matrix_rate_times_velocity(const Joint<S>&, const S*, const S*); \
  template void integrate_configuration(const Joint<S>&, const S*, const S*, S, S*);      \
  template void neutral_configuration(const Joint<S>&, S*);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
