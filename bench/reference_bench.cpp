// Single-state timings of the scalar reference algorithms in core/: Newton–Euler
// inverse dynamics (rnea), the CRB mass matrix (crba), articulated-body forward
// dynamics (aba) and CRB + Cholesky forward dynamics (cholesky_fd), on the
// bundled Panda and UR5 and on random revolute chains of n = 7, 64, 512 links.
//
// Names: BM_<Algo>_Reference/<model> and BM_<Algo>_Reference/random/n:<n>.
// Items processed = states (one state per iteration). The model, workspace,
// state and outputs are set up outside the timed loop.
#include <string>

#include <benchmark/benchmark.h>

#include "bench/bench_models.hpp"
#include "core/aba.hpp"
#include "core/cholesky_fd.hpp"
#include "core/crba.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"

namespace soadyn {
namespace {

// Everything one benchmark needs, built once per model.
struct Fixture {
  explicit Fixture(Chain<double> m)
      : model(std::move(m)),
        ws(model),
        s(random_state(model, 1)),
        tau(model.nv()),
        qdd(model.nv()),
        mass_matrix(model.nv(), model.nv()) {}
  Chain<double> model;
  Workspace<double> ws;
  RandomState s;
  VecX<double> tau, qdd;
  MatX<double> mass_matrix;
};

Fixture& fixture(const std::string& key) {
  return bench::cached_fixture<Fixture>(key);
}

// One call of an algorithm on the fixture's state; returns its output for DoNotOptimize.
using Call = const double* (*)(Fixture&);

const double* call_rnea(Fixture& f) {
  rnea(f.model, f.ws, f.s.q, f.s.v, f.s.u, f.tau);
  return f.tau.data();
}
const double* call_crba(Fixture& f) {
  crba(f.model, f.ws, f.s.q, f.mass_matrix);
  return f.mass_matrix.data();
}
const double* call_aba(Fixture& f) {
  aba(f.model, f.ws, f.s.q, f.s.v, f.s.u, f.qdd);
  return f.qdd.data();
}
const double* call_cholesky_fd(Fixture& f) {
  cholesky_fd(f.model, f.ws, f.s.q, f.s.v, f.s.u, f.qdd);
  return f.qdd.data();
}

// The timed loop of every benchmark here (kCall is a template argument, so the
// call is direct and inlinable, as if written out in the loop).
template <Call kCall>
void timed_loop(benchmark::State& state, Fixture& f) {
  for (auto _ : state) {
    benchmark::DoNotOptimize(kCall(f));
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

using BenchFn = void (*)(benchmark::State&, Fixture&);

void register_all() {
  const std::pair<const char*, BenchFn> algorithms[] = {
      {"BM_Rnea_Reference", timed_loop<call_rnea>},
      {"BM_Crba_Reference", timed_loop<call_crba>},
      {"BM_Aba_Reference", timed_loop<call_aba>},
      {"BM_CholeskyFd_Reference", timed_loop<call_cholesky_fd>},
  };
  for (const auto& [name, fn] : algorithms) {
    for (const char* arm : {"panda", "ur5"}) {
      Fixture& f = fixture(arm);
      benchmark::RegisterBenchmark((std::string(name) + "/" + arm).c_str(),
                                   [fn, &f](benchmark::State& st) { fn(st, f); });
    }
    for (int n : {7, 64, 512}) {
      Fixture& f = fixture("random/n:" + std::to_string(n));
      benchmark::RegisterBenchmark((std::string(name) + "/random/n:" + std::to_string(n)).c_str(),
                                   [fn, &f](benchmark::State& st) { fn(st, f); });
    }
  }
}

}  // namespace
}  // namespace soadyn

int main(int argc, char** argv) {
#ifdef NDEBUG
  benchmark::AddCustomContext("build_type", "release (NDEBUG)");
#else
  benchmark::AddCustomContext("build_type", "debug (assertions on)");
#endif
#ifdef __OPTIMIZE__
  benchmark::AddCustomContext("optimized", "yes");
#else
  benchmark::AddCustomContext("optimized", "no");
#endif
  benchmark::AddCustomContext("compiler", __VERSION__);
  benchmark::AddCustomContext("impl", "core/ scalar reference, double, one state per call");
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  soadyn::register_all();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
