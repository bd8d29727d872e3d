#include "parallel/rollout.hpp"

#include <algorithm>
#include <chrono>
#include <cmath>
#include <string>

#include "core/error.hpp"
#include "parallel/batch_tiles.hpp"
#include "parallel/block_dynamics.hpp"
#include "parallel/control_law_block.hpp"
#include "parallel/integrators.hpp"
#include "parallel/prepared_model.hpp"
#include "parallel/rollout_frames.hpp"

namespace soadyn {

std::string_view integrator_name(Integrator integrator) {
  switch (integrator) {
    case Integrator::kSemiImplicitEuler: return "semi-implicit";
    case Integrator::kRk4: return "rk4";
    case Integrator::kExplicitEuler: return "euler";
  }
  return "?";
}

Integrator parse_integrator(std::string_view name) {
  for (Integrator i :
       {Integrator::kSemiImplicitEuler, Integrator::kRk4, Integrator::kExplicitEuler})
    if (integrator_name(i) == name) return i;
  throw InputError("unknown integrator '" + std::string(name) +
                   "' (expected semi-implicit|rk4|euler)");
}

int RolloutResult::failures() const {
  return static_cast<int>(
      std::count_if(failure.begin(), failure.end(), [](Failure f) { return f != Failure::kNone; }));
}

namespace {

void validate(const Chain<double>& model, int batch, const double* q0, const double* v0,
              const Controls& c, const RolloutOptions& o) {
  if (batch < 1) throw InputError("batch size must be at least 1, got " + std::to_string(batch));
  if (!(o.dt > 0) || !std::isfinite(o.dt)) throw InputError("dt must be a positive finite number");
  if (o.steps < 1) throw InputError("steps must be at least 1, got " + std::to_string(o.steps));
  if (o.record_every < 0) throw InputError("record_every must be 0 (final state only) or positive");
  if (o.record_every > o.steps)
    throw InputError("record_every = " + std::to_string(o.record_every) +
                     " exceeds steps = " + std::to_string(o.steps));
  if (!q0 || !v0) throw InputError("initial states q0 and v0 are required");
  if (c.callback && c.law.u_ff.given())
    throw InputError(
        "give controls or a callback, not both (the callback's τ is the feed-forward)");
  for (int f : o.record_frames)
    if (f < 0 || f >= static_cast<int>(model.frames().size()))
      throw InputError("record_frames: no frame with index " + std::to_string(f));
  // tip-to-base (paper: k = 1 … n) while the links are massless: a joint with
  // nothing but massless links outboard has D(k) = armature at every
  // configuration, so every trajectory would fail at its first step.
  for (int i = model.n_links() - 1; i >= 0 && model.link(i).inertia.mass == 0; --i) {
    const Link<double>& l = model.link(i);
    if (model.armature().segment(l.joint.iv, l.joint.nv).minCoeff() > 0) continue;
    throw NumericalError(
        "joint '" + l.joint_name + "' (link '" + l.name +
        "'): only massless links are outboard of it, so its joint inertia D(k) is singular at "
        "every configuration; give the links mass or the joint armature");
  }
  const auto nq = static_cast<std::size_t>(model.nq());
  const auto nv = static_cast<std::size_t>(model.nv());
  for (int b = 0; b < batch; ++b) {
    const double* q = q0 + static_cast<std::size_t>(b) * nq;
    const double* v = v0 + static_cast<std::size_t>(b) * nv;
    for (std::size_t j = 0; j < nq; ++j)
      if (!std::isfinite(q[j]))
        throw InputError("q0[" + std::to_string(b) + ", " + std::to_string(j) + "] is not finite");
    for (std::size_t j = 0; j < nv; ++j)
      if (!std::isfinite(v[j]))
        throw InputError("v0[" + std::to_string(b) + ", " + std::to_string(j) + "] is not finite");
    try {
      check_unit_quaternions(model, q);
    } catch (const InputError& e) {
      throw InputError("q0[" + std::to_string(b) + "]: " + e.what());
    }
  }
  validate_control_law(model, c.law, batch, o.steps);
}

template <typename S>
class Rollout {
 public:
  Rollout(const Chain<double>& model, int batch, const Controls& controls, const RolloutOptions& o)
      : prepared_(model),
        model_(*prepared_.chain_in<S>()),
        batch_(batch),
        controls_(controls),
        o_(o),
        tiles_(model.nq(), model.nv(), batch),
        dynamics_(make_block_dynamics<S>(prepared_, o.parallel.threads, o.use_simd)),
        stepper_(model_, tiles_.block_size(), o.parallel.threads),
        law_(model_, controls.law, tiles_.block_size(), o.parallel.threads, o.steps),
        frames_(prepared_, o.record_frames, tiles_.block_size(), o.parallel.threads, o.use_simd) {
    for (int t = 0; t < o.parallel.threads; ++t) saturated_.emplace_back(tiles_.block_size());
  }

  RolloutRun run(const double* q0, const double* v0, const RolloutBuffers& out) {
    const auto B = static_cast<std::size_t>(batch_);
    const std::vector<int> recorded = recorded_steps(o_);
    st_.failure.assign(B, Failure::kNone);
    st_.failed_step.assign(B, -1);
    st_.limit_violations.assign(B, 0);
    st_.saturated_steps.assign(B, 0);
    tiles_.load(q0, v0);
    pending_frames_.assign(tiles_.n_blocks(), -1);
    out_ = &out;
    records_ = recorded.size();
    if (controls_.callback) {
      callback_q_.resize(B * static_cast<std::size_t>(model_.nq()));
      callback_v_.resize(B * static_cast<std::size_t>(model_.nv()));
      callback_tau_.assign(B * static_cast<std::size_t>(model_.nv()), 0.0);
    }

    const auto start = std::chrono::steady_clock::now();
    if (controls_.callback)
      run_step_major(recorded);
    else
      run_block_major(recorded);
    const double seconds =
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    for (std::size_t b = 0; b < B; ++b) {
      out.failure[b] = static_cast<std::int32_t>(st_.failure[b]);
      out.failed_step[b] = st_.failed_step[b];
      out.limit_violations[b] = st_.limit_violations[b];
      out.saturated_steps[b] = st_.saturated_steps[b];
    }
    return {seconds, dynamics_->name()};
  }

 private:
  // Without a callback the blocks are independent: each thread carries its
  // blocks through all steps (no join per step). progress() is called by the
  // thread stepping block 0; every block checks cancel after each step.
  void run_block_major(const std::vector<int>& recorded) {
    for_each_block(tiles_.n_blocks(), o_.parallel, [&](std::size_t block, int thread) {
      try {
        std::size_t next_record = 0;
        for (int step = 0; step < o_.steps; ++step) {
          step_block(block, thread, step);
          if (next_record < recorded.size() && recorded[next_record] == step + 1)
            record_block(block, thread, next_record++, step + 1);
          if (block == 0 && o_.progress) o_.progress(step + 1);
          if (o_.cancel && o_.cancel->load(std::memory_order_relaxed) && step + 1 < o_.steps)
            throw RolloutCancelled(step + 1);
        }
      } catch (...) {
        flush_frames(block, thread);
        throw;
      }
    });
  }

  // A callback sees the whole batch before each step: the blocks join every step.
  void run_step_major(const std::vector<int>& recorded) {
    std::size_t next_record = 0;
    try {
      for (int step = 0; step < o_.steps; ++step) {
        call_back(step);
        for_each_block(tiles_.n_blocks(), o_.parallel,
                       [&](std::size_t block, int thread) { step_block(block, thread, step); });
        if (next_record < recorded.size() && recorded[next_record] == step + 1) {
          for_each_block(tiles_.n_blocks(), o_.parallel, [&](std::size_t block, int thread) {
            record_block(block, thread, next_record, step + 1);
          });
          ++next_record;
        }
        if (o_.progress) o_.progress(step + 1);
        if (o_.cancel && o_.cancel->load(std::memory_order_relaxed) && step + 1 < o_.steps)
          throw RolloutCancelled(step + 1);
      }
    } catch (...) {
      for (std::size_t block = 0; block < tiles_.n_blocks(); ++block) flush_frames(block, 0);
      throw;
    }
  }

  // Per-trajectory verdicts while stepping (copied to the buffers at the end).
  struct Status {
    std::vector<Failure> failure;
    std::vector<int> failed_step, limit_violations, saturated_steps;
  };

  // Batch-first copies for the callback, which sees the whole batch. A
  // trajectory given a non-finite τ fails with kControlNonFinite at this step
  // (frozen like any failure, its τ zeroed); the others run on.
  void call_back(int step) {
    tiles_.store_state(callback_q_.data(), callback_v_.data());
    std::fill(callback_tau_.begin(), callback_tau_.end(), 0.0);
    controls_.callback(BatchView{step, step * o_.dt, batch_, model_.nq(), model_.nv(),
                                 callback_q_.data(), callback_v_.data(), callback_tau_.data()});
    const auto nv = static_cast<std::size_t>(model_.nv());
    for (std::size_t b = 0; b < static_cast<std::size_t>(batch_); ++b) {
      double* tau = callback_tau_.data() + b * nv;
      if (std::all_of(tau, tau + nv, [](double x) { return std::isfinite(x); })) continue;
      std::fill_n(tau, nv, 0.0);
      if (st_.failure[b] != Failure::kNone) continue;
      st_.failure[b] = Failure::kControlNonFinite;
      st_.failed_step[b] = step + 1;
    }
    tiles_.load_tau(callback_tau_.data());
  }

  void step_block(std::size_t block, int thread, int step) {
    BlockView<S> t = tiles_.block(block);
    unsigned char* saturated = saturated_[static_cast<std::size_t>(thread)].data();
    law_.evaluate(*dynamics_, tiles_, block, t, step, bool(controls_.callback), thread, saturated);
    // A record whose frames are still to come gets them from this step's
    // first dynamics evaluation, which runs on the recorded state.
    if (pending_frames_[block] >= 0) {
      const FramesRequest<S> request = frames_.request(thread, with_velocities());
      stepper_.step(o_.integrator, *dynamics_, t, S(o_.dt), thread, &request);
      copy_frames(block, thread, static_cast<std::size_t>(pending_frames_[block]));
      pending_frames_[block] = -1;
    } else {
      stepper_.step(o_.integrator, *dynamics_, t, S(o_.dt), thread);
    }
    stepper_.classify(t, S(o_.divergence_limit), thread);
    if (o_.joint_limits == JointLimitMode::kClamp) stepper_.clamp_to_limits(t);
    // Flag, freeze and count, state by state (a failed trajectory and the
    // padding slots go back to their state before the step).
    const std::size_t first = block * tiles_.block_size(), real = tiles_.count(block);
    for (std::size_t s = 0; s < real; ++s) {
      const std::size_t state = first + s;
      if (st_.failure[state] == Failure::kNone) {
        const Failure f = stepper_.failure(s, thread);
        if (f == Failure::kNone) {
          st_.limit_violations[state] += stepper_.outside_limits(s, thread);
          st_.saturated_steps[state] += saturated[s];
          continue;
        }
        st_.failure[state] = f;
        st_.failed_step[state] = step + 1;
      }
      stepper_.restore(t, s, thread);
    }
    for (std::size_t s = real; s < tiles_.block_size(); ++s) stepper_.restore(t, s, thread);
  }

  // Record `rec`, taken after step `steps_done`: q and v now; the frames now
  // only when no later step of this block will evaluate the recorded state
  // (the last step, the reference engine), else by that step (step_block).
  void record_block(std::size_t block, int thread, std::size_t rec, int steps_done) {
    BlockView<S> t = tiles_.block(block);
    const std::size_t bs = tiles_.block_size(), R = records_;
    const auto nq = static_cast<std::size_t>(model_.nq());
    const auto nv = static_cast<std::size_t>(model_.nv());
    for (std::size_t s = 0; s < bs; ++s) {
      if (!tiles_.is_real(block, s)) continue;
      const std::size_t state = tiles_.state_of(block, s);
      for (std::size_t j = 0; j < nq; ++j)
        out_->q[(state * R + rec) * nq + j] = double(t.q[j * bs + s]);
      for (std::size_t j = 0; j < nv; ++j)
        out_->v[(state * R + rec) * nv + j] = double(t.v[j * bs + s]);
    }
    if (frames_.size() == 0) return;
    if (frames_.from_dynamics() && steps_done < o_.steps) {
      pending_frames_[block] = static_cast<int>(rec);
      return;
    }
    frames_.compute(t.q, t.v, thread, with_velocities());
    copy_frames(block, thread, rec);
  }

  bool with_velocities() const { return out_->frame_velocities != nullptr; }

  // Thread `thread`'s frame rows of `block` into record `rec`.
  void copy_frames(std::size_t block, int thread, std::size_t rec) {
    copy_frame_rows<7>(frames_.poses(thread), block, rec, out_->frame_poses);
    if (with_velocities())
      copy_frame_rows<6>(frames_.velocities(thread), block, rec, out_->frame_velocities);
  }

  // Component k of frame f of slot s, rows[(Width f + k) block_size + s], to
  // out[((state R + rec) F + f) Width + k]: state by state, the Width
  // components of a frame unrolled.
  template <std::size_t Width>
  void copy_frame_rows(const S* rows, std::size_t block, std::size_t rec, double* out) const {
    const std::size_t bs = tiles_.block_size(), R = records_, real = tiles_.count(block);
    const auto F = static_cast<std::size_t>(frames_.size());
    for (std::size_t s = 0; s < real; ++s) {
      double* o = out + ((block * bs + s) * R + rec) * F * Width;
      for (std::size_t f = 0; f < F; ++f, o += Width) {
        const S* from = rows + Width * f * bs + s;
        for (std::size_t k = 0; k < Width; ++k) o[k] = double(from[k * bs]);
      }
    }
  }

  // When the rollout stops (an exception) with a record's frames still to
  // come: they are computed from the record's q and v (S values, so exact),
  // so that every record taken holds its frames.
  void flush_frames(std::size_t block, int thread) {
    if (pending_frames_[block] < 0) return;
    const auto rec = static_cast<std::size_t>(pending_frames_[block]);
    pending_frames_[block] = -1;
    const std::size_t bs = tiles_.block_size(), R = records_;
    const auto nq = static_cast<std::size_t>(model_.nq());
    const auto nv = static_cast<std::size_t>(model_.nv());
    std::vector<S> q(nq * bs), v(nv * bs);
    for (std::size_t s = 0; s < bs; ++s) {
      // padding slots repeat the block's first state
      const std::size_t state = tiles_.state_of(block, tiles_.is_real(block, s) ? s : 0);
      for (std::size_t j = 0; j < nq; ++j)
        q[j * bs + s] = static_cast<S>(out_->q[(state * R + rec) * nq + j]);
      for (std::size_t j = 0; j < nv; ++j)
        v[j * bs + s] = static_cast<S>(out_->v[(state * R + rec) * nv + j]);
    }
    frames_.compute(q.data(), v.data(), thread, with_velocities());
    copy_frames(block, thread, rec);
  }

  const PreparedModel prepared_;
  const Chain<S>& model_;  // prepared_'s
  const int batch_;
  const Controls& controls_;
  const RolloutOptions& o_;
  BatchTiles<S> tiles_;
  std::unique_ptr<BlockDynamics<S>> dynamics_;
  BlockStepper<S> stepper_;
  BlockControlLaw<S> law_;
  std::vector<std::vector<unsigned char>> saturated_;  // per thread, one flag per slot
  RolloutFrames<S> frames_;
  // per block: the record whose frames its next step writes, or −1
  std::vector<int> pending_frames_;
  const RolloutBuffers* out_ = nullptr;  // run()'s
  std::size_t records_ = 0;
  std::vector<double> callback_q_, callback_v_, callback_tau_;
  Status st_;
};

}  // namespace

std::vector<int> recorded_steps(const RolloutOptions& o) {
  std::vector<int> steps;
  for (int step = 1; step <= o.steps; ++step)
    if (step == o.steps || (o.record_every > 0 && step % o.record_every == 0))
      steps.push_back(step);
  return steps;
}

namespace {

// After validate(): the rollout into `out`.
RolloutRun run_validated(const Chain<double>& model, int batch, const double* q0, const double* v0,
                         const Controls& controls, const RolloutOptions& options,
                         const RolloutBuffers& out) {
  const bool frames = !options.record_frames.empty();
  if (!out.q || !out.v || (frames && !out.frame_poses) || !out.failure || !out.failed_step ||
      !out.limit_violations || !out.saturated_steps)
    throw InputError(
        "rollout: every result buffer is required (frame_poses when recording frames)");
  if (options.precision == Precision::kF32)
    return Rollout<float>(model, batch, controls, options).run(q0, v0, out);
  return Rollout<double>(model, batch, controls, options).run(q0, v0, out);
}

}  // namespace

RolloutRun rollout(const Chain<double>& model, int batch, const double* q0, const double* v0,
                   const Controls& controls, const RolloutOptions& options,
                   const RolloutBuffers& out) {
  validate(model, batch, q0, v0, controls, options);
  return run_validated(model, batch, q0, v0, controls, options, out);
}

RolloutResult rollout(const Chain<double>& model, int batch, const double* q0, const double* v0,
                      const Controls& controls, const RolloutOptions& options) {
  validate(model, batch, q0, v0, controls, options);
  RolloutResult r;
  r.batch = batch;
  r.nq = model.nq();
  r.nv = model.nv();
  r.recorded_steps = recorded_steps(options);
  r.records = static_cast<int>(r.recorded_steps.size());
  const auto B = static_cast<std::size_t>(batch);
  const auto R = static_cast<std::size_t>(r.records);
  r.q.resize(B * R * static_cast<std::size_t>(r.nq));
  r.v.resize(B * R * static_cast<std::size_t>(r.nv));
  r.frame_poses.resize(B * R * options.record_frames.size() * 7);
  r.frame_velocities.resize(B * R * options.record_frames.size() * 6);
  std::vector<std::int32_t> failure(B);
  r.failed_step.resize(B);
  r.limit_violations.resize(B);
  r.saturated_steps.resize(B);
  const RolloutRun run = run_validated(
      model, batch, q0, v0, controls, options,
      {r.q.data(), r.v.data(), r.frame_poses.data(), failure.data(), r.failed_step.data(),
       r.limit_violations.data(), r.saturated_steps.data(), r.frame_velocities.data()});
  for (std::int32_t f : failure) r.failure.push_back(static_cast<Failure>(f));
  r.seconds = run.seconds;
  r.engine = run.engine;
  return r;
}

}  // namespace soadyn
