// The CRB inverse dynamics of Lemma 2 (Eq. 29) on two threads: "the tip-to-
// base recursion for y and the base-to-tip recursion for α are completely
// decoupled from each other and can be carried out in parallel".
//
// The schedule (docs/parallel.md, "Dependency graph"): the caller's thread runs
// the base-to-tip pass, a persistent partner thread the tip-to-base pass, both
// over every link, in chunks of kCrbChunkLinks links (for the inverse
// dynamics each first computes its part of the frames φ, H*: the caller the
// base kCallerFramesPercent %, the partner the rest). They cross in the
// middle; whichever thread finishes its pass on a chunk second also computes
// the chunk's meeting step there (f = R α + y, and for the product T = H f),
// so no thread waits for the other's whole pass and each does half the work.
//   * mass_times (𝔐 p with R given, inside CG): pass A = α (Eq. 29b), pass
//     B = y (Eq. 29a), the meeting = f and T (crb_joint_forces): the
//     operations of crb_mass_times, bitwise its result.
//   * inverse_dynamics (T = 𝔐 β̇ + 𝔆, kinematics and R included): the split
//     schedule of core/crb_inverse_dynamics_split.hpp — pass A = V, a, b,
//     the bias accelerations and link forces and α_q; pass B = R (Eq. 25)
//     and y_q; the meeting f_q = R α_q + y_q; then the caller's serial tail
//     (f_b, f = f_q + f_b, T), which runs behind the partner's meetings.
//     Bitwise crb_inverse_dynamics_split's result.
//
// Hand-off: per call one release/acquire post to the partner and one "done"
// back; the partner spins on an atomic (with pause) for a bounded time before
// it sleeps (std::atomic::wait), so back-to-back calls do not pay a wake-up.
// Per chunk one atomic byte, incremented by each thread after its pass there
// (acq_rel: the second thread sees the first one's results); the caller's tail
// waits on a chunk only until the partner marks its meeting done. The two
// threads write different arrays (and different cache lines of the chunk
// flags except near the crossing); each pass streams its own arrays.
//
// Chains shorter than the crossover run on the caller's thread alone (the
// one-thread functions, same results). The object allocates its chunk flags
// and the split scratch on the first call for a chain longer than the last.
// One TwoThreadCrb serves one caller thread at a time.
#pragma once

#include <atomic>
#include <cstdint>
#include <memory>
#include <optional>
#include <thread>

#include "core/cg_fd.hpp"
#include "core/chain.hpp"
#include "core/crb_inverse_dynamics.hpp"
#include "core/crb_inverse_dynamics_split.hpp"
#include "core/workspace.hpp"

namespace soadyn {

// Crossover chain lengths: below them every call runs on the caller's thread.
// The idle-machine runs of docs/parallel.md ("Measurements") put the inverse
// dynamics' two-thread win over one-thread CRB at 1.1–1.3× from 32–64 links
// in the benchmark, but other runs of the same machine measured it below one
// thread (the VM's hand-offs vary by 2×); 𝔐p wins from about 256–512 links in
// the better runs. Both are kept at those lengths; see the doc for the spread.
inline constexpr int kTwoThreadCrbMinLinks = 512;
inline constexpr int kTwoThreadCrbIdMinLinks = 64;

// Links per hand-off chunk: one atomic increment per thread and chunk.
inline constexpr int kCrbChunkLinks = 8;
// The share of the frames φ, H* (in chunks from the base) the caller computes
// before its pass; the partner computes the rest before its own. Pass A and
// the tail cost more than pass B (R on the 10 inertial parameters), so the
// caller takes less than half — but enough that its pass does not reach the
// partner's frames before they are done: with F, A the frames' and pass A's
// cost per link, b F + b A ≥ (1 − b) F, b ≥ F / (2F + A) ≈ 0.24 by the
// instruction counts of docs/parallel.md; 30 % leaves a margin.
inline constexpr int kCallerFramesPercent = 30;

// A MassProduct: cg_solve / cg_fd take it for their products 𝔐 p.
class TwoThreadCrb final : public MassProduct<double> {
 public:
  // min_links, id_min_links: chains shorter than these run the product and
  // the inverse dynamics on one thread (defaults: the crossovers above; 0
  // forces two threads, for tests and benchmarks).
  explicit TwoThreadCrb(int min_links = kTwoThreadCrbMinLinks,
                        int id_min_links = kTwoThreadCrbIdMinLinks);
  ~TwoThreadCrb() override;
  TwoThreadCrb(const TwoThreadCrb&) = delete;
  TwoThreadCrb& operator=(const TwoThreadCrb&) = delete;

  // 𝔐 p with ws.X, ws.H, ws.R current: crb_mass_times on two threads.
  void mass_times(const Chain<double>& model, Workspace<double>& ws, const VecIn<double>& p,
                  VecOut<double> out) override;
  // T = 𝔐 β̇ + 𝔆: crb_inverse_dynamics_split on two threads. Throws
  // InputError on wrong sizes or non-finite inputs (before any thread runs).
  void inverse_dynamics(const Chain<double>& model, Workspace<double>& ws, const VecIn<double>& q,
                        const VecIn<double>& v, const VecIn<double>& qdd, VecOut<double> tau);

  bool uses_two_threads(const Chain<double>& model) const { return model.n_links() >= min_links_; }
  bool uses_two_threads_for_id(const Chain<double>& model) const {
    return model.n_links() >= id_min_links_;
  }

 private:
  enum class Kind : std::uint8_t { kMassTimes, kInverseDynamics };
  // One call's arguments, written by the caller before the post.
  struct Job {
    Kind kind;
    const Chain<double>* model;
    Workspace<double>* ws;
    const VecIn<double>* q;
    const VecIn<double>* qdd;  // β̇ or p
    VecOut<double>* tau;
  };
  void prepare(const Chain<double>& model);
  void partner_loop();
  void partner_pass(const Job& j);
  // After a thread's pass on chunk c: true when it came second (and must meet there).
  bool second_at(int c);
  // Links of chunk c.
  int chunk_begin(int c) const { return c * kCrbChunkLinks; }
  int chunk_end(int c, int n) const { return std::min(n, (c + 1) * kCrbChunkLinks); }
  void meet(const Job& j, int c);
  // First link whose frames the partner computes.
  int frames_boundary(int n) const;
  // Waits until `frames` holds this call's number.
  void await_frames(const std::atomic<std::uint32_t>& frames) const;
  void post(const Job& j);
  void wait_partner();

  int min_links_, id_min_links_;
  Job job_{};
  std::optional<CrbSplitScratch<double>> scratch_;
  int capacity_ = 0;  // chunks in meet_
  // Per chunk: 0 untouched, 1 one pass done, 2 both, 3 the meeting done.
  std::unique_ptr<std::atomic<std::uint8_t>[]> meet_;
  alignas(64) std::atomic<std::uint32_t> posted_{0};  // calls posted (and the stop request)
  alignas(64) std::atomic<std::uint32_t> done_{0};    // calls the partner finished
  alignas(64) std::atomic<bool> stop_{false};
  // The call whose frames each thread has finished (its part of ws.X, ws.H).
  alignas(64) std::atomic<std::uint32_t> caller_frames_{0};
  alignas(64) std::atomic<std::uint32_t> partner_frames_{0};
  std::thread partner_;
};

// The TwoThreadCrb of the calling thread, with the default crossovers: made on
// the thread's first call, its partner kept (spinning briefly, then asleep)
// until the thread exits — so repeated calls pay no thread start-up. Used by
// the batch entry points (parallel/batch_eval.hpp).
TwoThreadCrb& two_thread_crb_of_this_thread();

}  // namespace soadyn
