// Internal: the control law of parallel/control_law.hpp evaluated on one
// block of states in structure-of-arrays form (parallel/batch_tiles.hpp),
// coordinate-major so that the loops vectorise across the block's states.
// One pass of the batched gravity kernel when gravity compensation is on;
// otherwise O(nv · block) arithmetic. Holds one scratch set per thread, sized
// once; evaluating allocates nothing.
#pragma once

#include <algorithm>
#include <cstddef>
#include <vector>

#include "core/chain.hpp"
#include "core/joint.hpp"
#include "parallel/batch_tiles.hpp"
#include "parallel/block_dynamics.hpp"
#include "parallel/control_law.hpp"

namespace soadyn {

template <typename S>
class BlockControlLaw {
 public:
  BlockControlLaw(const Chain<S>& model, const ControlLaw& law, std::size_t block_size, int threads,
                  int steps)
      : model_(model), law_(law), bs_(block_size), steps_(static_cast<std::size_t>(steps)) {
    for (int t = 0; t < threads; ++t)
      scratch_.emplace_back(static_cast<std::size_t>(model.nq()),
                            static_cast<std::size_t>(model.nv()), block_size);
  }

  // x.tau ← τ of the law at `step` for the states of `block`; when
  // `tau_given` x.tau already holds a feed-forward (a callback's) that takes
  // the place of u_ff. saturated[s] is set for the slots where sat clipped.
  // Each signal is gathered into a coordinate-major scratch (its layout
  // resolved once, not per state and joint), the step-independent ones only
  // when the thread moves to another block; the terms are then loops over
  // the block's lanes.
  void evaluate(BlockDynamics<S>& dyn, const BatchTiles<S>& tiles, std::size_t block,
                BlockView<S> x, int step, bool tau_given, int thread, unsigned char* saturated) {
    Scratch& sc = scratch_[static_cast<std::size_t>(thread)];
    const auto nq = static_cast<std::size_t>(model_.nq());
    const auto nv = static_cast<std::size_t>(model_.nv());
    const auto t = static_cast<std::size_t>(step);
    // No term and no callback: τ = 0 for the whole rollout, written at the
    // first step (nothing else writes x.tau) and within the limits (e ≥ 0,
    // core/chain).
    if (!tau_given && !law_.u_ff.given() && !law_.feedback()) {
      if (step == 0) std::fill_n(x.tau, nv * bs_, S(0));
      std::fill_n(saturated, bs_, static_cast<unsigned char>(0));
      return;
    }
    const bool new_block = sc.block != block;
    if (new_block) {
      sc.block = block;
      for (std::size_t s = 0; s < bs_; ++s) sc.sample[s] = tiles.state_of(block, s);
    }
    if (!tau_given) {
      if (law_.u_ff.given())
        gather(law_.u_ff, nv, t, sc, x.tau, true);
      else
        std::fill_n(x.tau, nv * bs_, S(0));
    }
    if (law_.gravity_compensation) {
      // g(q) = rnea(q, 0, 0)
      dyn.gravity(x.q, sc.g.data(), bs_, static_cast<std::ptrdiff_t>(bs_), thread);
      add(sc.g.data(), x.tau, nv * bs_);
    }
    if (law_.kp.given()) {
      // τ += Kp ∘ (q_ref ⊖ q)
      gather(law_.kp, nv, t, sc, sc.kp.data(), new_block);
      gather(law_.q_ref, nq, t, sc, sc.q_ref.data(), new_block);
      for (const Link<S>& l : model_.links()) add_stiffness(l.joint, x, sc);
    }
    if (law_.kd.given()) {
      // τ += Kd ∘ (v_ref − v)
      gather(law_.kd, nv, t, sc, sc.kd.data(), new_block);
      if (law_.v_ref.given()) gather(law_.v_ref, nv, t, sc, sc.v_ref.data(), new_block);
      const S* vr = law_.v_ref.given() ? sc.v_ref.data() : nullptr;
      for (std::size_t i = 0; i < nv * bs_; ++i)
        x.tau[i] += sc.kd[i] * ((vr ? vr[i] : S(0)) - x.v[i]);
    }
    // sat: clip each row to [−e, e].
    if (!law_.effort_limit) {
      std::fill_n(saturated, bs_, static_cast<unsigned char>(0));
      return;
    }
    S* clipped_any = sc.clipped.data();
    std::fill_n(clipped_any, bs_, S(0));
    for (std::size_t j = 0; j < nv; ++j) {
      const S e = model_.effort_limit()[static_cast<Eigen::Index>(j)];
      S* row = x.tau + j * bs_;
      for (std::size_t s = 0; s < bs_; ++s) {
        const S clipped = std::clamp(row[s], -e, e);
        clipped_any[s] = clipped != row[s] ? S(1) : clipped_any[s];
        row[s] = clipped;
      }
    }
    for (std::size_t s = 0; s < bs_; ++s) saturated[s] = clipped_any[s] != S(0);
  }

 private:
  struct Scratch {
    Scratch(std::size_t nq, std::size_t nv, std::size_t bs)
        : g(nv * bs),
          kp(nv * bs),
          kd(nv * bs),
          q_ref(nq * bs),
          v_ref(nv * bs),
          clipped(bs),
          sample(bs) {}
    std::vector<S> g, kp, kd, q_ref, v_ref;  // coordinate-major, n × block_size
    std::vector<S> clipped;                  // 1 for a slot whose τ sat clipped
    // The block whose step-independent signals and samples are gathered.
    std::size_t block = static_cast<std::size_t>(-1);
    std::vector<std::size_t> sample;  // the batch state behind each slot
  };

  static void add(const S* from, S* to, std::size_t n) {
    for (std::size_t i = 0; i < n; ++i) to[i] += from[i];
  }

  // out[j·bs + s] ← the signal's value j for the sample of slot s at step t:
  // a broadcast per coordinate when given once, else one row per slot. A
  // signal that does not change with the step is left as it is unless
  // `refresh` (out then holds it for this block already).
  void gather(const Signal& signal, std::size_t n, std::size_t t, const Scratch& sc, S* out,
              bool refresh) const {
    if (!refresh && signal.shape != Signal::Shape::kPerSampleStep) return;
    if (signal.shape == Signal::Shape::kOnce) {
      for (std::size_t j = 0; j < n; ++j) std::fill_n(out + j * bs_, bs_, S(signal.data[j]));
      return;
    }
    for (std::size_t s = 0; s < bs_; ++s) {
      const double* row = signal.at(sc.sample[s], t, n, steps_);
      for (std::size_t j = 0; j < n; ++j) out[j * bs_ + s] = S(row[j]);
    }
  }

  // τ += Kp ∘ (q_ref ⊖ q) for one joint's coordinates: over the lanes for a
  // 1-DOF joint, state by state through difference_configuration otherwise.
  void add_stiffness(const Joint<S>& j, BlockView<S> x, const Scratch& sc) const {
    const auto iq = static_cast<std::size_t>(j.iq), iv = static_cast<std::size_t>(j.iv);
    if (j.nq == 1 && j.nv == 1) {
      S* tau = x.tau + iv * bs_;
      const S* q = x.q + iq * bs_;
      const S* q_ref = sc.q_ref.data() + iq * bs_;
      const S* kp = sc.kp.data() + iv * bs_;
      for (std::size_t s = 0; s < bs_; ++s) tau[s] += kp[s] * (q_ref[s] - q[s]);
      return;
    }
    S q[7], q_ref[7], dq[6];
    for (std::size_t s = 0; s < bs_; ++s) {
      for (int k = 0; k < j.nq; ++k) {
        const std::size_t r = (iq + static_cast<std::size_t>(k)) * bs_ + s;
        q[k] = x.q[r];
        q_ref[k] = sc.q_ref[r];
      }
      difference_configuration(j, q, q_ref, dq);  // q ⊕ dq = q_ref
      for (int k = 0; k < j.nv; ++k) {
        const std::size_t r = (iv + static_cast<std::size_t>(k)) * bs_ + s;
        x.tau[r] += sc.kp[r] * dq[k];
      }
    }
  }

  const Chain<S>& model_;
  const ControlLaw& law_;
  std::size_t bs_, steps_;
  std::vector<Scratch> scratch_;
};

}  // namespace soadyn
