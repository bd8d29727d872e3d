// The control law a rollout evaluates inside its stepping loop, batched over
// the states of one block (parallel/batch_tiles.hpp layout), at the start of
// every step and held over the step (zero-order hold, also across RK4 stages):
//
//   τ = sat( u_ff(t) + Kp ∘ (q_ref(t) ⊖ q) + Kd ∘ (v_ref(t) − v) + g(q) )
//
// every term optional and combinable; ⊖ is the configuration difference
// (core/joint.hpp difference_configuration: q ⊕ (q_ref ⊖ q) = q_ref, quaternion
// joints included); g(q) = rnea(q, 0, 0), the gravity torque, from the batched
// gravity kernel (parallel/block_dynamics.hpp, simd/kernels/gravity_kernel.hpp)
// when gravity_compensation;
// sat clips each coordinate to the model's effort limit [−e, e] (URDF
// `effort`, +∞ when absent) when effort_limit. The model's viscous damping
// −d ∘ v is added outside the saturation by the integrator
// (parallel/integrators.hpp), as a joint friction would be.
//
// Signals (u_ff, q_ref, v_ref) are given per sample and step (B, T, n), per
// sample (B, n) or once (n); gains (Kp, Kd) per sample (B, nv) or once (nv),
// all row-major, batch-first, caller-owned and read during the rollout only.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/chain.hpp"

namespace soadyn {

struct Signal {
  enum class Shape { kOnce, kPerSample, kPerSampleStep };
  const double* data = nullptr;  // nullptr: the term is absent
  Shape shape = Shape::kOnce;

  bool given() const { return data != nullptr; }
  // The n values for `sample` at `step` of a rollout of `steps` steps.
  const double* at(std::size_t sample, std::size_t step, std::size_t n, std::size_t steps) const {
    switch (shape) {
      case Shape::kOnce: return data;
      case Shape::kPerSample: return data + sample * n;
      case Shape::kPerSampleStep: return data + (sample * steps + step) * n;
    }
    return data;
  }
  // at(sample + 1, …) − at(sample, …).
  std::size_t sample_stride(std::size_t n, std::size_t steps) const {
    return shape == Shape::kOnce ? 0 : shape == Shape::kPerSample ? n : steps * n;
  }
  // Number of doubles behind `data` for a batch of B over `steps` steps.
  std::size_t size(std::size_t batch, std::size_t steps, std::size_t n) const;
};

struct ControlLaw {
  Signal u_ff;   // nv: feed-forward torques
  Signal q_ref;  // nq: reference configuration (needs kp, and kp needs it)
  Signal v_ref;  // nv: reference velocity (needs kd; kd alone damps towards v = 0)
  Signal kp;     // nv, ≥ 0: once or per sample
  Signal kd;     // nv, ≥ 0: once or per sample
  bool gravity_compensation = false;
  bool effort_limit = true;

  // Whether τ depends on the state (anything but u_ff and saturation).
  bool feedback() const { return kp.given() || kd.given() || gravity_compensation; }
};

// Throws InputError, naming the argument and the index, for a gain given
// per sample and step, kp without q_ref (or q_ref without kp), v_ref without
// kd, a non-finite value, a negative gain, or a quaternion in q_ref that is
// not of unit norm. The shapes are the caller's (the pointers carry none).
void validate_control_law(const Chain<double>& model, const ControlLaw& law, int batch, int steps);

// How a rollout treats the joint limits [q_lower, q_upper] (core/chain.hpp).
enum class JointLimitMode {
  kIgnore,  // not enforced; steps spent outside are counted per trajectory
  kClamp,   // after each step a coordinate outside is projected onto its limit and its
            // velocity component pointing further out is zeroed (1-DOF joints; the limits
            // of multi-DOF joints are ±∞); the steps this happened are counted
};
// "ignore" | "clamp"; throws InputError otherwise.
JointLimitMode parse_joint_limit_mode(const std::string& name);

}  // namespace soadyn
