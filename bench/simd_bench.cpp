// Batched SIMD forward dynamics (simd/batch_dynamics.hpp), single thread, on
// the active ISA, against the scalar core::aba measured in the same run.
//
//   BM_Aba_Simd/<model>/<f64|f32>/batch:<B>   batch_aba over B random states
//   BM_Aba_SimdSingle/<model>/<f64|f32>       one state through the one-lane kernel
//   BM_Rnea_Simd/<model>/<f64|f32>/batch:<B>  batch_rnea over B random states
// with <model> = panda, ur5, random/n:16, random/n:64 (random revolute chains) and
// humanoid_arm (free, spherical, revolute, universal: every link on the general path).
//
// Items processed = states. Counters: states_per_s; reference_states_per_s,
// core::aba (or core::rnea) in the same precision looped over the same states,
// timed once per benchmark outside the timed loop; ratio = states_per_s /
// reference_states_per_s. The context records the ISA and lane widths.
#include <algorithm>
#include <chrono>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_models.hpp"
#include "core/aba.hpp"
#include "core/error.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "simd/batch_dynamics.hpp"

namespace soadyn::simd {
namespace {

// B random states of one model in precision S, in SoA and as rows.
template <typename S>
struct Fixture {
  Fixture(const Chain<double>& chain, int B)
      : model(chain),
        ws(model),
        reference(chain.cast<S>()),
        reference_ws(reference),
        q(chain.nq(), B),
        v(chain.nv(), B),
        u(chain.nv(), B),
        out(chain.nv(), B),
        check(1, B) {
    for (int b = 0; b < B; ++b) {
      const RandomState s = random_state(chain, static_cast<std::uint64_t>(b) + 1);
      rows_q.push_back(s.q.cast<S>());
      rows_v.push_back(s.v.cast<S>());
      rows_u.push_back(s.u.cast<S>());
      for (int j = 0; j < chain.nq(); ++j) q(j, b) = rows_q.back()[j];
      for (int j = 0; j < chain.nv(); ++j) v(j, b) = rows_v.back()[j];
      for (int j = 0; j < chain.nv(); ++j) u(j, b) = rows_u.back()[j];
    }
    q.replicate_padding();
    v.replicate_padding();
    u.replicate_padding();
  }
  BatchModel<S> model;
  BatchWorkspace<S> ws;
  Chain<S> reference;
  Workspace<S> reference_ws;
  SoaBatch<S> q, v, u, out;
  SoaBatch<S> check;  // batch_aba's per-lane accuracy check (flagged: ≤ 0)
  std::vector<VecX<S>> rows_q, rows_v, rows_u;
};

// States per second of the scalar reference over (up to 256 of) the
// fixture's states: the median of 5 sweeps after a warm-up sweep.
template <typename S, bool kInverse>
double reference_rate(Fixture<S>& f) {
  const int n = std::min<int>(256, static_cast<int>(f.rows_q.size()));
  VecX<S> out(f.reference.nv());
  auto sweep = [&] {
    for (int b = 0; b < n; ++b) {
      const auto k = static_cast<std::size_t>(b);
      if constexpr (kInverse)
        rnea(f.reference, f.reference_ws, f.rows_q[k], f.rows_v[k], f.rows_u[k], out);
      else
        aba(f.reference, f.reference_ws, f.rows_q[k], f.rows_v[k], f.rows_u[k], out);
      benchmark::DoNotOptimize(out.data());
    }
  };
  sweep();
  std::vector<double> t;
  for (int r = 0; r < 5; ++r) {
    const auto t0 = std::chrono::steady_clock::now();
    sweep();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count());
  }
  std::sort(t.begin(), t.end());
  return n / t[2];
}

void set_counters(benchmark::State& state, double states, double reference) {
  state.SetItemsProcessed(static_cast<std::int64_t>(states));
  state.counters["states_per_s"] = benchmark::Counter(states, benchmark::Counter::kIsRate);
  state.counters["reference_states_per_s"] = reference;
  state.counters["ratio"] = benchmark::Counter(states / reference, benchmark::Counter::kIsRate);
}

template <typename S>
void BM_Aba_Simd(benchmark::State& state, const std::string& key, int B) {
  Fixture<S> f(bench::bench_model(key), B);
  const double reference = reference_rate<S, false>(f);
  // With the accuracy check written out, as the batch entry points run it (a
  // flagged state, which they redo on the reference, does not stop the bench).
  for (auto _ : state) {
    batch_aba(f.model, f.ws, f.q, f.v, f.u, f.out, f.check);
    benchmark::DoNotOptimize(f.out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, static_cast<double>(state.iterations()) * B, reference);
  int flagged = 0;
  for (int b = 0; b < B; ++b) flagged += f.check(0, b) <= 0 ? 1 : 0;
  state.counters["flagged"] = flagged;
}

template <typename S>
void BM_Rnea_Simd(benchmark::State& state, const std::string& key, int B) {
  Fixture<S> f(bench::bench_model(key), B);
  const double reference = reference_rate<S, true>(f);
  for (auto _ : state) {
    batch_rnea(f.model, f.ws, f.q, f.v, f.u, f.out);
    benchmark::DoNotOptimize(f.out.data());
    benchmark::ClobberMemory();
  }
  set_counters(state, static_cast<double>(state.iterations()) * B, reference);
}

template <typename S>
void BM_Aba_SimdSingle(benchmark::State& state, const std::string& key) {
  Fixture<S> f(bench::bench_model(key), 64);
  const double reference = reference_rate<S, false>(f);
  VecX<S> qdd(f.model.nv());
  // The states the kernel's accuracy check passes (a flagged state throws
  // here; the batch entry points redo it on the reference).
  std::vector<std::size_t> passed;
  for (std::size_t k = 0; k < f.rows_q.size(); ++k) {
    try {
      aba(f.model, f.ws, f.rows_q[k], f.rows_v[k], f.rows_u[k], qdd);
      passed.push_back(k);
    } catch (const NumericalError&) {
    }
  }
  if (passed.empty()) {
    state.SkipWithError("the accuracy check flags every state");
    return;
  }
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = passed[i];
    aba(f.model, f.ws, f.rows_q[k], f.rows_v[k], f.rows_u[k], qdd);
    benchmark::DoNotOptimize(qdd.data());
    benchmark::ClobberMemory();
    i = (i + 1) % passed.size();
  }
  set_counters(state, static_cast<double>(state.iterations()), reference);
  state.counters["flagged"] = static_cast<double>(f.rows_q.size() - passed.size());
}

}  // namespace
}  // namespace soadyn::simd

int main(int argc, char** argv) {
  using namespace soadyn::simd;
  const std::vector<std::string> models = {"panda", "ur5", "random/n:16", "random/n:64",
                                           "humanoid_arm"};
  for (const std::string& m : models) {
    for (int B : {1024, 16384}) {
      const std::string b = "/batch:" + std::to_string(B);
      benchmark::RegisterBenchmark(("BM_Aba_Simd/" + m + "/f64" + b).c_str(), BM_Aba_Simd<double>,
                                   m, B);
      benchmark::RegisterBenchmark(("BM_Aba_Simd/" + m + "/f32" + b).c_str(), BM_Aba_Simd<float>, m,
                                   B);
    }
    benchmark::RegisterBenchmark(("BM_Aba_SimdSingle/" + m + "/f64").c_str(),
                                 BM_Aba_SimdSingle<double>, m);
    benchmark::RegisterBenchmark(("BM_Aba_SimdSingle/" + m + "/f32").c_str(),
                                 BM_Aba_SimdSingle<float>, m);
  }
  benchmark::RegisterBenchmark("BM_Rnea_Simd/panda/f64/batch:1024", BM_Rnea_Simd<double>, "panda",
                               1024);
  benchmark::RegisterBenchmark("BM_Rnea_Simd/panda/f32/batch:1024", BM_Rnea_Simd<float>, "panda",
                               1024);
  const Isa isa = active_isa();
  benchmark::AddCustomContext("isa", std::string(isa_name(isa)));
  benchmark::AddCustomContext("lanes_f64", std::to_string(lane_width<double>(isa)));
  benchmark::AddCustomContext("lanes_f32", std::to_string(lane_width<float>(isa)));
  benchmark::AddCustomContext("threads", "1");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
