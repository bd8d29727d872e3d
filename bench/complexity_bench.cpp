// How the forward dynamics methods scale with the chain length (Sec. III–V):
// every FdMethod on random revolute chains of n = 8, 16, …, 1024 links (one
// state each), and on the bundled arms. Expected slopes of log(time) against
// log(n): ≈ 3 for the mass-matrix + Cholesky routes, ≈ 2 for CG (𝔑 iterations
// of an O(𝔑) product), innovations and minv, ≈ 1 for ABA. bench/plot_complexity.py
// fits them and draws docs/img/complexity.png (docs/complexity.md).
//
// Names: BM_Fd_Reference/<method>/n:<n> and BM_Fd_Reference/<method>/<arm>; the
// label is the method name. Items processed = states. Counters: nv; for cg and
// pcg the iterations, true relative residual and convergence of the timed solve
// (default tolerance, capped at 𝔑 iterations — the paper's O(𝔑²) count, not
// the default cap of core/cg_fd.hpp), and `iterations_to_tol`, the iterations the
// same solve needs with a cap of 10 𝔑 (computed once, outside the timing;
// 0 = not converged by then; n ≤ 128 and the arms only).
//
// The ctest smoke run passes a tiny --benchmark_min_time; then only n ≤ 16 is
// registered so it stays fast.
#include <benchmark/benchmark.h>

#include <cstdlib>
#include <string>

#include "bench/bench_models.hpp"
#include "core/forward_dynamics.hpp"
#include "core/random_chain.hpp"

namespace soadyn {
namespace {

struct Fixture {
  explicit Fixture(Chain<double> m)
      : model(std::move(m)), ws(model), s(random_state(model, 1)), qdd(model.nv()) {}
  Chain<double> model;
  Workspace<double> ws;
  RandomState s;
  VecX<double> qdd;
};

Fixture& fixture(const std::string& key) {
  return bench::cached_fixture<Fixture>(key);
}

void BM_Fd_Reference(benchmark::State& state, FdMethod method, Fixture& f, int iterations_to_tol) {
  CgResult r;
  FdOptions paper_count;
  paper_count.cg_max_iterations = f.model.nv();
  for (auto _ : state) {
    r = forward_dynamics(method, f.model, f.ws, f.s.q, f.s.v, f.s.u, f.qdd, paper_count);
    benchmark::DoNotOptimize(f.qdd.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
  state.SetLabel(std::string(fd_method_name(method)));
  state.counters["nv"] = f.model.nv();
  if (is_iterative(method)) {
    state.counters["cg_iterations"] = r.iterations;
    state.counters["cg_residual"] = r.residual;
    state.counters["cg_converged"] = r.converged ? 1 : 0;
    if (iterations_to_tol >= 0) state.counters["iterations_to_tol"] = iterations_to_tol;
  }
}

// Iterations the CG solve needs with a cap of 10 𝔑 (0: not converged), or −1
// when not measured.
int iterations_to_tolerance(FdMethod method, Fixture& f) {
  if (!is_iterative(method) || f.model.nv() > 128) return -1;
  FdOptions o;
  o.cg_max_iterations = 10 * f.model.nv();
  const CgResult r = forward_dynamics(method, f.model, f.ws, f.s.q, f.s.v, f.s.u, f.qdd, o);
  return r.converged ? r.iterations : 0;
}

void register_all(bool smoke) {
  for (FdMethod method : all_fd_methods()) {
    const std::string prefix = "BM_Fd_Reference/" + std::string(fd_method_name(method)) + "/";
    for (const char* arm : {"panda", "ur5"}) {
      Fixture& f = fixture(arm);
      const int to_tol = iterations_to_tolerance(method, f);
      benchmark::RegisterBenchmark(
          (prefix + arm).c_str(),
          [method, &f, to_tol](benchmark::State& st) { BM_Fd_Reference(st, method, f, to_tol); });
    }
    for (int n = 8; n <= (smoke ? 16 : 1024); n *= 2) {
      Fixture& f = fixture("random/n:" + std::to_string(n));
      const int to_tol = iterations_to_tolerance(method, f);
      benchmark::RegisterBenchmark(
          (prefix + "n:" + std::to_string(n)).c_str(),
          [method, &f, to_tol](benchmark::State& st) { BM_Fd_Reference(st, method, f, to_tol); });
    }
  }
}

// The smoke run (bench/CMakeLists.txt) asks for --benchmark_min_time=0.001.
bool is_smoke_run(int argc, char** argv) {
  const std::string key = "--benchmark_min_time=";
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a.rfind(key, 0) == 0) return std::strtod(a.c_str() + key.size(), nullptr) < 0.01;
  }
  return false;
}

}  // namespace
}  // namespace soadyn

int main(int argc, char** argv) {
#ifdef NDEBUG
  benchmark::AddCustomContext("build_type", "release (NDEBUG)");
#else
  benchmark::AddCustomContext("build_type", "debug (assertions on)");
#endif
  benchmark::AddCustomContext("compiler", __VERSION__);
  benchmark::AddCustomContext("impl", "core/ scalar reference, double, one state per call");
  const bool smoke = soadyn::is_smoke_run(argc, argv);
  benchmark::AddCustomContext("sweep", smoke ? "smoke (n <= 16)" : "n = 8 ... 1024");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  soadyn::register_all(smoke);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
