// Batch rollouts: B trajectories of one chain integrated for T steps, spread
// over threads, with per-trajectory failure flags.
//
// Per step and per trajectory: the control gives τ, the model's viscous joint
// damping adds −d ⊙ v, forward dynamics gives β̇ (armature is part of the
// joint inertia), and the integrator advances (q, v):
//   semi-implicit Euler  v ← v + dt β̇(q, v);   q ← q ⊕ dt v      (symplectic)
//   explicit Euler       q ← q ⊕ dt v;          v ← v + dt β̇(q, v)  (for comparison)
//   RK4                  the classical four stages, configuration stages taken
//                        with ⊕ (exponential maps for quaternion joints).
// Joint limits (RolloutOptions::joint_limits) are ignored — each trajectory
// counts the steps at which any coordinate is outside the model's [lower,
// upper] (limit_violations) — or clamped (parallel/control_law.hpp).
// A trajectory that becomes non-finite, or whose |v|∞ or |q|∞ exceeds
// divergence_limit, is flagged with the step it happened and frozen at its
// last good state; the others go on.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "core/chain.hpp"
#include "core/status.hpp"
#include "parallel/control_law.hpp"
#include "parallel/for_each_block.hpp"

namespace soadyn {

enum class Integrator { kSemiImplicitEuler, kRk4, kExplicitEuler };
std::string_view integrator_name(Integrator integrator);
// "semi-implicit" | "rk4" | "euler"; throws InputError otherwise.
Integrator parse_integrator(std::string_view name);

enum class Precision { kF64, kF32 };

// The whole batch at one step, batch-first (B, n) row-major, for callbacks
// (called on the calling thread before each step). The pointers are valid
// during the call only. A trajectory whose τ row is not finite fails with
// Failure::kControlNonFinite at that step; the others run on. An exception
// thrown by the callback propagates out of rollout().
struct BatchView {
  int step;     // steps already taken
  double time;  // step · dt
  int batch, nq, nv;
  const double* q;  // B × nq
  const double* v;  // B × nv
  double* tau;      // B × nv, to be filled by the callback
};
using ControlCallback = std::function<void(const BatchView&)>;

// The torques of every step: the control law (parallel/control_law.hpp:
// feed-forward, PD on references, gravity compensation, saturation), with a
// callback's τ taking the place of the feed-forward when given. Controls{}
// is τ = 0.
struct Controls {
  ControlLaw law;
  ControlCallback callback;
};

struct RolloutOptions {
  double dt = 1e-3;
  int steps = 1000;
  Integrator integrator = Integrator::kSemiImplicitEuler;
  Precision precision = Precision::kF64;
  ParallelOptions parallel;
  // Record the state after every k-th step and after the last one: ⌈T/k⌉
  // records (the last at step T); 0 records only the final state; k > T is an error.
  int record_every = 1;
  JointLimitMode joint_limits = JointLimitMode::kIgnore;
  // Frames (indices into model.frames()) whose world poses and spatial
  // velocities are recorded (with the SIMD kernels: read off the next step's
  // AB kernel pass at the recorded state, the last record by the batched
  // frames kernel, parallel/rollout_frames.hpp; else by core
  // forward_kinematics, frame_pose and velocities_and_coriolis per state).
  std::vector<int> record_frames;
  double divergence_limit = 1e6;
  // Use the batched SIMD kernels when built (else the scalar reference).
  bool use_simd = true;
  // Called after each step with the steps done so far: on the calling thread
  // with a callback; else by the thread stepping block 0 (the blocks are
  // carried through all steps, each by one thread).
  std::function<void(int)> progress;
  // When set and it becomes true, the rollout stops between steps and throws
  // RolloutCancelled.
  const std::atomic<bool>* cancel = nullptr;
};

class RolloutCancelled : public std::runtime_error {
 public:
  explicit RolloutCancelled(int steps_done)
      : std::runtime_error("rollout cancelled after " + std::to_string(steps_done) + " steps") {}
};

struct RolloutResult {
  int batch = 0, nq = 0, nv = 0, records = 0;
  std::vector<int> recorded_steps;  // the step count after which each record was taken
  std::vector<double> q;            // B × records × nq
  std::vector<double> v;            // B × records × nv
  // B × records × frames × 7: position, then the unit quaternion (w, x, y, z)
  // with w ≥ 0, base ← frame, in the base frame.
  std::vector<double> frame_poses;
  // B × records × frames × 6: the frame's spatial velocity [ω; v] in its own
  // axes, v the velocity of its origin (docs/conventions.md).
  std::vector<double> frame_velocities;
  std::vector<Failure> failure;       // B (core/status.hpp codes)
  std::vector<int> failed_step;       // B, −1 when the trajectory never failed
  std::vector<int> limit_violations;  // B: steps outside the limits (ignore) or clamped (clamp)
  std::vector<int> saturated_steps;   // B: steps at which the effort limit clipped τ
  double seconds = 0;                 // wall time of the stepping loop
  const char* engine = "";            // "reference" or the SIMD ISA

  int failures() const;
  double states_steps_per_second(int steps) const { return batch * double(steps) / seconds; }
};

// The step counts after which a rollout with these options records:
// ⌈T/k⌉ entries for record_every = k (every k-th step and the last), one (T)
// for record_every = 0.
std::vector<int> recorded_steps(const RolloutOptions& options);

// q0: B × nq, v0: B × nv (batch-first). Throws InputError for bad shapes,
// non-finite initial states, dt ≤ 0, steps < 1, B < 1, record_every > steps
// or a bad control law (validate_control_law).
RolloutResult rollout(const Chain<double>& model, int batch, const double* q0, const double* v0,
                      const Controls& controls, const RolloutOptions& options);

// Caller-owned results, batch-first, R = recorded_steps(options).size(), F =
// record_frames.size(); layouts as in RolloutResult (failure as Failure codes).
// Nothing is allocated for results. Everything is checked before a buffer is
// written; if the rollout throws while stepping (a callback's exception,
// cancellation) q, v, frame_poses and frame_velocities hold the records taken so far and the
// per-trajectory arrays are untouched.
struct RolloutBuffers {
  double* q = nullptr;                       // B × R × nq
  double* v = nullptr;                       // B × R × nv
  double* frame_poses = nullptr;             // B × R × F × 7 (may be null when F = 0)
  std::int32_t* failure = nullptr;           // B
  std::int32_t* failed_step = nullptr;       // B
  std::int32_t* limit_violations = nullptr;  // B
  std::int32_t* saturated_steps = nullptr;   // B
  double* frame_velocities = nullptr;        // B × R × F × 6 (null: not recorded)
};
struct RolloutRun {
  double seconds = 0;       // wall time of the stepping loop
  const char* engine = "";  // "reference" or the SIMD ISA
};
RolloutRun rollout(const Chain<double>& model, int batch, const double* q0, const double* v0,
                   const Controls& controls, const RolloutOptions& options,
                   const RolloutBuffers& out);

}  // namespace soadyn
