#include "parallel/batch_eval.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <utility>
#include <vector>

#include "core/aba.hpp"
#include "core/crb_inverse_dynamics.hpp"
#include "core/crb_inverse_dynamics_split.hpp"
#include "core/error.hpp"
#include "core/fd_status.hpp"
#include "core/finite.hpp"
#include "core/minv.hpp"
#include "core/rnea.hpp"
#include "parallel/batch_tiles.hpp"
#include "parallel/block_dynamics.hpp"
#include "parallel/reference_dynamics.hpp"
#include "parallel/two_thread_crb.hpp"
#include "simd/batch_dynamics.hpp"

namespace soadyn {

namespace {

template <typename S>
using ConstMap = Eigen::Map<const VecX<S>>;
template <typename S>
using Map = Eigen::Map<VecX<S>>;

// One batch-first input array: B × n entries named `name`.
template <typename S>
struct Input {
  const S* data;
  int n;
  const char* name;
};

// Refuses non-finite entries and (in q) non-unit quaternions, naming the
// state, before anything is computed.
template <typename S>
void check_states(const PreparedModel& model, std::size_t batch, const Input<S>& q,
                  std::initializer_list<Input<S>> others) {
  const Chain<S>& chain = *model.chain_in<S>();
  const bool quaternions =
      std::any_of(chain.links().begin(), chain.links().end(),
                  [](const Link<S>& l) { return l.joint.traits().has_quaternion(); });
  const auto whole_input_finite = [batch](const Input<S>& x) {
    return all_finite(x.data, batch * static_cast<std::size_t>(x.n));
  };
  // one vectorised pass first; the state-by-state loop finds and names what it refused
  const bool finite =
      whole_input_finite(q) && std::all_of(others.begin(), others.end(), whole_input_finite);
  if (finite && !quaternions) return;
  for (std::size_t b = 0; b < batch; ++b) {
    // the message is built on failure only: no allocation per state
    auto state = [b] { return "state " + std::to_string(b) + ": "; };
    auto check_finite = [&](const Input<S>& x) {
      const S* row = x.data + b * static_cast<std::size_t>(x.n);
      for (int j = 0; j < x.n; ++j)
        if (!std::isfinite(static_cast<double>(row[j])))
          throw InputError(state() + x.name + "[" + std::to_string(j) + "] is not a finite number");
    };
    if (!finite) {
      check_finite(q);
      for (const Input<S>& x : others) check_finite(x);
    }
    if (!quaternions) continue;
    try {
      check_unit_quaternions(chain, q.data + b * static_cast<std::size_t>(q.n));
    } catch (const InputError& e) {
      throw InputError(state() + e.what());
    }
  }
}

template <typename S>
void fill_nan(S* x, std::size_t n) {
  std::fill_n(x, n, std::numeric_limits<S>::quiet_NaN());
}

// The first non-finite entry of one state's result x (n values; `cols` > 0:
// an n/cols × cols matrix, row-major) as a kNonFinite status naming it
// as forward_dynamics_checked words it ("output tau[3] = -nan", "output
// mass[0, 2] = inf"), or ok when every entry is finite.
template <typename S>
StateStatus check_result(const S* x, std::size_t n, const char* name, std::size_t cols = 0) {
  for (std::size_t i = 0; i < n; ++i) {
    if (std::isfinite(x[i])) continue;
    const std::string at =
        cols ? std::to_string(i / cols) + ", " + std::to_string(i % cols) : std::to_string(i);
    char value[32];
    std::snprintf(value, sizeof value, "%g", static_cast<double>(x[i]));
    return {Failure::kNonFinite, -1, std::string("output ") + name + "[" + at + "] = " + value};
  }
  return {};
}

// One report per thread, merged in index order at the end (the same report
// for every thread count).
class ThreadReports {
 public:
  ThreadReports(std::size_t batch, int threads)
      : batch_(batch), reports_(static_cast<std::size_t>(threads), BatchReport(batch)) {}
  void add(int thread, std::size_t index, StateStatus status) {
    reports_[static_cast<std::size_t>(thread)].add(index, std::move(status));
  }
  BatchReport merged() {
    BatchReport report(batch_);
    for (BatchReport& r : reports_) report.merge(std::move(r));
    return report;
  }

 private:
  std::size_t batch_;
  std::vector<BatchReport> reports_;
};

// Runs eval(thread scratch, state) → StateStatus over every state, in the
// blocks of parallel/batch_tiles.hpp spread over the threads; each thread's
// scratch is made by make() when it first runs a block. A failed state's
// `width` outputs (at out + state · width) are NaN-filled.
template <typename S, typename Scratch, typename Make, typename Eval>
BatchReport for_each_state(std::size_t batch, const ParallelOptions& parallel, Make make, Eval eval,
                           S* out, std::size_t width) {
  if (batch == 0) return BatchReport(0);
  const std::size_t block = block_size_for(batch);
  std::vector<std::optional<Scratch>> scratch(static_cast<std::size_t>(parallel.threads));
  ThreadReports reports(batch, parallel.threads);
  for_each_block((batch + block - 1) / block, parallel, [&](std::size_t b, int thread) {
    std::optional<Scratch>& mine = scratch[static_cast<std::size_t>(thread)];
    if (!mine) mine.emplace(make());
    for (std::size_t s = b * block; s < std::min(batch, (b + 1) * block); ++s) {
      StateStatus st = eval(*mine, s);
      if (st.ok()) continue;
      fill_nan(out + s * width, width);
      reports.add(thread, s, std::move(st));
    }
  });
  return reports.merged();
}

// Whether cg / pcg should take the two-thread CRB products (double, two
// threads, a chain past the measured crossover).
template <typename S>
bool two_thread_cg(const PreparedModel& model, FdMethod method, const BatchOptions& options) {
  return std::is_same_v<S, double> && is_iterative(method) && options.parallel.threads == 2 &&
         model.chain().n_links() >= kTwoThreadCrbMinLinks;
}

// Whether id --method crb should run its one state on both threads (double,
// one state, two threads or more, a chain past the crossover): otherwise the
// rows are spread over the threads.
template <typename S>
bool two_thread_id(const PreparedModel& model, IdMethod method, std::size_t batch,
                   const BatchOptions& options) {
  return std::is_same_v<S, double> && method == IdMethod::kCrb && batch == 1 &&
         options.parallel.threads >= 2 && model.chain().n_links() >= kTwoThreadCrbIdMinLinks;
}

// Whether id --method crb runs the split schedule's operations (double, a
// chain past the two-thread crossover), whatever the thread count and batch.
template <typename S>
bool split_id(const PreparedModel& model, IdMethod method) {
  return std::is_same_v<S, double> && method == IdMethod::kCrb &&
         model.chain().n_links() >= kTwoThreadCrbIdMinLinks;
}

template <typename S>
BatchReport reference_fd(const PreparedModel& model, FdMethod method, std::size_t batch, const S* q,
                         const S* v, const S* tau, S* qdd, const BatchOptions& options,
                         CgResult* cg) {
  const Chain<S>& chain = *model.chain_in<S>();
  const auto nq = static_cast<std::size_t>(chain.nq()), nv = static_cast<std::size_t>(chain.nv());
  ParallelOptions parallel = options.parallel;
  MassProduct<S>* product = nullptr;
  if constexpr (std::is_same_v<S, double>) {
    if (two_thread_cg<S>(model, method, options)) {
      product = &two_thread_crb_of_this_thread();
      parallel.threads = 1;  // the states one after the other, each on both threads
    }
  }
  return for_each_state<S, Workspace<S>>(
      batch, parallel, [&] { return Workspace<S>(chain); },
      [&](Workspace<S>& ws, std::size_t s) {
        Map<S> out(qdd + s * nv, static_cast<Eigen::Index>(nv));
        const FdStatus st = forward_dynamics_checked<S>(
            method, chain, ws, ConstMap<S>(q + s * nq, static_cast<Eigen::Index>(nq)),
            ConstMap<S>(v + s * nv, static_cast<Eigen::Index>(nv)),
            ConstMap<S>(tau + s * nv, static_cast<Eigen::Index>(nv)), out, options.fd, product);
        if (cg) cg[s] = st.cg;
        return StateStatus(st);
      },
      qdd, nv);
}

// One state: the one-lane AB kernel (with the accuracy check) on the caller's
// arrays, with a workspace from the model's pool — no allocation after the
// first call (see simd_unchecked on the last bits). False when the accuracy check flags the state
// or β̇ is not finite: the caller then takes the general path, which redoes it on the checked
// reference.
template <typename S>
bool one_state_fd(const PreparedModel& model, const S* q, const S* v, const S* tau, S* qdd) {
  const simd::BatchModel<S>& kernels = model.kernels<S>();
  const int nq = kernels.nq(), nv = kernels.nv();
  const PreparedModel::Borrowed<S> ws = model.borrow_workspace<S>();
  S check = 0;
  simd::aba(kernels, *ws, Eigen::Map<const VecX<S>>(q, nq), Eigen::Map<const VecX<S>>(v, nv),
            Eigen::Map<const VecX<S>>(tau, nv), Eigen::Map<VecX<S>>(qdd, nv), check);
  return check > S(0) && check_result(qdd, static_cast<std::size_t>(nv), "qdd").ok();
}

// The SIMD AB kernels over SoA tiles (one per thread): pack, BlockDynamics
// (flagged states on the checked reference), unpack.
template <typename S>
BatchReport simd_fd(const PreparedModel& model, std::size_t batch, const S* q, const S* v,
                    const S* tau, S* qdd, const BatchOptions& options) {
  const Chain<double>& chain = model.chain();
  const int threads = options.parallel.threads;
  BatchTiles<S> tiles({chain.nq(), chain.nv(), chain.nv(), chain.nv()}, batch,
                      static_cast<std::size_t>(threads));
  const std::unique_ptr<BlockDynamics<S>> dynamics = make_block_dynamics<S>(model, threads, true);
  const std::size_t bs = tiles.block_size();
  std::vector<std::vector<StateStatus>> status(static_cast<std::size_t>(threads),
                                               std::vector<StateStatus>(bs));
  ThreadReports reports(batch, threads);
  for_each_block(tiles.n_blocks(), options.parallel, [&](std::size_t b, int thread) {
    const auto t = static_cast<std::size_t>(thread);
    tiles.pack(t, 0, q, b);
    tiles.pack(t, 1, v, b);
    tiles.pack(t, 2, tau, b);
    const std::size_t count = tiles.count(b);
    dynamics->forward(tiles.field(t, 0), tiles.field(t, 1), tiles.field(t, 2), tiles.field(t, 3),
                      count, static_cast<std::ptrdiff_t>(bs), thread, status[t].data());
    tiles.unpack(t, 3, qdd, b);
    for (std::size_t k = 0; k < count; ++k)
      if (!status[t][k].ok()) reports.add(thread, b * bs + k, std::move(status[t][k]));
  });
  return reports.merged();
}

// A batch on one of the kernels without an accuracy check (Newton–Euler,
// CRB) over SoA tiles, one per thread: pack the batch-first inputs (rows
// in_rows[f]) into fields 0 … n−1, run(ws, inputs, output view) on each
// block, unpack the output (out_rows) from the last field. A state whose
// output is not finite fails with kNonFinite (check_result: `what` names the
// output, `cols` > 0 makes it a matrix).
//
// One state goes straight through run_one(ws), the one-lane kernel, with a
// workspace from the model's pool (no allocation after the first call): a W-lane
// kernel would compute all W lanes for it (2.7× the one-lane kernel's time for
// the Panda's 𝔐). Its last bits may differ from the same state's in a batch
// (the W-lane kernels fuse multiply-adds and take xsimd's sin and cos, the
// one-lane kernel libm's); batches give the same bits for any thread count.
template <typename S, typename Run, typename RunOne>
BatchReport simd_unchecked(const PreparedModel& model, std::size_t batch,
                           std::initializer_list<std::pair<const S*, int>> inputs, S* out,
                           int out_rows, int staged_rows, const char* what, std::size_t cols,
                           const BatchOptions& options, Run run, RunOne run_one) {
  const int threads = options.parallel.threads;
  const simd::BatchModel<S>& kernels = model.kernels<S>();
  const auto width = static_cast<std::size_t>(out_rows);
  if (batch == 1) {
    run_one(*model.borrow_workspace<S>());
    BatchReport report(1);
    StateStatus st = check_result(out, width, what, cols);
    if (!st.ok()) {
      fill_nan(out, width);
      report.add(0, std::move(st));
    }
    return report;
  }
  std::vector<int> rows;
  for (const auto& in : inputs) rows.push_back(in.second);
  rows.push_back(out_rows);
  const int n_in = static_cast<int>(inputs.size());
  BatchTiles<S> tiles(rows, batch, static_cast<std::size_t>(threads));
  std::vector<std::optional<simd::BatchWorkspace<S>>> ws(static_cast<std::size_t>(threads));
  ThreadReports reports(batch, threads);
  const auto bs = static_cast<std::ptrdiff_t>(tiles.block_size());
  for_each_block(tiles.n_blocks(), options.parallel, [&](std::size_t b, int thread) {
    const auto t = static_cast<std::size_t>(thread);
    if (!ws[t]) ws[t].emplace(kernels, staged_rows);
    int f = 0;
    for (const auto& in : inputs) tiles.pack(t, f++, in.first, b);
    const auto n = static_cast<std::ptrdiff_t>(tiles.count(b));
    std::array<simd::SoaConstView<S>, 3> in_views{};
    for (int k = 0; k < n_in; ++k)
      in_views[static_cast<std::size_t>(k)] = {tiles.field(t, k), rows[static_cast<std::size_t>(k)],
                                               n, bs};
    run(*ws[t], in_views, simd::SoaView<S>{tiles.field(t, n_in), out_rows, n, bs});
    tiles.unpack(t, n_in, out, b);
    for (std::size_t k = 0; k < static_cast<std::size_t>(n); ++k) {
      const std::size_t s = b * static_cast<std::size_t>(bs) + k;
      StateStatus st = check_result(out + s * width, width, what, cols);
      if (st.ok()) continue;
      fill_nan(out + s * width, width);
      reports.add(thread, s, std::move(st));
    }
  });
  return reports.merged();
}

// The SIMD Newton–Euler kernel.
template <typename S>
BatchReport simd_id(const PreparedModel& model, std::size_t batch, const S* q, const S* v,
                    const S* qdd, S* tau, const BatchOptions& options) {
  const simd::BatchModel<S>& kernels = model.kernels<S>();
  const int nq = kernels.nq(), nv = kernels.nv();
  return simd_unchecked<S>(
      model, batch, {{q, nq}, {v, nv}, {qdd, nv}}, tau, nv, -1, "tau", 0, options,
      [&](simd::BatchWorkspace<S>& ws, const auto& in, simd::SoaView<S> out) {
        simd::batch_rnea(kernels, ws, in[0], in[1], in[2], out);
      },
      [&](simd::BatchWorkspace<S>& ws) {
        simd::rnea(kernels, ws, Eigen::Map<const VecX<S>>(q, nq), Eigen::Map<const VecX<S>>(v, nv),
                   Eigen::Map<const VecX<S>>(qdd, nv), Eigen::Map<VecX<S>>(tau, nv));
      });
}

// The SIMD CRB kernel: 𝔐 row-major (r · nv + c), the layout of the output.
template <typename S>
BatchReport simd_mass(const PreparedModel& model, std::size_t batch, const S* q, S* mass,
                      const BatchOptions& options) {
  const simd::BatchModel<S>& kernels = model.kernels<S>();
  const int nv = kernels.nv();
  return simd_unchecked<S>(
      model, batch, {{q, kernels.nq()}}, mass, nv * nv, simd::crba_staged_rows(kernels), "mass",
      static_cast<std::size_t>(nv), options,
      [&](simd::BatchWorkspace<S>& ws, const auto& in, simd::SoaView<S> out) {
        simd::batch_crba(kernels, ws, in[0], out);
      },
      [&](simd::BatchWorkspace<S>& ws) {
        // 𝔐 is symmetric: row-major is column-major
        simd::crba(kernels, ws, Eigen::Map<const VecX<S>>(q, kernels.nq()),
                   Eigen::Map<MatX<S>>(mass, nv, nv));
      });
}

}  // namespace

template <typename S>
BatchReport batch_forward_dynamics(const PreparedModel& model, FdMethod method, std::size_t batch,
                                   const S* q, const S* v, const S* tau, S* qdd,
                                   const BatchOptions& options, CgResult* cg) {
  const Chain<double>& chain = model.chain();
  check_states<S>(model, batch, {q, chain.nq(), "q"},
                  {{v, chain.nv(), "v"}, {tau, chain.nv(), "tau"}});
  if (batch == 0) return BatchReport(0);
  if (method == FdMethod::kAba && options.impl == Implementation::kSimd) {
    if (cg) std::fill_n(cg, batch, CgResult{});
    if (batch == 1 && one_state_fd(model, q, v, tau, qdd)) return BatchReport(1);
    return simd_fd(model, batch, q, v, tau, qdd, options);
  }
  return reference_fd(model, method, batch, q, v, tau, qdd, options, cg);
}

template <typename S>
BatchReport batch_inverse_dynamics(const PreparedModel& model, IdMethod method, std::size_t batch,
                                   const S* q, const S* v, const S* qdd, S* tau,
                                   const BatchOptions& options) {
  const Chain<S>& chain = *model.chain_in<S>();
  check_states<S>(model, batch, {q, chain.nq(), "q"},
                  {{v, chain.nv(), "v"}, {qdd, chain.nv(), "qdd"}});
  if (batch == 0) return BatchReport(0);
  if (method == IdMethod::kRnea && options.impl == Implementation::kSimd)
    return simd_id(model, batch, q, v, qdd, tau, options);
  const auto nq = static_cast<std::size_t>(chain.nq()), nv = static_cast<std::size_t>(chain.nv());
  ParallelOptions parallel = options.parallel;
  TwoThreadCrb* two_threads = nullptr;
  if (two_thread_id<S>(model, method, batch, options)) {
    two_threads = &two_thread_crb_of_this_thread();
    parallel.threads = 1;  // the one state on both threads
  }
  // Past the crossover every state runs the split schedule's operations (on one
  // thread or two), so the output has the same bits for every thread count.
  const bool split = split_id<S>(model, method);
  struct Scratch {
    Workspace<S> ws;
    std::optional<CrbSplitScratch<S>> split;
  };
  return for_each_state<S, Scratch>(
      batch, parallel,
      [&] {
        Scratch sc{Workspace<S>(chain), std::nullopt};
        if (split && !two_threads) sc.split.emplace(chain);
        return sc;
      },
      [&](Scratch& sc, std::size_t s) {
        const auto Nq = static_cast<Eigen::Index>(nq), Nv = static_cast<Eigen::Index>(nv);
        const ConstMap<S> qs(q + s * nq, Nq), vs(v + s * nv, Nv), qdds(qdd + s * nv, Nv);
        Map<S> out(tau + s * nv, Nv);
        if (two_threads) {
          if constexpr (std::is_same_v<S, double>)
            two_threads->inverse_dynamics(chain, sc.ws, qs, vs, qdds, out);
        } else if (split)
          crb_inverse_dynamics_split(chain, sc.ws, *sc.split, qs, vs, qdds, out);
        else if (method == IdMethod::kCrb)
          crb_inverse_dynamics(chain, sc.ws, qs, vs, qdds, out);
        else
          rnea(chain, sc.ws, qs, vs, qdds, out);
        return check_result(out.data(), nv, "tau");
      },
      tau, nv);
}

namespace {

// An nv × nv matrix of q per state (`name`: mass, minv) by fill(chain, ws, q, M).
template <typename S, typename Fill>
BatchReport matrix_per_state(const PreparedModel& model, std::size_t batch, const S* q, S* out,
                             const BatchOptions& options, const char* name, Fill fill) {
  const Chain<S>& chain = *model.chain_in<S>();
  check_states<S>(model, batch, {q, chain.nq(), "q"}, {});
  const auto nq = static_cast<std::size_t>(chain.nq()), nv = static_cast<std::size_t>(chain.nv());
  return for_each_state<S, Workspace<S>>(
      batch, options.parallel, [&] { return Workspace<S>(chain); },
      [&](Workspace<S>& ws, std::size_t s) {
        // row-major (B, nv, nv): the symmetric matrix is its own transpose
        Eigen::Map<MatX<S>> M(out + s * nv * nv, static_cast<Eigen::Index>(nv),
                              static_cast<Eigen::Index>(nv));
        StateStatus st = fill(chain, ws, ConstMap<S>(q + s * nq, static_cast<Eigen::Index>(nq)), M);
        if (st.ok()) st = check_result(M.data(), nv * nv, name, nv);
        return st;
      },
      out, nv * nv);
}

}  // namespace

template <typename S>
BatchReport batch_mass_matrix(const PreparedModel& model, MassMatrixMethod method,
                              std::size_t batch, const S* q, S* mass, const BatchOptions& options) {
  if (method == MassMatrixMethod::kCrb && options.impl == Implementation::kSimd) {
    check_states<S>(model, batch, {q, model.chain().nq(), "q"}, {});
    if (batch == 0) return BatchReport(0);
    return simd_mass(model, batch, q, mass, options);
  }
  return matrix_per_state<S>(
      model, batch, q, mass, options, "mass",
      [method](const Chain<S>& chain, Workspace<S>& ws, const VecIn<S>& qs, MatOut<S> M) {
        compute_mass_matrix(method, chain, ws, qs, M);
        return StateStatus{};
      });
}

template <typename S>
BatchReport batch_mass_matrix_inverse(const PreparedModel& model, std::size_t batch, const S* q,
                                      S* minv, const BatchOptions& options) {
  return matrix_per_state<S>(
      model, batch, q, minv, options, "minv",
      [](const Chain<S>& chain, Workspace<S>& ws, const VecIn<S>& qs, MatOut<S> M) {
        // 𝔐⁻¹ is as accurate as the joint inertias D(k) it is built from:
        // the same check as fd's (core/fd_status.hpp), then Lemma 6.
        FdStatus joints = check_joint_inertias(chain, ws, qs);
        if (!joints.ok()) return StateStatus(std::move(joints));
        mass_matrix_inverse(chain, ws, qs, M);
        return StateStatus{};
      });
}

template <typename S>
void forward_dynamics(const PreparedModel& model, const S* q, const S* v, const S* tau, S* qdd) {
  batch_forward_dynamics<S>(model, FdMethod::kAba, 1, q, v, tau, qdd).throw_if_failed();
}

#define SOADYN_INSTANTIATE(S)                                                                     \
  template BatchReport batch_forward_dynamics(const PreparedModel&, FdMethod, std::size_t,        \
                                              const S*, const S*, const S*, S*,                   \
                                              const BatchOptions&, CgResult*);                    \
  template BatchReport batch_inverse_dynamics(const PreparedModel&, IdMethod, std::size_t,        \
                                              const S*, const S*, const S*, S*,                   \
                                              const BatchOptions&);                               \
  template BatchReport batch_mass_matrix(const PreparedModel&, MassMatrixMethod, std::size_t,     \
                                         const S*, S*, const BatchOptions&);                      \
  template BatchReport batch_mass_matrix_inverse(const PreparedModel&, std::size_t, const S*, S*, \
                                                 const BatchOptions&);                            \
  template void forward_dynamics(const PreparedModel&, const S*, const S*, const S*, S*);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
