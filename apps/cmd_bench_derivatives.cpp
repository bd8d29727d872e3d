// soadyn bench derivatives: times the batched forward dynamics derivatives
// (parallel/batch_derivatives.hpp: ∂q̈/∂q, ∂q̈/∂v, ∂q̈/∂τ and q̈) over random
// states, blocks spread over --threads, against two baselines in the same
// run, precision and threads, and prints one JSON line. Its keys are a stable
// interface (docs/derivatives.md, "Timing"):
//   {"model", "nv", "batch", "precision", "isa", "threads", "backend",
//    "states_per_s", "fd_states_per_s", "finite_difference_states_per_s",
//    "fd_ratio", "finite_difference_speedup"}
// fd_states_per_s is one batched forward dynamics (`bench fd`'s SIMD kernels)
// of the same states; finite_difference_states_per_s is ∂q̈/∂q and ∂q̈/∂v by
// forward differences on that batched fd: 2 nv + 1 evaluations a state (the
// perturbed states θ ⊕ h e_c, β + h e_c are built before the clock starts;
// the differencing is timed). fd_ratio = fd_states_per_s / states_per_s is
// the cost of the derivatives in batched fd evaluations (the target:
// ≤ 4). Each figure is the median of repeated sweeps over the batch. If any
// random state's derivatives fail (kTinyJointInertia, …) nothing is timed:
// StatesFailed names them (exit 3).
#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "apps/bench_timing.hpp"
#include "apps/cli.hpp"
#include "apps/memory.hpp"
#include "core/random_chain.hpp"
#include "parallel/batch_derivatives.hpp"
#include "parallel/batch_tiles.hpp"
#include "parallel/block_dynamics.hpp"
#include "parallel/for_each_block.hpp"
#include "parallel/prepared_model.hpp"
#include "simd/isa.hpp"

namespace soadyn::cli {

namespace {

// Random states, batch-first: q (B, nq), v and tau (B, nv).
struct States {
  std::vector<double> q, v, tau;
};

States random_states(const Chain<double>& model, int batch) {
  States x;
  for (int b = 0; b < batch; ++b) {
    const RandomState s = random_state(model, static_cast<std::uint64_t>(b) + 1);
    x.q.insert(x.q.end(), s.q.begin(), s.q.end());
    x.v.insert(x.v.end(), s.v.begin(), s.v.end());
    x.tau.insert(x.tau.end(), s.u.begin(), s.u.end());
  }
  return x;
}

// For each state, the 2 nv + 1 states forward differences evaluate: the state
// itself, then θ ⊕ h e_c (c < nv, in the tangent space), then β + h e_c.
States perturbed_states(const Chain<double>& model, const States& x, int batch, double h) {
  const int nq = model.nq(), nv = model.nv();
  States p;
  std::vector<double> delta(static_cast<std::size_t>(nv)), q(static_cast<std::size_t>(nq));
  for (int b = 0; b < batch; ++b) {
    const double* qb = x.q.data() + static_cast<std::ptrdiff_t>(b) * nq;
    const double* vb = x.v.data() + static_cast<std::ptrdiff_t>(b) * nv;
    const double* tb = x.tau.data() + static_cast<std::ptrdiff_t>(b) * nv;
    for (int e = 0; e < 2 * nv + 1; ++e) {
      std::fill(delta.begin(), delta.end(), 0.0);
      if (e >= 1) delta[static_cast<std::size_t>((e - 1) % nv)] = h;
      const bool in_q = e >= 1 && e <= nv;
      for (const Link<double>& l : model.links())
        integrate_configuration(l.joint, qb + l.joint.iq, delta.data() + l.joint.iv,
                                in_q ? 1.0 : 0.0, q.data() + l.joint.iq);
      p.q.insert(p.q.end(), q.begin(), q.end());
      for (int k = 0; k < nv; ++k)
        p.v.push_back(vb[k] + (e > nv ? delta[static_cast<std::size_t>(k)] : 0.0));
      p.tau.insert(p.tau.end(), tb, tb + nv);
    }
  }
  return p;
}

// One sweep of the batched fd over every block of `tiles` into qdd (block b
// at b·block_size·nv, coordinate j of slot s at j·block_size + s).
template <typename S>
void fd_sweep(BlockDynamics<S>& dynamics, BatchTiles<S>& tiles, std::vector<S>& qdd, int nv,
              const ParallelOptions& options) {
  const std::size_t bs = tiles.block_size();
  for_each_block(tiles.n_blocks(), options, [&](std::size_t b, int thread) {
    const BlockView<S> x = tiles.block(b);
    dynamics.forward(x.q, x.v, x.tau, qdd.data() + b * bs * static_cast<std::size_t>(nv), bs,
                     static_cast<std::ptrdiff_t>(bs), thread);
  });
}

struct Rates {
  double derivatives, fd, finite_difference;
};

template <typename S>
Rates measure(const PreparedModel& prepared, int batch, const ParallelOptions& options,
              double seconds) {
  const Chain<double>& model = *prepared.chain_in<double>();
  const int nq = model.nq(), nv = model.nv();
  const auto B = static_cast<std::size_t>(batch), n = static_cast<std::size_t>(nv);
  const States x = random_states(model, batch);

  // The analytical derivatives, batch-first in S.
  const std::vector<S> q(x.q.begin(), x.q.end()), v(x.v.begin(), x.v.end()),
      tau(x.tau.begin(), x.tau.end());
  std::vector<S> qdd(B * n), d_dq(B * n * n), d_dv(B * n * n), d_dtau(B * n * n);
  const FdDerivativeOutputs<S> out{qdd.data(), d_dq.data(), d_dv.data(), d_dtau.data()};
  // A rate of failed dynamics is no benchmark result.
  const BatchReport report =
      batch_fd_derivatives<S>(prepared, batch, q.data(), v.data(), tau.data(), out, options);
  if (!report.ok())
    throw StatesFailed("bench derivatives: " + report.summary(5, "random state") +
                       "; no timing is reported");
  const double t_derivatives = median_pass_seconds(
      [&] {
        batch_fd_derivatives<S>(prepared, batch, q.data(), v.data(), tau.data(), out, options);
      },
      seconds / 3);

  // One batched fd of the same states.
  const auto dynamics = make_block_dynamics<S>(prepared, options.threads, true);
  BatchTiles<S> tiles(nq, nv, batch);
  tiles.load(x.q.data(), x.v.data());
  tiles.load_tau(x.tau.data());
  std::vector<S> fd_qdd(tiles.n_blocks() * tiles.block_size() * n);
  const double t_fd =
      median_pass_seconds([&] { fd_sweep(*dynamics, tiles, fd_qdd, nv, options); }, seconds / 3);

  // Forward differences on the batched fd: step √ε (of S) relative to 1.
  const double h = std::sqrt(static_cast<double>(std::numeric_limits<S>::epsilon()));
  const int per_state = 2 * nv + 1;
  const States p = perturbed_states(model, x, batch, h);
  BatchTiles<S> p_tiles(nq, nv, batch * per_state);
  p_tiles.load(p.q.data(), p.v.data());
  p_tiles.load_tau(p.tau.data());
  std::vector<S> p_qdd(p_tiles.n_blocks() * p_tiles.block_size() * n);
  const std::size_t bs = p_tiles.block_size();
  auto qdd_of = [&](std::size_t state, std::size_t j) {  // q̈_j of perturbed state `state`
    return p_qdd[(state / bs) * bs * n + j * bs + state % bs];
  };
  const double t_finite = median_pass_seconds(
      [&] {
        fd_sweep(*dynamics, p_tiles, p_qdd, nv, options);
        for_each_block(B, options, [&](std::size_t b, int) {
          const std::size_t base = b * static_cast<std::size_t>(per_state);
          for (std::size_t c = 0; c < n; ++c)
            for (std::size_t j = 0; j < n; ++j) {
              const S f0 = qdd_of(base, j);
              d_dq[(b * n + j) * n + c] = (qdd_of(base + 1 + c, j) - f0) / S(h);
              d_dv[(b * n + j) * n + c] = (qdd_of(base + 1 + n + c, j) - f0) / S(h);
            }
        });
      },
      seconds / 3);
  return {batch / t_derivatives, batch / t_fd, batch / t_finite};
}

// bench derivatives' options (soadyn bench derivatives --help).
struct BenchDerivativesOptions {
  ModelOptions model;
  int batch = 1024;
  std::string precision = "f64";
  ThreadOptions threads;
  double seconds = 3.0;
};

int run_bench_derivatives(const BenchDerivativesOptions& o) {
  if (!(o.seconds > 0)) throw UsageError("--seconds must be positive");
  const PreparedModel prepared(load_model_option(o.model));
  const Chain<double>& model = *prepared.chain_in<double>();
  const ParallelOptions par = parallel_options(o.threads);
  const bool f32 = use_float(o.precision);
  // The perturbed states of the forward differences dominate: (2 nv + 1) B
  // states in double and again in the tiles, their q̈, and three B·nv² outputs.
  const auto B = static_cast<std::uint64_t>(o.batch), nv = static_cast<std::uint64_t>(model.nv());
  const std::uint64_t row = static_cast<std::uint64_t>(model.nq()) + 3 * nv;
  check_memory(B * (2 * nv + 1) * row * (8 + (f32 ? 4 : 8)) + B * 3 * nv * nv * (f32 ? 4 : 8),
               "bench derivatives: --batch " + std::to_string(o.batch) + " of this " +
                   std::to_string(nv) + "-coordinate model",
               "the 2 nv + 1 states of the forward differences of every state, and three nv x "
               "nv matrices a state");
  const Rates r = f32 ? measure<float>(prepared, o.batch, par, o.seconds)
                      : measure<double>(prepared, o.batch, par, o.seconds);
  std::printf(
      "{\"model\":%s,\"nv\":%d,\"batch\":%d,\"precision\":\"%s\",\"isa\":\"%s\",\"threads\":%d,"
      "\"backend\":\"%s\",\"states_per_s\":%.6g,\"fd_states_per_s\":%.6g,"
      "\"finite_difference_states_per_s\":%.6g,\"fd_ratio\":%.4g,"
      "\"finite_difference_speedup\":%.4g}\n",
      json_string(model.name()).c_str(), model.nv(), o.batch, f32 ? "f32" : "f64",
      std::string(simd::isa_name(simd::active_isa())).c_str(), par.threads,
      std::string(backend_name(par.backend)).c_str(), r.derivatives, r.fd, r.finite_difference,
      r.fd / r.derivatives, r.derivatives / r.finite_difference);
  return 0;
}

}  // namespace

void add_bench_derivatives_command(CLI::App& bench, Action& action) {
  auto o = std::make_shared<BenchDerivativesOptions>();
  CLI::App* cmd = bench.add_subcommand(
      "derivatives",
      "Batched forward dynamics derivatives vs batched fd and forward differences, one JSON line");
  add_model_options(*cmd, o->model);
  add_integer_option(*cmd, "--batch", o->batch, 1, 1 << 20, "States in the batch");
  add_precision_option(*cmd, o->precision);
  add_thread_options(*cmd, o->threads);
  add_real_option(*cmd, "--seconds", o->seconds,
                  "Measuring time, split between the derivatives and the two baselines, s");
  cmd->callback([o, &action] { action = [o] { return run_bench_derivatives(*o); }; });
}

}  // namespace soadyn::cli
