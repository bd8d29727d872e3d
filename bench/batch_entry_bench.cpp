// The public batch entry points (parallel/batch_eval.hpp) against the kernels
// they call, single thread, f64, active ISA, in one run:
//
//   BM_Entry/<fd|id|mass>/<model>/batch:<B>   batch_forward_dynamics (ABA),
//       batch_inverse_dynamics (RNEA), batch_mass_matrix (CRB) on B batch-first
//       random states: the whole call (checks, packing, kernel, report)
//   BM_Kernel/<aba|rnea|crba>/<model>/batch:<B>  the W-lane SIMD kernel on the
//       same states already in SoA form (B > 1), or the one-lane kernel (B = 1)
//   BM_Core/<aba|rnea|crba>/<model>          core/ on one state (the scalar reference)
//
// with <model> = panda, ur5, random/n:64, and for the CRB mass matrix also
// random/n:256 (BM_Core/crba and the one-lane BM_Kernel/crba/…/batch:1 only:
// a 256-link batch of 1024 mass matrices would be 0.5 GB), so that core::crba
// is timed against the kernel at 7, 64 and 256 links. Items processed = states, so the
// states/s columns compare directly: the per-call cost of an entry point is
// BM_Entry/…/batch:1 against BM_Kernel/…/batch:1 (target ≤ 2×), the batched
// throughput BM_Entry/…/batch:1024 against BM_Core (issue 15's targets: id
// ≥ 15 M Panda states/s, mass ≥ 10× Pinocchio's crba ≈ 2 M/s).
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include "bench/bench_models.hpp"
#include "core/aba.hpp"
#include "core/crba.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "parallel/batch_eval.hpp"
#include "simd/batch_dynamics.hpp"

namespace soadyn {
namespace {

// B random states of one model, batch-first and in SoA form, with outputs.
struct Fixture {
  Fixture(const Chain<double>& c, int B)
      : chain(c),
        prepared(c),
        ws(prepared.kernels<double>(), simd::crba_staged_rows(prepared.kernels<double>())),
        core_ws(c),
        batch(B),
        q(c.nq(), B),
        v(c.nv(), B),
        u(c.nv(), B),
        out(c.nv(), B),
        mass(c.nv() * c.nv(), B) {
    for (int b = 0; b < B; ++b) {
      const RandomState s = random_state(c, static_cast<std::uint64_t>(b) + 1);
      rows_q.insert(rows_q.end(), s.q.data(), s.q.data() + s.q.size());
      rows_v.insert(rows_v.end(), s.v.data(), s.v.data() + s.v.size());
      rows_u.insert(rows_u.end(), s.u.data(), s.u.data() + s.u.size());
    }
    q.pack_from(rows_q.data());
    v.pack_from(rows_v.data());
    u.pack_from(rows_u.data());
    rows_out.resize(static_cast<std::size_t>(B * c.nv() * c.nv()));
  }
  Chain<double> chain;
  PreparedModel prepared;
  simd::BatchWorkspace<double> ws;
  Workspace<double> core_ws;
  int batch;
  std::vector<double> rows_q, rows_v, rows_u, rows_out;
  simd::SoaBatch<double> q, v, u, out, mass;
};

Fixture& fixture(const std::string& model, int B) {
  static std::map<std::string, std::unique_ptr<Fixture>> cache;
  auto& f = cache[model + "/" + std::to_string(B)];
  if (!f) f = std::make_unique<Fixture>(bench::bench_model(model), B);
  return *f;
}

template <typename Body>
void run(benchmark::State& state, int batch, Body body) {
  for (auto _ : state) {
    body();
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations()) * batch);
}

void entry(benchmark::State& state, Fixture& f, const std::string& algo) {
  const auto B = static_cast<std::size_t>(f.batch);
  double* out = f.rows_out.data();
  run(state, f.batch, [&] {
    BatchReport r =
        algo == "fd"
            ? batch_forward_dynamics<double>(f.prepared, FdMethod::kAba, B, f.rows_q.data(),
                                             f.rows_v.data(), f.rows_u.data(), out)
        : algo == "id"
            ? batch_inverse_dynamics<double>(f.prepared, IdMethod::kRnea, B, f.rows_q.data(),
                                             f.rows_v.data(), f.rows_u.data(), out)
            : batch_mass_matrix<double>(f.prepared, MassMatrixMethod::kCrb, B, f.rows_q.data(),
                                        out);
    benchmark::DoNotOptimize(r);
  });
}

void kernel(benchmark::State& state, Fixture& f, const std::string& algo) {
  const simd::BatchModel<double>& m = f.prepared.kernels<double>();
  const int nq = f.chain.nq(), nv = f.chain.nv();
  if (f.batch == 1) {
    const Eigen::Map<const VecX<double>> q(f.rows_q.data(), nq), v(f.rows_v.data(), nv),
        u(f.rows_u.data(), nv);
    Eigen::Map<VecX<double>> out(f.rows_out.data(), nv);
    Eigen::Map<MatX<double>> M(f.rows_out.data(), nv, nv);
    run(state, 1, [&] {
      if (algo == "aba")
        simd::aba(m, f.ws, q, v, u, out);
      else if (algo == "rnea")
        simd::rnea(m, f.ws, q, v, u, out);
      else
        simd::crba(m, f.ws, q, M);
    });
    return;
  }
  run(state, f.batch, [&] {
    if (algo == "aba")
      simd::batch_aba(m, f.ws, f.q, f.v, f.u, f.out);
    else if (algo == "rnea")
      simd::batch_rnea(m, f.ws, f.q, f.v, f.u, f.out);
    else
      simd::batch_crba(m, f.ws, f.q, f.mass);
  });
}

void core_reference(benchmark::State& state, Fixture& f, const std::string& algo) {
  const int nq = f.chain.nq(), nv = f.chain.nv();
  const Eigen::Map<const VecX<double>> q(f.rows_q.data(), nq), v(f.rows_v.data(), nv),
      u(f.rows_u.data(), nv);
  Eigen::Map<VecX<double>> out(f.rows_out.data(), nv);
  Eigen::Map<MatX<double>> M(f.rows_out.data(), nv, nv);
  run(state, 1, [&] {
    if (algo == "aba")
      aba(f.chain, f.core_ws, q, v, u, out);
    else if (algo == "rnea")
      rnea(f.chain, f.core_ws, q, v, u, out);
    else
      crba(f.chain, f.core_ws, q, M);
  });
}

void register_all() {
  const std::pair<const char*, const char*> algos[] = {
      {"fd", "aba"}, {"id", "rnea"}, {"mass", "crba"}};
  for (const char* model : {"panda", "ur5", "random/n:64"}) {
    for (const auto& [entry_name, kernel_name] : algos) {
      const std::string e = entry_name, k = kernel_name;
      for (int B : {1, 1024}) {
        const std::string tail = std::string("/") + model + "/batch:" + std::to_string(B);
        Fixture& f = fixture(model, B);
        benchmark::RegisterBenchmark(("BM_Entry/" + e + tail).c_str(),
                                     [&f, e](benchmark::State& st) { entry(st, f, e); });
        benchmark::RegisterBenchmark(("BM_Kernel/" + k + tail).c_str(),
                                     [&f, k](benchmark::State& st) { kernel(st, f, k); });
      }
      Fixture& one = fixture(model, 1);
      benchmark::RegisterBenchmark(("BM_Core/" + k + "/" + model).c_str(),
                                   [&one, k](benchmark::State& st) { core_reference(st, one, k); });
    }
  }
  Fixture& long_chain = fixture("random/n:256", 1);
  benchmark::RegisterBenchmark(
      "BM_Kernel/crba/random/n:256/batch:1",
      [&long_chain](benchmark::State& st) { kernel(st, long_chain, "crba"); });
  benchmark::RegisterBenchmark("BM_Core/crba/random/n:256", [&long_chain](benchmark::State& st) {
    core_reference(st, long_chain, "crba");
  });
}

}  // namespace
}  // namespace soadyn

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  soadyn::register_all();
  benchmark::AddCustomContext("isa",
                              std::string(soadyn::simd::isa_name(soadyn::simd::active_isa())));
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
