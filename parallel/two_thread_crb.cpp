#include "parallel/two_thread_crb.hpp"

#include <algorithm>

#include "core/kinematics.hpp"

namespace soadyn {

namespace {

// Spins this many rounds (a pause each, ~0.1 µs) before sleeping or yielding.
constexpr int kSpins = 1 << 14;

void pause() {
#if defined(__x86_64__)
  __builtin_ia32_pause();
#endif
}

// Waits until a != old: spins, then sleeps on the atomic.
void await_change(const std::atomic<std::uint32_t>& a, std::uint32_t old) {
  for (int i = 0; i < kSpins; ++i) {
    if (a.load(std::memory_order_acquire) != old) return;
    pause();
  }
  while (a.load(std::memory_order_acquire) == old) a.wait(old, std::memory_order_acquire);
}

// Waits until flag == value: spins, then yields (the partner is running the
// step that sets it; a preempted partner must get the core).
void await_value(const std::atomic<std::uint8_t>& flag, std::uint8_t value) {
  for (int i = 0; flag.load(std::memory_order_acquire) != value; ++i) {
    if (i < kSpins)
      pause();
    else
      std::this_thread::yield();
  }
}

constexpr std::uint8_t kMeetingDone = 3;

}  // namespace

TwoThreadCrb::TwoThreadCrb(int min_links, int id_min_links)
    : min_links_(min_links), id_min_links_(id_min_links), partner_([this] { partner_loop(); }) {}

TwoThreadCrb::~TwoThreadCrb() {
  stop_.store(true, std::memory_order_release);
  posted_.fetch_add(1, std::memory_order_acq_rel);
  posted_.notify_one();
  partner_.join();
}

void TwoThreadCrb::partner_loop() {
  std::uint32_t seen = 0;
  for (;;) {
    await_change(posted_, seen);
    seen = posted_.load(std::memory_order_acquire);
    if (stop_.load(std::memory_order_acquire)) return;
    partner_pass(job_);
    done_.store(seen, std::memory_order_release);
    done_.notify_one();
  }
}

bool TwoThreadCrb::second_at(int c) {
  return meet_[c].fetch_add(1, std::memory_order_acq_rel) == 1;
}

void TwoThreadCrb::meet(const Job& j, int c) {
  const int n = j.model->n_links();
  if (j.kind == Kind::kMassTimes) {
    // Eq. 29b: f(k) = R(k) α(k) + y(k),  T(k) = H(k) f(k) (+ armature·p(k))
    crb_joint_forces(*j.model, *j.ws, *j.qdd, *j.tau, chunk_begin(c), chunk_end(c, n));
  } else {
    // f_q(k) = R(k) α_q(k) + y_q(k)
    crb_split_meet(*j.ws, chunk_begin(c), chunk_end(c, n));
  }
  meet_[c].store(kMeetingDone, std::memory_order_release);
}

// The partner: the tip-to-base pass, chunk by chunk, meeting where it comes second.
void TwoThreadCrb::partner_pass(const Job& j) {
  const int n = j.model->n_links();
  const int chunks = (n + kCrbChunkLinks - 1) / kCrbChunkLinks;
  const int boundary = frames_boundary(n);
  if (j.kind == Kind::kInverseDynamics) {
    // the tip part's φ, H*
    update_joint_frames(*j.model, *j.ws, *j.q, boundary, n);
    partner_frames_.store(posted_.load(std::memory_order_relaxed), std::memory_order_release);
  }
  for (int c = chunks - 1; c >= 0; --c) {
    // below the boundary pass B reads the caller's frames (and, at the
    // boundary chunk's top link, its own)
    if (j.kind == Kind::kInverseDynamics && chunk_begin(c) < boundary &&
        chunk_end(c, n) >= boundary)
      await_frames(caller_frames_);
    if (j.kind == Kind::kMassTimes)
      // tip-to-base (paper: k = 1 … n), Eq. 29a: y
      crb_correction_tip_to_base(*j.model, *j.ws, *j.qdd, BiasTerms::kExclude, chunk_begin(c),
                                 chunk_end(c, n));
    else
      // tip-to-base, Eq. 25 and 29a: R, y_q
      crb_split_tip_to_base(*j.model, *j.ws, *j.qdd, chunk_begin(c), chunk_end(c, n));
    if (second_at(c)) meet(j, c);
  }
}

int TwoThreadCrb::frames_boundary(int n) const {
  // the chunks below the boundary get their frames from the caller, the rest from the partner
  const int chunks = (n + kCrbChunkLinks - 1) / kCrbChunkLinks;
  return chunk_begin(chunks * kCallerFramesPercent / 100);
}

void TwoThreadCrb::await_frames(const std::atomic<std::uint32_t>& frames) const {
  const std::uint32_t call = posted_.load(std::memory_order_relaxed);
  for (int i = 0; frames.load(std::memory_order_acquire) != call; ++i) {
    if (i < kSpins)
      pause();
    else
      std::this_thread::yield();
  }
}

void TwoThreadCrb::prepare(const Chain<double>& model) {
  const int chunks = (model.n_links() + kCrbChunkLinks - 1) / kCrbChunkLinks;
  if (chunks > capacity_) {
    meet_ = std::make_unique<std::atomic<std::uint8_t>[]>(static_cast<std::size_t>(chunks));
    capacity_ = chunks;
  }
  for (int c = 0; c < chunks; ++c) meet_[c].store(0, std::memory_order_relaxed);
}

void TwoThreadCrb::post(const Job& j) {
  job_ = j;
  // release: the job and the cleared chunk flags are visible to the partner
  posted_.fetch_add(1, std::memory_order_release);
  posted_.notify_one();
}

void TwoThreadCrb::wait_partner() {
  const std::uint32_t target = posted_.load(std::memory_order_relaxed);
  for (std::uint32_t d = done_.load(std::memory_order_acquire); d != target;
       d = done_.load(std::memory_order_acquire))
    await_change(done_, d);
}

void TwoThreadCrb::mass_times(const Chain<double>& model, Workspace<double>& ws,
                              const VecIn<double>& p, VecOut<double> out) {
  if (!uses_two_threads(model)) return crb_mass_times(model, ws, p, out);
  const int n = model.n_links();
  prepare(model);
  const Job j{Kind::kMassTimes, &model, &ws, nullptr, &p, &out};
  post(j);
  const int chunks = (n + kCrbChunkLinks - 1) / kCrbChunkLinks;
  for (int c = 0; c < chunks; ++c) {
    // base-to-tip (paper: k = n … 1), Eq. 29b: α
    crb_acceleration_base_to_tip(model, ws, p, BiasTerms::kExclude, chunk_begin(c),
                                 chunk_end(c, n));
    if (second_at(c)) meet(j, c);
  }
  wait_partner();
}

void TwoThreadCrb::inverse_dynamics(const Chain<double>& model, Workspace<double>& ws,
                                    const VecIn<double>& q, const VecIn<double>& v,
                                    const VecIn<double>& qdd, VecOut<double> tau) {
  if (!uses_two_threads_for_id(model)) return crb_inverse_dynamics(model, ws, q, v, qdd, tau);
  check_inverse_dynamics_inputs(model, q, v, qdd, tau.size());
  const int n = model.n_links();
  if (!scratch_ || static_cast<int>(scratch_->alpha_b.size()) < n) scratch_.emplace(model);
  prepare(model);
  const Job j{Kind::kInverseDynamics, &model, &ws, &q, &qdd, &tau};
  post(j);
  const int boundary = frames_boundary(n);
  // the base part's φ, H*
  update_joint_frames(model, ws, q, 0, boundary);
  caller_frames_.store(posted_.load(std::memory_order_relaxed), std::memory_order_release);
  const int chunks = (n + kCrbChunkLinks - 1) / kCrbChunkLinks;
  for (int c = 0; c < chunks; ++c) {
    if (chunk_begin(c) == boundary) await_frames(partner_frames_);
    // base-to-tip: V, a, b, α_b, M α_b + b, α_q
    crb_split_base_to_tip(model, ws, *scratch_, q, v, qdd, chunk_begin(c), chunk_end(c, n));
    if (second_at(c)) meet(j, c);
  }
  // The tail, tip-to-base, behind the partner's meetings.
  for (int c = chunks - 1; c >= 0; --c) {
    await_value(meet_[c], kMeetingDone);
    crb_split_tail(model, ws, *scratch_, qdd, tau, chunk_begin(c), chunk_end(c, n));
  }
  wait_partner();
}

TwoThreadCrb& two_thread_crb_of_this_thread() {
  thread_local TwoThreadCrb two;
  return two;
}

}  // namespace soadyn
