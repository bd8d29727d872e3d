// Internal: the control law of parallel/control_law.hpp evaluated on one
// block of states in structure-of-arrays form (parallel/batch_tiles.hpp),
// coordinate-major so that the loops vectorise across the block's states.
// One pass of the batched gravity kernel when gravity compensation is on;
// otherwise O(nv · block) arithmetic. Holds one scratch set per thread, sized
// once; evaluating allocates nothing.
#pragma once

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <limits>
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
    if (law_.gravity_compensation)  // g(q) = rnea(q, 0, 0)
      dyn.gravity(x.q, sc.g.data(), bs_, static_cast<std::ptrdiff_t>(bs_), thread);
    if (law_.kp.given()) {
      gather(law_.kp, nv, t, sc, sc.kp.data(), new_block);
      gather(law_.q_ref, nq, t, sc, sc.q_ref.data(), new_block);
      for (const Link<S>& l : model_.links()) configuration_error(l.joint, x, sc);
    }
    if (law_.kd.given()) {
      gather(law_.kd, nv, t, sc, sc.kd.data(), new_block);
      if (law_.v_ref.given()) gather(law_.v_ref, nv, t, sc, sc.v_ref.data(), new_block);
    }
    // One pass per coordinate row: τ += g;  τ += Kp ∘ (q_ref ⊖ q);
    // τ += Kd ∘ (v_ref − v);  then sat clips τ to [−e, e].
    S* clipped_any = sc.clipped.data();
    std::fill_n(clipped_any, bs_, S(0));
    for (std::size_t j = 0; j < nv; ++j) {
      const std::size_t r = j * bs_;
      const Terms terms{law_.gravity_compensation ? sc.g.data() + r : nullptr,
                        law_.kp.given() ? sc.kp.data() + r : nullptr,
                        sc.dq.data() + r,
                        law_.kd.given() ? sc.kd.data() + r : nullptr,
                        law_.v_ref.given() ? sc.v_ref.data() + r : nullptr,
                        x.v + r};
      const S e = law_.effort_limit ? model_.effort_limit()[static_cast<Eigen::Index>(j)]
                                    : std::numeric_limits<S>::infinity();
      add_terms(terms, e, x.tau + r, clipped_any);
    }
    for (std::size_t s = 0; s < bs_; ++s) saturated[s] = clipped_any[s] > S(0);
  }

 private:
  struct Scratch {
    Scratch(std::size_t nq, std::size_t nv, std::size_t bs)
        : g(nv * bs),
          kp(nv * bs),
          dq(nv * bs),
          kd(nv * bs),
          q_ref(nq * bs),
          v_ref(nv * bs),
          clipped(bs),
          sample(bs) {}
    std::vector<S> g, kp, dq, kd, q_ref, v_ref;  // coordinate-major, n × block_size
    std::vector<S> clipped;  // per slot the largest |τ| − e (> 0: sat clipped)
    // The block whose step-independent signals and samples are gathered.
    std::size_t block = static_cast<std::size_t>(-1);
    std::vector<std::size_t> sample;  // the batch state behind each slot
  };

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
    // signal.at(sample, t) = at(0, t) + sample · sample_stride, resolved once
    const double* first = signal.at(0, t, n, steps_);
    const std::size_t stride = signal.sample_stride(n, steps_);
    for (std::size_t s = 0; s < bs_; ++s) {
      const double* row = first + sc.sample[s] * stride;
      for (std::size_t j = 0; j < n; ++j) out[j * bs_ + s] = S(row[j]);
    }
  }

  // The rows of one coordinate's terms (nullptr: the term is absent).
  struct Terms {
    const S *g, *kp, *dq, *kd, *v_ref, *v;
  };

  // τ ← sat(τ + g + Kp ∘ dq + Kd ∘ (v_ref − v)) over one row of the block,
  // the terms added in that order (absent ones skipped); clipped[s] set
  // where sat clipped. With g, Kp and Kd all given (the controlled rollouts'
  // common law) one loop reads and writes τ once; otherwise a loop per term.
  void add_terms(const Terms& t, S e, S* tau, S* clipped) const {
    if (t.g && t.kp && t.kd) {
      if (t.v_ref) return full_law_row<true>(t, e, tau, clipped);
      return full_law_row<false>(t, e, tau, clipped);
    }
    if (t.g)
      for (std::size_t s = 0; s < bs_; ++s) tau[s] += t.g[s];
    if (t.kp)
      for (std::size_t s = 0; s < bs_; ++s) tau[s] += t.kp[s] * t.dq[s];
    if (t.kd && t.v_ref)
      for (std::size_t s = 0; s < bs_; ++s) tau[s] += t.kd[s] * (t.v_ref[s] - t.v[s]);
    if (t.kd && !t.v_ref)
      for (std::size_t s = 0; s < bs_; ++s) tau[s] += t.kd[s] * (S(0) - t.v[s]);
    for (std::size_t s = 0; s < bs_; ++s) tau[s] = saturate(e, tau[s], clipped[s]);
  }

  // (__restrict: τ and clipped overlap no term, and six inputs would need
  // more run-time alias checks than GCC versions a loop for.)
  template <bool kVref>
  void full_law_row(const Terms& t, S e, S* __restrict tau, S* __restrict clipped) const {
    const S *g = t.g, *kp = t.kp, *dq = t.dq, *kd = t.kd, *v_ref = t.v_ref, *v = t.v;
    for (std::size_t s = 0; s < bs_; ++s) {
      S x = tau[s] + g[s];
      x += kp[s] * dq[s];
      x += kd[s] * ((kVref ? v_ref[s] : S(0)) - v[s]);
      tau[s] = saturate(e, x, clipped[s]);
    }
  }

  // sat: x clipped to [−e, e] (e = +∞ when effort limits are off); clipped
  // keeps the largest |x| − e of the slot's rows (> 0: sat clipped). Plain
  // compares, so that the loops vectorise to max / min; a NaN x stays NaN
  // (the step then fails its trajectory).
  static S saturate(S e, S x, S& clipped) {
    const S over = std::abs(x) - e;
    clipped = over > clipped ? over : clipped;
    const S lo = -e;
    x = lo > x ? lo : x;
    return e < x ? e : x;
  }

  // sc.dq ← q_ref ⊖ q for one joint's coordinates: over the lanes for a 1-DOF
  // joint, state by state through difference_configuration otherwise.
  void configuration_error(const Joint<S>& j, BlockView<S> x, Scratch& sc) const {
    const auto iq = static_cast<std::size_t>(j.iq), iv = static_cast<std::size_t>(j.iv);
    if (j.nq == 1 && j.nv == 1) {
      S* dq = sc.dq.data() + iv * bs_;
      const S* q = x.q + iq * bs_;
      const S* q_ref = sc.q_ref.data() + iq * bs_;
      for (std::size_t s = 0; s < bs_; ++s) dq[s] = q_ref[s] - q[s];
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
      for (int k = 0; k < j.nv; ++k) sc.dq[(iv + static_cast<std::size_t>(k)) * bs_ + s] = dq[k];
    }
  }

  const Chain<S>& model_;
  const ControlLaw& law_;
  std::size_t bs_, steps_;
  std::vector<Scratch> scratch_;
};

}  // namespace soadyn
