// Rollout throughput (states·steps/s) for the Panda, and the bare batched AB
// kernel over the same batch in the same run, so the integrator and
// bookkeeping overhead is a ratio, not a guess.
//
//   build/release/bench/rollout_bench --benchmark_repetitions=5
//   --benchmark_report_aggregates_only=true
// (--benchmark_filter=FramesOverhead for the frames target alone,
// GravityTorque for the gravity kernel against the RNEA kernel at rest).
#include <benchmark/benchmark.h>

#include <vector>

#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "parallel/rollout.hpp"
#include "simd/batch_dynamics.hpp"

namespace {

using soadyn::Chain;

const Chain<double>& panda() {
  static const Chain<double> m = soadyn::load_model(SOADYN_MODELS_DIR "/panda.urdf");
  return m;
}

struct Batch {
  std::vector<double> q, v;
};

Batch batch_of(int B) {
  Batch b;
  for (int i = 0; i < B; ++i) {
    const soadyn::RandomState s =
        soadyn::random_state(panda(), static_cast<std::uint64_t>(i) + 1, 0.5);
    b.q.insert(b.q.end(), s.q.data(), s.q.data() + 7);
    b.v.insert(b.v.end(), s.v.data(), s.v.data() + 7);
  }
  return b;
}

constexpr int kSteps = 50;

// args: batch, integrator (0 semi-implicit, 1 rk4), f32 (0/1), threads
void BM_Rollout_Panda(benchmark::State& state) {
  const int B = static_cast<int>(state.range(0));
  const Batch b = batch_of(B);
  soadyn::RolloutOptions o;
  o.dt = 1e-3;
  o.steps = kSteps;
  o.integrator = state.range(1) ? soadyn::Integrator::kRk4 : soadyn::Integrator::kSemiImplicitEuler;
  o.precision = state.range(2) ? soadyn::Precision::kF32 : soadyn::Precision::kF64;
  o.parallel.threads = static_cast<int>(state.range(3));
  o.record_every = 0;
  for (auto _ : state) {
    const soadyn::RolloutResult r =
        soadyn::rollout(panda(), B, b.q.data(), b.v.data(), soadyn::Controls{}, o);
    benchmark::DoNotOptimize(r.q.data());
    state.SetIterationTime(r.seconds);  // the stepping loop only
  }
  state.SetItemsProcessed(state.iterations() * B * kSteps);
  state.SetLabel(soadyn::simd::isa_name(soadyn::simd::active_isa()).data());
}
BENCHMARK(BM_Rollout_Panda)
    ->ArgNames({"batch", "rk4", "f32", "threads"})
    ->ArgsProduct({{4096}, {0, 1}, {0, 1}, {1, 2}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// The control law inside the rollout: feed-forward (B, T, nv) + PD on a
// per-sample reference + gravity compensation (one batched gravity kernel
// call per step, simd/kernels/gravity_kernel.hpp), with the effort limits;
// semi-implicit, f64, no recording. args: batch, threads.
void BM_RolloutControlled_Panda(benchmark::State& state) {
  const int B = static_cast<int>(state.range(0));
  const Batch b = batch_of(B);
  std::vector<double> u(static_cast<std::size_t>(B) * kSteps * 7);
  for (std::size_t i = 0; i < u.size(); ++i) u[i] = 0.5 * double(i % 13) - 3.0;
  const std::vector<double> kp(7, 100.0), kd(7, 5.0);
  soadyn::Controls c;
  c.law.u_ff = {u.data(), soadyn::Signal::Shape::kPerSampleStep};
  c.law.q_ref = {b.q.data(), soadyn::Signal::Shape::kPerSample};
  c.law.kp = {kp.data()};
  c.law.kd = {kd.data()};
  c.law.gravity_compensation = true;
  soadyn::RolloutOptions o;
  o.dt = 1e-3;
  o.steps = kSteps;
  o.parallel.threads = static_cast<int>(state.range(1));
  o.record_every = 0;
  for (auto _ : state) {
    const soadyn::RolloutResult r = soadyn::rollout(panda(), B, b.q.data(), b.v.data(), c, o);
    benchmark::DoNotOptimize(r.q.data());
    state.SetIterationTime(r.seconds);
  }
  state.SetItemsProcessed(state.iterations() * B * kSteps);
  state.SetLabel(soadyn::simd::isa_name(soadyn::simd::active_isa()).data());
}
BENCHMARK(BM_RolloutControlled_Panda)
    ->ArgNames({"batch", "threads"})
    ->ArgsProduct({{4096}, {1, 2}})
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// Issue 15's frames target: one frame (panda_hand) recorded every step costs
// ≤ 25 % on top of the same rollout without frames (semi-implicit, f64,
// record_every = 1, one thread). Each iteration runs both rollouts, into
// caller-owned buffers allocated once (no page faults in the loop), so the
// counter frames_overhead = Σ t(frames) / Σ t(no frames) − 1 is a ratio taken
// in the same run, under the same conditions. args: batch.
void BM_RolloutFramesOverhead_Panda(benchmark::State& state) {
  const int B = static_cast<int>(state.range(0));
  const Batch b = batch_of(B);
  soadyn::RolloutOptions plain;
  plain.dt = 1e-3;
  plain.steps = kSteps;
  plain.record_every = 1;
  soadyn::RolloutOptions framed = plain;
  framed.record_frames = {panda().find_frame("panda_hand")};
  const auto n = static_cast<std::size_t>(B);
  const std::size_t R = soadyn::recorded_steps(plain).size();
  std::vector<double> q(n * R * 7), v(n * R * 7), poses(n * R * 7), velocities(n * R * 6);
  std::vector<std::int32_t> failure(n), failed_step(n), limits(n), saturated(n);
  const soadyn::RolloutBuffers out{q.data(),         v.data(),           poses.data(),
                                   failure.data(),   failed_step.data(), limits.data(),
                                   saturated.data(), velocities.data()};
  double t_plain = 0, t_framed = 0;
  for (auto _ : state) {
    const double t0 =
        soadyn::rollout(panda(), B, b.q.data(), b.v.data(), soadyn::Controls{}, plain, out).seconds;
    const double t1 =
        soadyn::rollout(panda(), B, b.q.data(), b.v.data(), soadyn::Controls{}, framed, out)
            .seconds;
    benchmark::DoNotOptimize(poses.data());
    t_plain += t0;
    t_framed += t1;
    state.SetIterationTime(t0 + t1);
  }
  state.counters["plain_ms"] = 1e3 * t_plain / static_cast<double>(state.iterations());
  state.counters["frames_ms"] = 1e3 * t_framed / static_cast<double>(state.iterations());
  state.counters["frames_overhead"] = t_framed / t_plain - 1;
  state.SetLabel(soadyn::simd::isa_name(soadyn::simd::active_isa()).data());
}
BENCHMARK(BM_RolloutFramesOverhead_Panda)
    ->ArgName("batch")
    ->Arg(256)
    ->Arg(4096)
    ->UseManualTime()
    ->Unit(benchmark::kMillisecond);

// The bare kernel: kSteps batched AB calls over the same batch (SoA, one thread).
template <typename S>
void BM_BareBatchAba_Panda(benchmark::State& state) {
  const int B = static_cast<int>(state.range(0));
  const Batch b = batch_of(B);
  const soadyn::simd::BatchModel<S> model(panda());
  soadyn::simd::BatchWorkspace<S> ws(model);
  soadyn::simd::SoaBatch<S> q(7, B), v(7, B), tau(7, B), qdd(7, B);
  const std::vector<S> qs(b.q.begin(), b.q.end()), vs(b.v.begin(), b.v.end());
  soadyn::simd::pack(qs.data(), q.view());
  soadyn::simd::pack(vs.data(), v.view());
  for (auto _ : state) {
    for (int s = 0; s < kSteps; ++s)
      soadyn::simd::batch_aba(model, ws, q.view(), v.view(), tau.view(), qdd.view());
    benchmark::DoNotOptimize(qdd(0, 0));
  }
  state.SetItemsProcessed(state.iterations() * B * kSteps);
}
BENCHMARK(BM_BareBatchAba_Panda<double>)
    ->Name("BM_BareBatchAba_Panda_f64")
    ->Arg(4096)
    ->Unit(benchmark::kMillisecond);
BENCHMARK(BM_BareBatchAba_Panda<float>)
    ->Name("BM_BareBatchAba_Panda_f32")
    ->Arg(4096)
    ->Unit(benchmark::kMillisecond);

// The gravity compensation's torque g(q) = rnea(q, 0, 0) over the same batch
// (f64, SoA, one thread): the gravity kernel (arg 1) against the RNEA kernel
// called with β = β̇ = 0 (arg 0), which the controlled rollout used before.
void BM_GravityTorque_Panda(benchmark::State& state) {
  const int B = static_cast<int>(state.range(0));
  const bool gravity_kernel = state.range(1) != 0;
  const Batch b = batch_of(B);
  const soadyn::simd::BatchModel<double> model(panda());
  soadyn::simd::BatchWorkspace<double> ws(model);
  soadyn::simd::SoaBatch<double> q(7, B), zero(7, B), g(7, B);
  soadyn::simd::pack(b.q.data(), q.view());
  for (std::ptrdiff_t j = 0; j < 7; ++j)
    for (std::ptrdiff_t s = 0; s < B; ++s) zero(j, s) = 0;
  for (auto _ : state) {
    if (gravity_kernel)
      soadyn::simd::batch_gravity(model, ws, q.view(), g.view());
    else
      soadyn::simd::batch_rnea(model, ws, q.view(), zero.view(), zero.view(), g.view());
    benchmark::DoNotOptimize(g(0, 0));
  }
  state.SetItemsProcessed(state.iterations() * B);
  state.SetLabel(soadyn::simd::isa_name(soadyn::simd::active_isa()).data());
}
BENCHMARK(BM_GravityTorque_Panda)
    ->ArgNames({"batch", "gravity_kernel"})
    ->ArgsProduct({{4096}, {0, 1}})
    ->Unit(benchmark::kMicrosecond);

}  // namespace

BENCHMARK_MAIN();
