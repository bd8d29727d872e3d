// soadyn fd: forward dynamics of every CSV row on stdin (q, v, tau → qdd) by
// any method of core/forward_dynamics.hpp; --method aba runs the batched SIMD
// kernels by default, rows in blocks over --threads.
#include <cstdint>
#include <cstdio>
#include <iostream>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <type_traits>
#include <vector>

#include "apps/cli.hpp"
#include "apps/memory.hpp"
#include "apps/row_stream.hpp"
#include "core/error.hpp"
#include "core/forward_dynamics.hpp"
#include "core/method_choice.hpp"
#include "io/csv.hpp"
#include "parallel/batch_derivatives.hpp"
#include "parallel/batch_eval.hpp"

namespace soadyn::cli {

namespace {

// What `fd` does with the CG diagnostics: --verbose prints each row's on stderr.
struct FdReporting {
  FdOptions options;
  bool verbose = false;
};

// fd through the batch entry point (parallel/batch_eval.hpp): the SIMD
// kernels for aba unless --impl reference, their flagged rows and every other
// method on forward_dynamics_checked; cg and pcg on two threads past the
// crossover take the two-thread CRB products there. The memory of the
// per-thread workspaces is checked first (apps/memory.hpp).
template <typename S>
int run_fd(const Chain<double>& model_f64, FdMethod method, bool simd, const FdReporting& reporting,
           const std::vector<std::vector<int>>& cols, const BlockSource& source,
           const ParallelOptions& options, FailureRule rule) {
  const PreparedModel prepared(model_f64);
  const Chain<S>& model = *prepared.chain_in<S>();
  const std::uint64_t workspaces = static_cast<std::uint64_t>(options.threads);
  check_memory(dense_bytes(model.nv(), workspaces * kWorkspaceDenseMatrices, sizeof(S)),
               "fd: --method " + std::string(fd_method_name(method)) + " on this " +
                   std::to_string(model.nv()) + "-coordinate model",
               std::to_string(workspaces * kWorkspaceDenseMatrices) + " dense " +
                   std::to_string(model.nv()) + " x " + std::to_string(model.nv()) +
                   " matrices of " + (sizeof(S) == 4 ? "float" : "double") + ", " +
                   std::to_string(kWorkspaceDenseMatrices) + " a thread");
  BatchOptions batch(options);
  batch.impl = simd ? Implementation::kSimd : Implementation::kReference;
  batch.fd = reporting.options;
  std::vector<CgResult> cg;
  return evaluate_rows(
      model, source, cols, OutputColumns{"qdd", model.nv()}, rule,
      [&](const InputBlock<S>& in, S* qdd) {
        cg.assign(in.rows, CgResult{});
        BatchReport report =
            batch_forward_dynamics<S>(prepared, method, in.rows, in.group(0), in.group(1),
                                      in.group(2), qdd, batch, cg.data());
        // --verbose: each row's iterations and residual, whether or not it succeeded.
        if (is_iterative(method) && reporting.verbose)
          for (std::size_t r = 0; r < in.rows; ++r)
            std::fprintf(stderr, "stdin:%llu: %s iterations %d residual %.3g%s\n",
                         static_cast<unsigned long long>(in.line[r]),
                         std::string(fd_method_name(method)).c_str(), cg[r].iterations,
                         cg[r].residual, cg[r].converged ? "" : " (not converged)");
        return report;
      });
}

// --derivatives (issue 16): after q̈ the three nv × nv matrices of
// parallel/batch_derivatives.hpp, each row-major, as columns
//   qdd<j>, dqdd_dq<i>_<j>, dqdd_dv<i>_<j>, dqdd_dtau<i>_<j>
// (row i = q̈_i, column j = the tangent coordinate, v_j or tau_j;
// docs/derivatives.md). The AB algorithm with the analytical derivatives of
// core/forward_dynamics_derivatives.hpp; rows that fail (a tiny D(k), a
// non-finite result) are named and nothing is printed, exit 3.
template <typename S>
int run_fd_derivatives(const Chain<double>& model_f64, const CsvTable& t,
                       const ParallelOptions& options) {
  const PreparedModel prepared(model_f64);
  const Chain<S>& model = *prepared.chain_in<S>();
  const int nv = model.nv();
  const auto cols = locate_columns(t, {{"q", model.nq()}, {"v", nv}, {"tau", nv}});
  const auto in = gather_rows(model, t, cols);
  const std::uint64_t matrices = 3 * in.size() + 4 * static_cast<std::uint64_t>(options.threads);
  check_memory(dense_bytes(nv, matrices, sizeof(S)),
               "fd --derivatives: " + std::to_string(in.size()) + " rows of this " +
                   std::to_string(nv) + "-coordinate model",
               std::to_string(matrices) + " dense " + std::to_string(nv) + " x " +
                   std::to_string(nv) + " matrices of " + (sizeof(S) == 4 ? "float" : "double") +
                   ": three a row, four a thread");
  const std::size_t n2 = static_cast<std::size_t>(nv) * static_cast<std::size_t>(nv);
  std::vector<S> qdd(in.size() * static_cast<std::size_t>(nv)), dq(in.size() * n2),
      dv(in.size() * n2), dtau(in.size() * n2);
  const BatchReport report = batch_fd_derivatives<S>(
      prepared, static_cast<int>(in.size()), batch_of(in, 0).data(), batch_of(in, 1).data(),
      batch_of(in, 2).data(), FdDerivativeOutputs<S>{qdd.data(), dq.data(), dv.data(), dtau.data()},
      options);
  // Every output of a state the report does not name is finite (the core checks them).
  if (!report.ok()) throw StatesFailed(failed_rows_message(report, t));
  const OutputColumns groups[] = {
      {"qdd", nv}, {"dqdd_dq", nv, true}, {"dqdd_dv", nv, true}, {"dqdd_dtau", nv, true}};
  std::string text;
  for (const OutputColumns& g : groups) {
    text += text.empty() ? "" : ",";
    text += g.header();
    text.pop_back();  // the newline
  }
  text += '\n';
  std::fwrite(text.data(), 1, text.size(), stdout);
  for (std::size_t r = 0; r < in.size(); ++r) {  // the text of one row in memory at a time
    text.clear();
    append_row(text, Eigen::Map<const VecX<S>>(qdd.data() + r * static_cast<std::size_t>(nv), nv));
    for (const std::vector<S>* m : {&dq, &dv, &dtau}) {
      text.back() = ',';
      append_row(text,
                 Eigen::Map<const VecX<S>>(m->data() + r * n2, static_cast<Eigen::Index>(n2)));
    }
    std::fwrite(text.data(), 1, text.size(), stdout);
  }
  return 0;
}

// fd's options (soadyn fd --help).
struct FdCommandOptions {
  ModelOptions model;
  std::string method = "aba";
  std::string precision = "f64";
  std::string impl;  // empty: simd for aba, else reference
  ThreadOptions threads;
  double tol = 0;    // 0: the method's own; for auto, 1e-6
  int max_iter = 0;  // 0: nv
  bool verbose = false;
  bool explain = false;
  bool all_or_nothing = false;
  bool derivatives = false;
};

// fd --derivatives: only the AB algorithm's reference derivatives, f64 or f32.
int run_fd_derivatives_command(const FdCommandOptions& o, const Chain<double>& model) {
  if (o.method != "aba")
    throw UsageError("--derivatives runs only --method aba (got --method " + o.method + ")");
  if (o.precision == "auto") throw UsageError("--derivatives needs --precision f64 or f32");
  if (!o.impl.empty() && o.impl != "reference")
    throw UsageError("--derivatives runs only --impl reference (the analytical derivatives)");
  if (o.verbose || o.explain || o.tol != 0 || o.max_iter != 0)
    throw UsageError("--derivatives takes no cg options (--tol, --max-iter, --verbose, --explain)");
  const CsvTable t = read_csv(std::cin, "stdin");
  const ParallelOptions par = parallel_options(o.threads);
  return use_float(o.precision) ? run_fd_derivatives<float>(model, t, par)
                                : run_fd_derivatives<double>(model, t, par);
}

// --method auto / --precision auto: choose_method (core/method_choice.hpp)
// on the conditioning estimate of the rows' configurations — of every row, so
// the rows are all read before the first is evaluated; --tol is then the
// target relative error of qdd (default 1e-6), --explain prints the choice.
// Otherwise the rows stream (apps/row_stream.hpp).
int run_fd_command(const FdCommandOptions& o) {
  const bool auto_method = o.method == "auto";
  const bool auto_precision = o.precision == "auto";
  FdReporting reporting;
  reporting.options.cg_tolerance = o.tol;
  if (reporting.options.cg_tolerance < 0)
    throw UsageError("--tol must be non-negative (0 selects the default)");
  reporting.options.cg_max_iterations = o.max_iter;
  reporting.verbose = o.verbose;
  const Chain<double> model = load_model_option(o.model);
  if (o.derivatives) return run_fd_derivatives_command(o, model);
  CsvReader reader(0, "stdin",
                   csv_limits_for(static_cast<std::size_t>(model.nq() + 2 * model.nv())));
  const auto cols = locate_columns(reader.header(), reader.header_line(),
                                   {{"q", model.nq()}, {"v", model.nv()}, {"tau", model.nv()}});
  FdMethod method = auto_method ? FdMethod::kAba : parse_fd_method(o.method);
  bool f32 = !auto_precision && use_float(o.precision);
  const std::size_t block_rows =
      stream_block_rows(reader.header().size(), static_cast<std::size_t>(model.nv()), f32 ? 4 : 8);
  BlockSource source = blocks_of(reader, block_rows);
  CsvBlock all;
  if (auto_method || auto_precision) {
    const double tol = reporting.options.cg_tolerance > 0 ? reporting.options.cg_tolerance : 1e-6;
    all = read_all_rows(reader);
    source = once(all);
    std::vector<VecX<double>> qs;
    for (std::size_t r = 0; r < all.rows(); ++r) {
      VecX<double>& q = qs.emplace_back(model.nq());
      for (int k = 0; k < model.nq(); ++k)
        q[k] = all.row(r)[static_cast<std::size_t>(cols[0][static_cast<std::size_t>(k)])];
    }
    const MethodChoice choice =
        choose_method(model, joint_inertia_ratio(model, qs), tol, auto_precision || f32);
    if (auto_method) method = choice.method;
    if (auto_precision) f32 = choice.precision == ChoicePrecision::kF32;
    if (auto_method) reporting.options.cg_tolerance = 0;  // tol was the accuracy target
    if (o.explain)
      std::fprintf(stderr, "soadyn: %s\n", choice.explanation.c_str());
    else if (!choice.meets_tolerance)
      std::fprintf(
          stderr,
          "soadyn: warning: no measured method meets --tol %.3g on this model (see --explain)\n",
          tol);
  } else if (o.explain) {
    std::fprintf(stderr, "soadyn: %s in %s as requested (--method auto chooses)\n",
                 std::string(fd_method_name(method)).c_str(), f32 ? "f32" : "f64");
  }
  // The batched SIMD kernels are the AB algorithm: the default for aba.
  const bool simd = use_simd_impl(o.impl, true, method == FdMethod::kAba, "runs only --method aba");
  const ParallelOptions par = parallel_options(o.threads);
  const FailureRule rule = failure_rule(o.all_or_nothing);
  return f32 ? run_fd<float>(model, method, simd, reporting, cols, source, par, rule)
             : run_fd<double>(model, method, simd, reporting, cols, source, par, rule);
}

}  // namespace

void add_fd_command(CLI::App& app, Action& action) {
  auto o = std::make_shared<FdCommandOptions>();
  CLI::App* cmd =
      app.add_subcommand("fd", "Forward dynamics: CSV q*,v*,tau* on stdin -> qdd* on stdout");
  add_model_options(*cmd, o->model);
  std::vector<std::string> methods = names_of(all_fd_methods(), fd_method_name);
  methods.emplace_back("auto");
  add_choice_option(
      *cmd, "--method", o->method, methods, "forward dynamics method",
      "Forward dynamics method (auto picks one from the rows' conditioning and --tol)");
  add_precision_option(*cmd, o->precision, true);
  add_impl_option(*cmd, o->impl, "simd for --method aba, else reference");
  add_thread_options(*cmd, o->threads);
  add_real_option(*cmd, "--tol", o->tol,
                  "cg, pcg: relative residual |tau - C - M qdd| / |tau - C| to reach, else the "
                  "row fails (cg_not_converged, exit 3); auto: target relative error of qdd")
      ->default_str("cg, pcg: 1e4 eps = 2.2e-12 (f64), 1.2e-3 (f32); auto: 1e-6");
  add_integer_option(*cmd, "--max-iter", o->max_iter, 0, std::numeric_limits<int>::max(),
                     "cg, pcg: most iterations per row; 0 selects the default")
      ->default_str("100 nv");
  add_failure_rule_option(*cmd, o->all_or_nothing);
  cmd->footer(exit_codes_footer(kRowsFailed));
  cmd->add_flag("--verbose", o->verbose,
                "cg, pcg: print each row's iterations and residual on stderr");
  cmd->add_flag("--explain", o->explain, "Print on stderr which method and precision run, and why");
  cmd->add_flag("--derivatives", o->derivatives,
                "Also write dqdd_dq<i>_<j>, dqdd_dv<i>_<j>, dqdd_dtau<i>_<j> (row-major, after "
                "qdd; --method aba, docs/derivatives.md)");
  cmd->callback([o, &action] { action = [o] { return run_fd_command(*o); }; });
}

}  // namespace soadyn::cli
