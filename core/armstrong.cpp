#include "core/armstrong.hpp"

#include <Eigen/LU>

#include "core/error.hpp"
#include "core/kinematics.hpp"
#include "core/rnea.hpp"

namespace soadyn {

namespace {

template <typename S>
void check_spherical_chain(const Chain<S>& model) {
  for (int i = 0; i < model.n_links(); ++i) {
    const Link<S>& l = model.link(i);
    if (l.joint.type != JointType::kSpherical)
      throw ModelError("joint '" + l.joint_name + "' is " +
                       std::string(joint_type_name(l.joint.type)) +
                       ": Armstrong's algorithm needs a chain of spherical joints");
    if (!model.armature().segment(l.joint.iv, 3).isZero())
      throw ModelError("joint '" + l.joint_name +
                       "' has armature: Armstrong's decomposition (Eq. 47) assumes none");
  }
}

}  // namespace

template <typename S>
void armstrong_fd(const Chain<S>& model, Workspace<S>& ws, ArmstrongWorkspace<S>& aws,
                  const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau, VecOut<S> qdd) {
  check_spherical_chain(model);
  check_vector<S>(tau, model.nv(), "tau");
  check_size(qdd.size(), model.nv(), "qdd");
  const int n = model.n_links();
  // T̄ = T − 𝔆; for a spherical joint T̄(k) = N(k), the joint's moment
  subtract_bias_force(model, ws, q, v, tau, ws.bias);
  update_joint_frames(model, ws, q);

  // tip-to-base (paper: k = 1 … n), Eq. 48 with Ω_F(0) = 0, Υ_F(0) = 0
  Mat3<S> Omega_F = Mat3<S>::Zero();  // Ω_F(k−1), then Ω_F(k); link k's frame once rotated
  Vec3<S> Upsilon_F = Vec3<S>::Zero();
  Vec3<S> N_outboard = Vec3<S>::Zero();  // N(k−1)
  for (int i = n - 1; i >= 0; --i) {
    const RigidInertia<S>& body = model.link(i).inertia;
    const Vec3<S> N = ws.bias.template segment<3>(model.link(i).joint.iv);
    // Ω_F(k−1), Υ_F(k−1), N(k−1) in link k's frame; l̃ = l̃(k, k−1)
    Mat3<S> l_tilde = Mat3<S>::Zero();
    if (i + 1 < n) {
      const Transform<S>& X = ws.X[i + 1];
      Omega_F = X.R * Omega_F * X.R.transpose();
      Upsilon_F = X.R * Upsilon_F;
      N_outboard = X.R * N_outboard;
      l_tilde = skew(X.p);
    }
    // Γ(k) = [𝒥(k) − l̃ Ω_F(k−1) l̃]⁻¹
    const Mat3<S> Gamma_inv = body.I_origin() - l_tilde * Omega_F * l_tilde;
    const Eigen::FullPivLU<Mat3<S>> lu(Gamma_inv);
    if (!lu.isInvertible() || !Gamma_inv.allFinite())
      throw NumericalError("joint '" + model.link(i).joint_name +
                           "': Γ(k)⁻¹ = 𝒥 − l̃ Ω_F l̃ is singular");
    const Mat3<S> Gamma = lu.inverse();
    // ℒ(k) = −[l̃ Ω_F(k−1) + m(k) p̃(k)]
    const Mat3<S> L = -(l_tilde * Omega_F + body.mass * skew(body.com));
    // Ω_ω(k) = Γ(k) ℒ(k),  Υ_ω(k) = Γ(k) [−l̃ Υ_F(k−1) + N(k) − N(k−1)]
    aws.Omega_omega[i] = Gamma * L;
    aws.Upsilon_omega[i] = Gamma * (-(l_tilde * Upsilon_F) + N - N_outboard);
    // Ω_F(k) = Ω_F(k−1) + m(k) I − ℒ*(k) Γ(k) ℒ(k),  Υ_F(k) = Υ_F(k−1) − ℒ*(k) Υ_ω(k)
    Omega_F += body.mass * Mat3<S>::Identity() - L.transpose() * Gamma * L;
    Upsilon_F -= L.transpose() * aws.Upsilon_omega[i];
    N_outboard = N;
  }

  // base-to-tip (paper: k = n … 1), α(n+1) = 0
  Vec6<S> alpha_parent = Vec6<S>::Zero();
  for (int i = 0; i < n; ++i) {
    // α⁺(k) = φ*(k+1, k) α(k+1); the joint passes no linear motion: v̇(k) = v̇⁺(k)
    const Vec6<S> alpha_plus = ws.X[i].motion_to_child(alpha_parent);
    const Vec3<S> v_dot = linear(alpha_plus);
    // Eq. 47: ω̇(k) = Ω_ω(k) v̇(k) + Υ_ω(k);  β̇(k) = ω̇(k) − ω̇⁺(k)
    const Vec3<S> w_dot = aws.Omega_omega[i] * v_dot + aws.Upsilon_omega[i];
    qdd.template segment<3>(model.link(i).joint.iv) = w_dot - angular(alpha_plus);
    alpha_parent = spatial<S>(w_dot, v_dot);
  }
}

#define SOADYN_INSTANTIATE(S)                                                        \
  template void armstrong_fd(const Chain<S>&, Workspace<S>&, ArmstrongWorkspace<S>&, \
                             const VecIn<S>&, const VecIn<S>&, const VecIn<S>&, VecOut<S>);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
