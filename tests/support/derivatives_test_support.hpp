// Shared by the derivative tests (tests/*/*derivatives*_test.cpp): the models
// they sweep, central finite differences in the tangent space of the
// configuration, and a chain whose dynamics cannot be computed. Column c of a configuration
// derivative is
//   [f(θ ⊕ h e_c) − f(θ ⊕ (−h) e_c)] / 2h,
// with ⊕ = integrate_configuration joint by joint (core/joint.hpp), the
// convention of core/joint_derivatives.hpp.
#pragma once

#include <cstdint>
#include <functional>
#include <vector>

#include <Eigen/Geometry>

#include "core/chain.hpp"
#include "core/joint.hpp"
#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {

// The chains of the inverse and forward dynamics derivative tests: the bundled
// arms, the humanoid arm and the ball-joint chain, every joint type, random
// mixed chains of 1 to 12 links, armature and a 12-link revolute/prismatic chain.
inline std::vector<Chain<double>> derivatives_test_models() {
  std::vector<Chain<double>> m = bundled_arms();
  for (const char* file : {"humanoid_arm.json", "spherical_chain.json"})
    m.push_back(load_model(model_path(file)));
  m.push_back(load_model(data_path("every_joint.json")));
  for (int n : {1, 2, 7, 12})
    m.push_back(random_mixed_chain(n, 60 + static_cast<std::uint64_t>(n)));
  m.push_back(with_joint_limits(random_mixed_chain(7, 8), JointLimits{.armature = 0.15}));
  m.push_back(random_rp_chain(12, 5));
  return m;
}

// θ ⊕ h e_c: only the joint owning velocity coordinate c moves.
template <typename S>
VecX<S> perturbed_configuration(const Chain<S>& model, const VecX<S>& q, int c, S h) {
  VecX<S> out = q;
  for (const Link<S>& l : model.links()) {
    const Joint<S>& j = l.joint;
    if (c < j.iv || c >= j.iv + j.nv) continue;
    SmallVec<S> e = SmallVec<S>::Zero(j.nv);
    e[c - j.iv] = S(1);
    integrate_configuration(j, q.data() + j.iq, e.data(), h, out.data() + j.iq);
  }
  return out;
}

// Tangent coordinates d of q1 relative to q0 (q1 ≈ q0 ⊕ d) for one joint,
// accurate to O(|d|²) with an error even in d, which central differences
// cancel: the coordinate change for the vector joints, else
// H*ᵀ [log(R0ᵀ R1); R0ᵀ (p1 − p0)] from the joint transforms (H* has
// orthonormal columns for the spherical, planar and free joints).
template <typename S>
SmallVec<S> joint_difference(const Joint<S>& j, const S* q0, const S* q1) {
  if (j.type != JointType::kSpherical && j.type != JointType::kPlanar &&
      j.type != JointType::kFree) {
    SmallVec<S> d(j.nv);
    for (int k = 0; k < j.nv; ++k) d[k] = q1[k] - q0[k];
    return d;
  }
  const Transform<S> X0 = joint_transform(j, q0), X1 = joint_transform(j, q1);
  const Eigen::AngleAxis<S> r(Mat3<S>(X0.R.transpose() * X1.R));
  const Vec6<S> twist = spatial<S>(r.angle() * r.axis(), X0.R.transpose() * (X1.p - X0.p));
  return joint_matrix(j, q0).transpose() * twist;
}

// joint_difference for every joint: an nv-vector.
template <typename S>
VecX<S> configuration_difference(const Chain<S>& model, const VecX<S>& q0, const VecX<S>& q1) {
  VecX<S> d(model.nv());
  for (const Link<S>& l : model.links())
    d.segment(l.joint.iv, l.joint.nv) =
        joint_difference(l.joint, q0.data() + l.joint.iq, q1.data() + l.joint.iq);
  return d;
}

// ∂f/∂θ in the tangent space (f: nq-vector ↦ m-vector), m × nv.
template <typename S>
MatX<S> tangent_difference(const Chain<S>& model, const VecX<S>& q, S h,
                           const std::function<VecX<S>(const VecX<S>&)>& f) {
  MatX<S> J;
  for (int c = 0; c < model.nv(); ++c) {
    const VecX<S> d =
        (f(perturbed_configuration(model, q, c, h)) - f(perturbed_configuration(model, q, c, -h))) /
        (S(2) * h);
    if (c == 0) J.resize(d.size(), model.nv());
    J.col(c) = d;
  }
  return J;
}

// ∂f/∂x for a vector argument, m × size(x).
template <typename S>
MatX<S> vector_difference(const VecX<S>& x, S h, const std::function<VecX<S>(const VecX<S>&)>& f) {
  MatX<S> J;
  for (Eigen::Index c = 0; c < x.size(); ++c) {
    VecX<S> xp = x, xm = x;
    xp[c] += h;
    xm[c] -= h;
    const VecX<S> d = (f(xp) - f(xm)) / (S(2) * h);
    if (c == 0) J.resize(d.size(), x.size());
    J.col(c) = d;
  }
  return J;
}

// Two revolute links whose tip has neither mass nor inertia: its joint
// inertia D(k) is 0 in every state, so the dynamics fail naming joint 'j1'.
inline Chain<double> massless_tip_chain() {
  return ChainBuilder<double>("massless_tip")
      .add_link("l0", "j0", JointType::kRevolute, Transform<double>{},
                RigidInertia<double>{2.0, {0, 0, 0.2}, Mat3<double>::Identity() * 0.01})
      .add_link("tip", "j1", JointType::kRevolute, {Mat3<double>::Identity(), {0, 0, 0.4}},
                RigidInertia<double>{}, Vec3<double>::UnitY())
      .build();
}

}  // namespace soadyn::test
