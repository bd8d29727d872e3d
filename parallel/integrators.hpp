// Time stepping of one block of states (parallel/batch_tiles.hpp layout):
// semi-implicit Euler, explicit Euler and RK4 (parallel/rollout.hpp says
// which equations), joint damping as the force −d ⊙ v, configuration updates
// with ⊕ (core/joint.hpp: exponential maps and renormalised quaternions).
// Holds one scratch set per thread, sized once; stepping allocates nothing.
// A state whose dynamics fail at any stage of a step (BlockDynamics: e.g. a
// joint inertia too small to trust) fails that step with the dynamics' Failure.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
#include <stdexcept>
#include <vector>

#include "core/chain.hpp"
#include "parallel/batch_tiles.hpp"
#include "parallel/block_dynamics.hpp"
#include "parallel/rollout.hpp"

namespace soadyn {

template <typename S>
class BlockStepper {
 public:
  BlockStepper(const Chain<S>& model, std::size_t block_size, int threads)
      : model_(model), bs_(block_size), nq_(model.nq() * block_size), nv_(model.nv() * block_size) {
    for (int t = 0; t < threads; ++t) scratch_.emplace_back(nq_, nv_, bs_);
  }

  // With `frames` (the SIMD dynamics only: BlockDynamics::forward_with_frames)
  // the step's first dynamics evaluation, the one at its starting state (x as
  // given) under every integrator, also writes those frames.
  void step(Integrator integrator, BlockDynamics<S>& dyn, BlockView<S> x, S dt, int thread,
            const FramesRequest<S>* frames = nullptr) {
    Scratch& s = scratch_[static_cast<std::size_t>(thread)];
    copy(x.q, s.q_prev, nq_);
    copy(x.v, s.v_prev, nv_);
    std::fill(s.dynamics_failure.begin(), s.dynamics_failure.end(), Failure::kNone);
    switch (integrator) {
      case Integrator::kSemiImplicitEuler:
        // v ← v + dt β̇(q, v);  q ← q ⊕ dt v
        accelerations(dyn, x.q, x.v, x.tau, s, s.a, thread, frames);
        axpy(dt, s.a.data(), x.v, nv_);
        integrate(s.q_prev.data(), x.v, dt, x.q);
        break;
      case Integrator::kExplicitEuler:
        // q ← q ⊕ dt v;  v ← v + dt β̇(q, v)   (both from the old state)
        accelerations(dyn, x.q, x.v, x.tau, s, s.a, thread, frames);
        integrate(s.q_prev.data(), s.v_prev.data(), dt, x.q);
        axpy(dt, s.a.data(), x.v, nv_);
        break;
      case Integrator::kRk4: rk4(dyn, x, dt, s, thread, frames); break;
    }
  }

  // Classifies every slot of the block after a step (coordinate-major loops,
  // so the compiler vectorises them across states): failure(s) is the
  // dynamics' Failure if they failed in the step, else kNonFinite for NaN/inf,
  // kDiverged when |q|∞ or |v|∞ exceeds `limit`; outside_limits(s) when a
  // coordinate is outside the model's [lower, upper]. One pass over the rows
  // with three accumulators per slot: worst = max |x| (+∞ kept, NaN skipped),
  // nan = Σ (x − x) (NaN once any x is NaN or ±∞, else 0) and excess =
  // max(lower − q, q − upper) (> 0 outside), all plain max/add lane loops.
  void classify(const BlockView<S>& x, S limit, int thread) {
    Scratch& sc = scratch_[static_cast<std::size_t>(thread)];
    S* worst = sc.worst.data();
    S* nan = sc.nan.data();
    S* excess = sc.outside.data();
    std::fill_n(worst, bs_, S(0));
    std::fill_n(nan, bs_, S(0));
    std::fill_n(excess, bs_, -std::numeric_limits<S>::infinity());
    auto scan = [&](const S* row) {
      for (std::size_t i = 0; i < bs_; ++i) {
        const S a = std::abs(row[i]);
        worst[i] = a > worst[i] ? a : worst[i];
        nan[i] += row[i] - row[i];
      }
    };
    for (int j = 0; j < model_.nq(); ++j) {
      const S* row = x.q + static_cast<std::size_t>(j) * bs_;
      const S lo = model_.q_lower()[j], hi = model_.q_upper()[j];
      scan(row);
      for (std::size_t i = 0; i < bs_; ++i) {
        const S e = lo - row[i] > row[i] - hi ? lo - row[i] : row[i] - hi;
        excess[i] = e > excess[i] ? e : excess[i];
      }
    }
    for (int j = 0; j < model_.nv(); ++j) scan(x.v + static_cast<std::size_t>(j) * bs_);
    for (std::size_t i = 0; i < bs_; ++i)
      sc.failure[i] = sc.dynamics_failure[i] != Failure::kNone ? sc.dynamics_failure[i]
                      : nan[i] != S(0)                         ? Failure::kNonFinite
                      : worst[i] > limit                       ? Failure::kDiverged
                                                               : Failure::kNone;
  }
  Failure failure(std::size_t s, int thread) const {
    return scratch_[static_cast<std::size_t>(thread)].failure[s];
  }
  bool outside_limits(std::size_t s, int thread) const {
    return scratch_[static_cast<std::size_t>(thread)].outside[s] > S(0);
  }

  // JointLimitMode::kClamp (parallel/control_law.hpp): every 1-DOF coordinate
  // outside [lower, upper] is projected onto the limit and its velocity, when
  // it points further out, is zeroed. Runs after classify(), whose
  // outside_limits() then says which slots were clamped.
  void clamp_to_limits(BlockView<S> x) const {
    for (const Link<S>& l : model_.links()) {
      const Joint<S>& j = l.joint;
      if (j.nq != 1 || j.nv != 1) continue;
      const S lo = model_.q_lower()[j.iq], hi = model_.q_upper()[j.iq];
      S* q = x.q + static_cast<std::size_t>(j.iq) * bs_;
      S* v = x.v + static_cast<std::size_t>(j.iv) * bs_;
      for (std::size_t i = 0; i < bs_; ++i) {
        if (q[i] < lo) {
          q[i] = lo;
          v[i] = std::max(v[i], S(0));
        } else if (q[i] > hi) {
          q[i] = hi;
          v[i] = std::min(v[i], S(0));
        }
      }
    }
  }

  // Puts slot s back to its state before the last step (frozen trajectories,
  // padding); `thread` is the one that just stepped this block.
  void restore(BlockView<S> x, std::size_t s, int thread) const {
    const Scratch& sc = scratch_[static_cast<std::size_t>(thread)];
    for (std::size_t j = 0; j < nq_ / bs_; ++j) x.q[j * bs_ + s] = sc.q_prev[j * bs_ + s];
    for (std::size_t j = 0; j < nv_ / bs_; ++j) x.v[j * bs_ + s] = sc.v_prev[j * bs_ + s];
  }

 private:
  struct Scratch {
    Scratch(std::size_t nq, std::size_t nv, std::size_t bs)
        : q_prev(nq),
          v_prev(nv),
          q_stage(nq),
          v_stage(nv),
          tau_eff(nv),
          a(nv),
          v_sum(nv),
          a_sum(nv),
          worst(bs),
          nan(bs),
          outside(bs),
          failure(bs),
          dynamics_failure(bs),
          stage_failure(bs) {}
    std::vector<S> q_prev, v_prev, q_stage, v_stage, tau_eff, a, v_sum, a_sum;
    std::vector<S> worst, nan, outside;  // classify()'s accumulators (outside: the excess)
    // the step's verdict; one stage's dynamics; the first failure of the step's stages
    std::vector<Failure> failure, dynamics_failure;
    std::vector<StateStatus> stage_failure;
  };

  static void copy(const S* from, std::vector<S>& to, std::size_t n) {
    std::copy(from, from + n, to.begin());
  }
  static void axpy(S alpha, const S* x, S* y, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) y[i] += alpha * x[i];
  }

  // β̇(q, v) with the damping force: T − d ⊙ v (and the frames of q, v when asked).
  void accelerations(BlockDynamics<S>& dyn, const S* q, const S* v, const S* tau, Scratch& s,
                     std::vector<S>& out, int thread, const FramesRequest<S>* frames = nullptr) {
    for (int j = 0; j < model_.nv(); ++j) {
      const S d = model_.damping()[j];
      const std::size_t row = static_cast<std::size_t>(j) * bs_;
      for (std::size_t i = 0; i < bs_; ++i) s.tau_eff[row + i] = tau[row + i] - d * v[row + i];
    }
    const auto stride = static_cast<std::ptrdiff_t>(bs_);
    if (!frames)
      dyn.forward(q, v, s.tau_eff.data(), out.data(), bs_, stride, thread, s.stage_failure.data());
    else if (!dyn.forward_with_frames(q, v, s.tau_eff.data(), out.data(), bs_, stride, thread,
                                      s.stage_failure.data(), *frames))
      throw std::logic_error("BlockStepper: frames asked of dynamics without a frames pass");
    for (std::size_t i = 0; i < bs_; ++i)
      if (s.dynamics_failure[i] == Failure::kNone) s.dynamics_failure[i] = s.stage_failure[i].kind;
  }

  // q_out ← q ⊕ dt·v, joint by joint: 1-DOF joints as a vector update over
  // the block, the others state by state through core::integrate_configuration.
  void integrate(const S* q, const S* v, S dt, S* q_out) const {
    for (const Link<S>& l : model_.links()) {
      const Joint<S>& j = l.joint;
      if (j.nq == 1 && j.nv == 1) {
        const std::size_t rq = static_cast<std::size_t>(j.iq) * bs_;
        const std::size_t rv = static_cast<std::size_t>(j.iv) * bs_;
        for (std::size_t i = 0; i < bs_; ++i) q_out[rq + i] = q[rq + i] + dt * v[rv + i];
        continue;
      }
      S qi[7], vi[6], qo[7];
      for (std::size_t i = 0; i < bs_; ++i) {
        for (int k = 0; k < j.nq; ++k) qi[k] = q[static_cast<std::size_t>(j.iq + k) * bs_ + i];
        for (int k = 0; k < j.nv; ++k) vi[k] = v[static_cast<std::size_t>(j.iv + k) * bs_ + i];
        integrate_configuration(j, qi, vi, dt, qo);
        for (int k = 0; k < j.nq; ++k) q_out[static_cast<std::size_t>(j.iq + k) * bs_ + i] = qo[k];
      }
    }
  }

  // Classical RK4 on (q, v) with configuration stages q ⊕ c·dt·v_stage.
  void rk4(BlockDynamics<S>& dyn, BlockView<S> x, S dt, Scratch& s, int thread,
           const FramesRequest<S>* frames) {
    const S half = dt / S(2);
    // Stage 1 at (q, v).
    accelerations(dyn, x.q, x.v, x.tau, s, s.a, thread, frames);
    std::copy(s.v_prev.begin(), s.v_prev.end(), s.v_sum.begin());
    std::copy(s.a.begin(), s.a.end(), s.a_sum.begin());
    // Stages 2, 3 at the half step, 4 at the full step, each from the previous stage's slopes.
    const S c[3] = {half, half, dt};
    const S w[3] = {S(2), S(2), S(1)};
    for (int k = 0; k < 3; ++k) {
      // v_stage = v + c·a_prev_stage, q_stage = q ⊕ c·v_prev_stage (v_prev_stage = previous
      // v_stage)
      const std::vector<S>& v_slope = k == 0 ? s.v_prev : s.v_stage;
      integrate(s.q_prev.data(), v_slope.data(), c[k], s.q_stage.data());
      for (std::size_t i = 0; i < nv_; ++i) s.v_stage[i] = s.v_prev[i] + c[k] * s.a[i];
      accelerations(dyn, s.q_stage.data(), s.v_stage.data(), x.tau, s, s.a, thread);
      axpy(w[k], s.v_stage.data(), s.v_sum.data(), nv_);
      axpy(w[k], s.a.data(), s.a_sum.data(), nv_);
    }
    // q ← q ⊕ dt/6 Σ w v_k;  v ← v + dt/6 Σ w a_k
    integrate(s.q_prev.data(), s.v_sum.data(), dt / S(6), x.q);
    for (std::size_t i = 0; i < nv_; ++i) x.v[i] = s.v_prev[i] + dt / S(6) * s.a_sum[i];
  }

  const Chain<S>& model_;
  std::size_t bs_, nq_, nv_;
  std::vector<Scratch> scratch_;
};

}  // namespace soadyn
