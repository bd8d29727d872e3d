// The two-thread CRB inverse dynamics (parallel/two_thread_crb.hpp) against
// one thread and against Newton–Euler, N = 16 … 16384 revolute links:
//   *_RComputed: the whole inverse dynamics (kinematics, R, both passes),
//   *_RGiven:    the product 𝔐 p with R fixed, as inside CG,
//   BM_Split*:   the steps of the split schedule (core/crb_inverse_dynamics_split.hpp)
//                on one thread, whole and one by one: the critical path of two
//                threads is about max(0.3 frames + pass A + tail,
//                0.7 frames + pass B) plus the meets each thread does
//                (kCallerFramesPercent = 30; docs/parallel.md).
//   build/ci/bench/two_thread_crb_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true --benchmark_min_time=0.1
#include <benchmark/benchmark.h>

#include <map>
#include <memory>

#include "core/crb_inverse_dynamics.hpp"
#include "core/crb_inverse_dynamics_split.hpp"
#include "core/crba.hpp"
#include "core/kinematics.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "parallel/two_thread_crb.hpp"

namespace {

using namespace soadyn;

struct Fixture {
  explicit Fixture(int n)
      : model(random_chain({n, 1})),
        ws(model),
        scratch(model),
        s(random_state(model, 2)),
        out(model.nv()) {
    update_joint_frames(model, ws, s.q);
    composite_inertias(model, ws);
  }
  Chain<double> model;
  Workspace<double> ws;
  CrbSplitScratch<double> scratch;
  RandomState s;
  VecX<double> out;
};

Fixture& fixture(int n) {
  static std::map<int, std::unique_ptr<Fixture>> cache;
  auto& f = cache[n];
  if (!f) f = std::make_unique<Fixture>(n);
  return *f;
}

TwoThreadCrb& two_threads() {
  static TwoThreadCrb t(/*min_links=*/0, /*id_min_links=*/0);
  return t;
}

void BM_Rnea(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    rnea(f.model, f.ws, f.s.q, f.s.v, f.s.u, f.out);
    benchmark::DoNotOptimize(f.out.data());
  }
}
void BM_CrbId_OneThread_RComputed(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    crb_inverse_dynamics(f.model, f.ws, f.s.q, f.s.v, f.s.u, f.out);
    benchmark::DoNotOptimize(f.out.data());
  }
}
void BM_CrbId_TwoThreads_RComputed(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    two_threads().inverse_dynamics(f.model, f.ws, f.s.q, f.s.v, f.s.u, f.out);
    benchmark::DoNotOptimize(f.out.data());
  }
}
void BM_CrbIdSplit_OneThread_RComputed(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    crb_inverse_dynamics_split(f.model, f.ws, f.scratch, f.s.q, f.s.v, f.s.u, f.out);
    benchmark::DoNotOptimize(f.out.data());
  }
}
// The split schedule's steps one by one (each after the whole schedule, so
// that its inputs are current).
void BM_SplitJointFrames(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  for (auto _ : st) {
    update_joint_frames(f.model, f.ws, f.s.q, 0, f.model.n_links());
    benchmark::DoNotOptimize(f.ws.X.data());
  }
}
void BM_SplitPassA_BaseToTip(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  const int n = f.model.n_links();
  crb_inverse_dynamics_split(f.model, f.ws, f.scratch, f.s.q, f.s.v, f.s.u, f.out);
  for (auto _ : st) {
    crb_split_base_to_tip(f.model, f.ws, f.scratch, f.s.q, f.s.v, f.s.u, 0, n);
    benchmark::DoNotOptimize(f.ws.alpha.data());
  }
}
void BM_SplitPassB_TipToBase(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  const int n = f.model.n_links();
  crb_inverse_dynamics_split(f.model, f.ws, f.scratch, f.s.q, f.s.v, f.s.u, f.out);
  for (auto _ : st) {
    crb_split_tip_to_base(f.model, f.ws, f.s.u, 0, n);
    benchmark::DoNotOptimize(f.ws.y.data());
  }
}
void BM_SplitMeetAndTail(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  const int n = f.model.n_links();
  crb_inverse_dynamics_split(f.model, f.ws, f.scratch, f.s.q, f.s.v, f.s.u, f.out);
  for (auto _ : st) {
    crb_split_meet(f.ws, 0, n);
    crb_split_tail(f.model, f.ws, f.scratch, f.s.u, f.out, 0, n);
    benchmark::DoNotOptimize(f.out.data());
  }
}
void BM_CrbMassTimes_OneThread_RGiven(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  update_joint_frames(f.model, f.ws, f.s.q);
  composite_inertias(f.model, f.ws);
  for (auto _ : st) {
    crb_mass_times(f.model, f.ws, f.s.u, f.out);
    benchmark::DoNotOptimize(f.out.data());
  }
}
void BM_CrbMassTimes_TwoThreads_RGiven(benchmark::State& st) {
  Fixture& f = fixture(static_cast<int>(st.range(0)));
  update_joint_frames(f.model, f.ws, f.s.q);
  composite_inertias(f.model, f.ws);
  for (auto _ : st) {
    two_threads().mass_times(f.model, f.ws, f.s.u, f.out);
    benchmark::DoNotOptimize(f.out.data());
  }
}

#define SOADYN_SWEEP(fn) \
  BENCHMARK(fn)->ArgName("n")->RangeMultiplier(2)->Range(16, 16384)->Unit(benchmark::kMicrosecond)
SOADYN_SWEEP(BM_Rnea);
SOADYN_SWEEP(BM_CrbId_OneThread_RComputed);
SOADYN_SWEEP(BM_CrbIdSplit_OneThread_RComputed);
SOADYN_SWEEP(BM_CrbId_TwoThreads_RComputed);
SOADYN_SWEEP(BM_SplitJointFrames);
SOADYN_SWEEP(BM_SplitPassA_BaseToTip);
SOADYN_SWEEP(BM_SplitPassB_TipToBase);
SOADYN_SWEEP(BM_SplitMeetAndTail);
SOADYN_SWEEP(BM_CrbMassTimes_OneThread_RGiven);
SOADYN_SWEEP(BM_CrbMassTimes_TwoThreads_RGiven);

}  // namespace

BENCHMARK_MAIN();
