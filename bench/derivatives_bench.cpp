// The reference dynamics derivatives (core/*_derivatives.hpp, docs/derivatives.md)
// against what a user would do without them, single state and batched.
//
// Names: BM_<What>_Reference/<model> (one state per iteration) and
// BM_FdDerivatives_Batch/<model>/threads:<t> (batch of 1024 states per
// iteration). Items processed = states. Set-up (model, workspaces, states,
// outputs) is outside the timed loops.
//   IdDerivatives        ∂T/∂θ, ∂T/∂β, 𝔐 and T (core::inverse_dynamics_derivatives)
//   FdDerivatives        ∂β̇/∂θ, ∂β̇/∂β, 𝔐⁻¹ and β̇ (core::forward_dynamics_derivatives)
//   FdForwardDifferences ∂β̇/∂θ, ∂β̇/∂β by forward differences of core::aba: 2 nv + 1 calls
//   Aba                  one core::aba, the unit of the two above
//
// Instruction counts (repeatable under load): `derivatives_bench --instructions [n]`
// runs each part below (count_*) over 200 random states of the Panda, or 10 of
// a random revolute/prismatic chain of n links, in its own function:
//   valgrind --tool=callgrind --callgrind-out-file=cg.out BENCH --instructions [n]
//   callgrind_annotate --inclusive=yes cg.out | grep count_
// (BENCH = build/ci/bench/derivatives_bench)
// gives 200 (10) × the instructions per state of each; docs/derivatives.md quotes them.
#include <cstdlib>
#include <cstring>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>

#include <Eigen/Cholesky>

#include "core/aba.hpp"
#include "core/fd_status.hpp"
#include "core/forward_dynamics_derivatives.hpp"
#include "core/inverse_dynamics_derivatives.hpp"
#include "core/minv.hpp"
#include "core/random_chain.hpp"
#include "core/rnea.hpp"
#include "io/model_file.hpp"
#include "parallel/batch_derivatives.hpp"

namespace soadyn {
namespace {

constexpr int kBatch = 1024;

struct Fixture {
  explicit Fixture(Chain<double> m)
      : model(std::move(m)),
        prepared(model),
        ws(model),
        dws(model),
        id(model),
        fd(model),
        qdd(model.nv()) {
    for (int s = 0; s < kBatch; ++s) {
      const RandomState r = random_state(model, static_cast<std::uint64_t>(s) + 1);
      states.push_back(r);
      q.insert(q.end(), r.q.data(), r.q.data() + model.nq());
      v.insert(v.end(), r.v.data(), r.v.data() + model.nv());
      tau.insert(tau.end(), r.u.data(), r.u.data() + model.nv());
    }
    const auto nv = static_cast<std::size_t>(model.nv());
    out_qdd.resize(kBatch * nv);
    for (std::vector<double>* m3 : {&out_dq, &out_dv, &out_dtau}) m3->resize(kBatch * nv * nv);
  }
  Chain<double> model;
  PreparedModel prepared;  // what Python and the CLI call the batched derivatives on
  Workspace<double> ws;
  DerivativesWorkspace<double> dws;
  IdDerivatives<double> id;
  FdDerivatives<double> fd;
  VecX<double> qdd;
  std::vector<RandomState> states;
  std::vector<double> q, v, tau, out_qdd, out_dq, out_dv, out_dtau;
};

Fixture& fixture(const std::string& name) {
  static std::map<std::string, std::unique_ptr<Fixture>> cache;
  auto& f = cache[name];
  if (!f) f = std::make_unique<Fixture>(load_model(std::string(SOADYN_MODELS_DIR) + "/" + name));
  return *f;
}

void BM_IdDerivatives_Reference(benchmark::State& state, const std::string& model) {
  Fixture& f = fixture(model);
  const RandomState& s = f.states[0];
  for (auto _ : state) {
    inverse_dynamics_derivatives(f.model, f.dws, s.q, s.v, s.u, f.id);
    benchmark::DoNotOptimize(f.id.dtau_dq.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FdDerivatives_Reference(benchmark::State& state, const std::string& model) {
  Fixture& f = fixture(model);
  const RandomState& s = f.states[0];
  for (auto _ : state) {
    forward_dynamics_derivatives(f.model, f.dws, s.q, s.v, s.u, f.fd);
    benchmark::DoNotOptimize(f.fd.dqdd_dq.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

// β̇ at the state, then one coordinate moved by h at a time (θ ⊕ h e_c for θ).
void forward_differences(Fixture& f, const RandomState& s, VecX<double>& moved) {
  const double h = 1e-7;
  aba(f.model, f.ws, s.q, s.v, s.u, f.qdd);
  VecX<double> q = s.q, v = s.v;
  for (const Link<double>& l : f.model.links()) {
    const Joint<double>& j = l.joint;
    for (int c = 0; c < j.nv; ++c) {
      SmallVec<double> e = SmallVec<double>::Zero(j.nv);
      e[c] = 1;
      integrate_configuration(j, s.q.data() + j.iq, e.data(), h, q.data() + j.iq);
      aba(f.model, f.ws, q, s.v, s.u, moved);
      f.fd.dqdd_dq.col(j.iv + c) = (moved - f.qdd) / h;
      q.segment(j.iq, j.nq) = s.q.segment(j.iq, j.nq);
    }
  }
  for (int c = 0; c < f.model.nv(); ++c) {
    v[c] += h;
    aba(f.model, f.ws, s.q, v, s.u, moved);
    f.fd.dqdd_dv.col(c) = (moved - f.qdd) / h;
    v[c] = s.v[c];
  }
}

void BM_FdForwardDifferences_Reference(benchmark::State& state, const std::string& model) {
  Fixture& f = fixture(model);
  const RandomState& s = f.states[0];
  VecX<double> moved(f.model.nv());
  for (auto _ : state) {
    forward_differences(f, s, moved);
    benchmark::DoNotOptimize(f.fd.dqdd_dq.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_Aba_Reference(benchmark::State& state, const std::string& model) {
  Fixture& f = fixture(model);
  const RandomState& s = f.states[0];
  for (auto _ : state) {
    aba(f.model, f.ws, s.q, s.v, s.u, f.qdd);
    benchmark::DoNotOptimize(f.qdd.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations());
}

void BM_FdDerivatives_Batch(benchmark::State& state, const std::string& model) {
  Fixture& f = fixture(model);
  const ParallelOptions options{static_cast<int>(state.range(0)), default_backend()};
  for (auto _ : state) {
    const BatchReport report = batch_fd_derivatives(
        f.prepared, kBatch, f.q.data(), f.v.data(), f.tau.data(),
        {f.out_qdd.data(), f.out_dq.data(), f.out_dv.data(), f.out_dtau.data()}, options);
    benchmark::DoNotOptimize(report.ok());
    benchmark::DoNotOptimize(f.out_dq.data());
    benchmark::ClobberMemory();
  }
  state.SetItemsProcessed(state.iterations() * kBatch);
  state.counters["threads"] = static_cast<double>(state.range(0));
}

// The parts of the reference derivatives, each over `count` states, for callgrind.

[[gnu::noinline]] void count_aba(Fixture& f, int count) {
  for (int s = 0; s < count; ++s) {
    const RandomState& r = f.states[static_cast<std::size_t>(s)];
    aba(f.model, f.ws, r.q, r.v, r.u, f.qdd);
    benchmark::DoNotOptimize(f.qdd.data());
  }
}

[[gnu::noinline]] void count_rnea(Fixture& f, int count) {
  for (int s = 0; s < count; ++s) {
    const RandomState& r = f.states[static_cast<std::size_t>(s)];
    rnea(f.model, f.ws, r.q, r.v, r.u, f.qdd);
    benchmark::DoNotOptimize(f.qdd.data());
  }
}

[[gnu::noinline]] void count_joint_inertia_check(Fixture& f, int count) {
  for (int s = 0; s < count; ++s) {
    const FdStatus st =
        check_joint_inertias(f.model, f.ws, f.states[static_cast<std::size_t>(s)].q);
    benchmark::DoNotOptimize(st.min_joint_inertia_ratio);
  }
}

[[gnu::noinline]] void count_id_derivatives(Fixture& f, int count) {
  for (int s = 0; s < count; ++s) {
    const RandomState& r = f.states[static_cast<std::size_t>(s)];
    inverse_dynamics_derivatives(f.model, f.dws, r.q, r.v, r.u, f.id);
    benchmark::DoNotOptimize(f.id.dtau_dq.data());
  }
}

[[gnu::noinline]] void count_fd_derivatives(Fixture& f, int count) {
  for (int s = 0; s < count; ++s) {
    const RandomState& r = f.states[static_cast<std::size_t>(s)];
    forward_dynamics_derivatives(f.model, f.dws, r.q, r.v, r.u, f.fd);
    benchmark::DoNotOptimize(f.fd.dqdd_dq.data());
  }
}

[[gnu::noinline]] void count_forward_differences(Fixture& f, int count) {
  VecX<double> moved(f.model.nv());
  for (int s = 0; s < count; ++s) {
    forward_differences(f, f.states[static_cast<std::size_t>(s)], moved);
    benchmark::DoNotOptimize(f.fd.dqdd_dq.data());
  }
}

// The three ways to get 𝔐⁻¹ and −𝔐⁻¹ ∂T/∂x (twice) from the 𝔐 and ∂T/∂θ of one state
// (docs/derivatives.md, "Choosing the route").
struct InverseScratch {
  explicit InverseScratch(int nv) : llt(nv), minv(nv, nv), a(nv, nv), b(nv, nv) {}
  Eigen::LLT<MatX<double>> llt;
  MatX<double> minv, a, b;
};

[[gnu::noinline]] void count_inverse_lemma6(Fixture& f, InverseScratch& x, int count) {
  for (int s = 0; s < count; ++s) {
    mass_matrix_inverse(f.model, f.ws, f.states[static_cast<std::size_t>(s)].q, x.minv);
    x.a.noalias() = -x.minv * f.id.dtau_dq;
    x.b.noalias() = -x.minv * f.id.dtau_dv;
    benchmark::DoNotOptimize(x.b.data());
  }
}

[[gnu::noinline]] void count_inverse_cholesky(Fixture& f, InverseScratch& x, int count) {
  for (int s = 0; s < count; ++s) {
    x.llt.compute(f.id.dtau_dqdd);
    x.minv.setIdentity();
    x.llt.solveInPlace(x.minv);
    x.a.noalias() = -x.minv * f.id.dtau_dq;
    x.b.noalias() = -x.minv * f.id.dtau_dv;
    benchmark::DoNotOptimize(x.b.data());
  }
}

[[gnu::noinline]] void count_inverse_cholesky_solves(Fixture& f, InverseScratch& x, int count) {
  for (int s = 0; s < count; ++s) {
    x.llt.compute(f.id.dtau_dqdd);
    x.minv.setIdentity();
    x.llt.solveInPlace(x.minv);
    x.a = -f.id.dtau_dq;
    x.llt.solveInPlace(x.a);
    x.b = -f.id.dtau_dv;
    x.llt.solveInPlace(x.b);
    benchmark::DoNotOptimize(x.b.data());
  }
}

// The Panda, or a random revolute/prismatic chain of n links (seed 3).
void count_instructions(int n) {
  std::unique_ptr<Fixture> random;
  if (n > 0) {
    RandomChainOptions o;
    o.n_links = n;
    o.seed = 3;
    o.types = {JointType::kRevolute, JointType::kPrismatic};
    random = std::make_unique<Fixture>(random_chain(o));
  }
  Fixture& f = random ? *random : fixture("panda.urdf");
  const int count = n > 0 ? 10 : 200;
  count_aba(f, count);
  count_rnea(f, count);
  count_joint_inertia_check(f, count);
  count_id_derivatives(f, count);
  count_fd_derivatives(f, count);
  count_forward_differences(f, count);
  InverseScratch x(f.model.nv());
  count_inverse_lemma6(f, x, count);
  count_inverse_cholesky(f, x, count);
  count_inverse_cholesky_solves(f, x, count);
}

void register_all() {
  for (const char* model : {"panda.urdf", "ur5.urdf", "humanoid_arm.json"}) {
    const std::string name(model);
    const std::string label = name.substr(0, name.find('.'));
    benchmark::RegisterBenchmark(("BM_IdDerivatives_Reference/" + label).c_str(),
                                 BM_IdDerivatives_Reference, name);
    benchmark::RegisterBenchmark(("BM_FdDerivatives_Reference/" + label).c_str(),
                                 BM_FdDerivatives_Reference, name);
    benchmark::RegisterBenchmark(("BM_FdForwardDifferences_Reference/" + label).c_str(),
                                 BM_FdForwardDifferences_Reference, name);
    benchmark::RegisterBenchmark(("BM_Aba_Reference/" + label).c_str(), BM_Aba_Reference, name);
  }
  benchmark::RegisterBenchmark("BM_FdDerivatives_Batch/panda", BM_FdDerivatives_Batch,
                               std::string("panda.urdf"))
      ->ArgName("threads")
      ->Arg(1)
      ->Arg(2)
      ->UseRealTime();
}

}  // namespace
}  // namespace soadyn

int main(int argc, char** argv) {
  if (argc >= 2 && std::strcmp(argv[1], "--instructions") == 0) {
    soadyn::count_instructions(argc > 2 ? std::atoi(argv[2]) : 0);
    return 0;
  }
  soadyn::register_all();
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
