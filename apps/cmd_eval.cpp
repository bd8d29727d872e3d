// soadyn fd | id | mass | minv: evaluate the dynamics row by row on CSV from stdin.
#include <cmath>
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "core/crb_inverse_dynamics.hpp"
#include "core/error.hpp"
#include "core/forward_dynamics.hpp"
#include "core/mass_matrix.hpp"
#include "core/method_choice.hpp"
#include "core/minv.hpp"
#include "core/rnea.hpp"
#include "io/csv.hpp"

namespace soadyn::cli {

namespace {

// A block of columns prefix0 … prefix{count−1}.
struct ColumnGroup {
  std::string prefix;
  int count;
};

// Maps each expected column to its index in the table; an error names every
// missing or unexpected column.
std::vector<std::vector<int>> locate_columns(const CsvTable& t, const std::vector<ColumnGroup>& groups) {
  std::vector<std::vector<int>> idx;
  std::vector<bool> used(t.header.size(), false);
  std::string missing;
  for (const ColumnGroup& g : groups) {
    idx.emplace_back();
    for (int k = 0; k < g.count; ++k) {
      const std::string name = g.prefix + std::to_string(k);
      const int c = t.column(name);
      if (c < 0) missing += (missing.empty() ? "" : ",") + name;
      else used[static_cast<size_t>(c)] = true;
      idx.back().push_back(c);
    }
  }
  std::string unexpected;
  for (size_t c = 0; c < used.size(); ++c)
    if (!used[c]) unexpected += (unexpected.empty() ? "" : ",") + t.header[c];
  if (!missing.empty() || !unexpected.empty()) {
    std::string expected;
    for (const ColumnGroup& g : groups)
      expected += (expected.empty() ? "" : ",") + g.prefix + "0.." + g.prefix + std::to_string(g.count - 1);
    throw InputError("stdin:1: header has " + std::to_string(t.header.size()) + " columns, expected " +
                     expected + (missing.empty() ? "" : "; missing " + missing) +
                     (unexpected.empty() ? "" : "; unexpected " + unexpected));
  }
  return idx;
}

template <typename S>
VecX<S> gather(const std::vector<double>& row, const std::vector<int>& cols) {
  VecX<S> x(static_cast<Eigen::Index>(cols.size()));
  for (size_t k = 0; k < cols.size(); ++k) x[static_cast<Eigen::Index>(k)] = S(row[static_cast<size_t>(cols[k])]);
  return x;
}

void append_number(std::string& out, double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  out += buf;
}

template <typename Derived>
void append_row(std::string& out, const Eigen::DenseBase<Derived>& values) {
  for (Eigen::Index k = 0; k < values.size(); ++k) {
    if (k) out += ',';
    append_number(out, static_cast<double>(values(k)));
  }
  out += '\n';
}

std::string header_row(const std::string& prefix, int count) {
  std::string h;
  for (int k = 0; k < count; ++k) h += (k ? "," : "") + prefix + std::to_string(k);
  return h + "\n";
}

// The quaternions of spherical and free joints in q must have unit norm to
// within kQuaternionTolerance: rejected, not normalised, as the rollout does
// (docs/robustness.md), so that a typo in a state is an error and not a
// silently different rotation.
constexpr double kQuaternionTolerance = 1e-6;

template <typename S>
void check_unit_quaternions(const Chain<S>& model, const VecX<S>& q) {
  for (const Link<S>& l : model.links()) {
    if (l.joint.type != JointType::kSpherical && l.joint.type != JointType::kFree) continue;
    const int first = l.joint.iq + (l.joint.type == JointType::kFree ? 3 : 0);
    const double norm = static_cast<double>(q.segment(first, 4).norm());
    if (!(std::abs(norm - 1.0) <= kQuaternionTolerance)) {
      char text[64];
      std::snprintf(text, sizeof text, "%.9g", norm);
      throw InputError("columns q" + std::to_string(first) + "..q" + std::to_string(first + 3) +
                       ": the quaternion (w, x, y, z) of joint '" + l.joint_name + "' has norm " + text +
                       "; unit quaternions are required (|norm - 1| <= 1e-6)");
    }
  }
}

// Runs `eval(row index, inputs…, output)` for every row and prints the result
// only once every row has succeeded, so a failure never leaves partial output.
// Errors from a row name its line on stdin. inputs[0] is q.
template <typename S, typename Eval>
int evaluate_rows(const Chain<S>& model, const CsvTable& t, const std::vector<std::vector<int>>& cols,
                  const std::string& header, Eval eval) {
  std::string out = header;
  for (size_t r = 0; r < t.rows.size(); ++r) {
    std::vector<VecX<S>> in;
    for (const std::vector<int>& c : cols) in.push_back(gather<S>(t.rows[r], c));
    try {
      check_unit_quaternions(model, in[0]);
      append_row(out, eval(in));
    } catch (const std::exception& e) {
      throw InputError("stdin:" + std::to_string(t.line[r]) + ": " + e.what());
    }
  }
  std::fwrite(out.data(), 1, out.size(), stdout);
  return 0;
}

// What `fd` does with the CG diagnostics: --verbose prints each row's on
// stderr; without it, one warning says how many rows missed the tolerance.
struct FdReporting {
  FdOptions options;
  bool verbose = false;
};

template <typename S>
int run_fd(const Chain<double>& model_f64, FdMethod method, const FdReporting& reporting, const CsvTable& t) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  const auto cols = locate_columns(t, {{"q", model.nq()}, {"v", model.nv()}, {"tau", model.nv()}});
  VecX<S> qdd(model.nv());
  std::string diagnostics;
  int missed = 0;
  size_t row = 0;
  const int status = evaluate_rows<S>(model, t, cols, header_row("qdd", model.nv()), [&](const std::vector<VecX<S>>& in) {
    // A failed row (core/fd_status.hpp) throws; evaluate_rows names its line.
    const FdStatus st = forward_dynamics_checked<S>(method, model, ws, in[0], in[1], in[2], qdd, reporting.options);
    if (!st.ok())
      throw NumericalError(std::string(fd_method_name(method)) + " failed (" + std::string(fd_failure_name(st.kind)) +
                           "): " + st.detail);
    const CgResult& r = st.cg;
    if (is_iterative(method)) {
      missed += r.converged ? 0 : 1;
      char line[160];
      std::snprintf(line, sizeof line, "stdin:%d: %s iterations %d residual %.3g%s\n", t.line[row],
                    std::string(fd_method_name(method)).c_str(), r.iterations, r.residual,
                    r.converged ? "" : " (not converged)");
      diagnostics += line;
    }
    ++row;
    return qdd;
  });
  if (reporting.verbose) std::fputs(diagnostics.c_str(), stderr);
  else if (missed > 0)
    std::fprintf(stderr, "soadyn: warning: %s missed its tolerance on %d of %zu rows (see --verbose)\n",
                 std::string(fd_method_name(method)).c_str(), missed, t.rows.size());
  return status;
}

template <typename S>
int run_id(const Chain<double>& model_f64, bool crb) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  const CsvTable t = read_csv(std::cin, "stdin");
  const auto cols = locate_columns(t, {{"q", model.nq()}, {"v", model.nv()}, {"qdd", model.nv()}});
  VecX<S> tau(model.nv());
  return evaluate_rows<S>(model, t, cols, header_row("tau", model.nv()), [&](const std::vector<VecX<S>>& in) {
    if (crb) crb_inverse_dynamics(model, ws, in[0], in[1], in[2], tau);
    else rnea(model, ws, in[0], in[1], in[2], tau);
    return tau;
  });
}

// An nv × nv matrix of q per row (mass, minv), printed row-major as m<i>_<j>.
template <typename S, typename Fill>
int run_matrix(const Chain<double>& model_f64, Fill fill) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  const CsvTable t = read_csv(std::cin, "stdin");
  const auto cols = locate_columns(t, {{"q", model.nq()}});
  const int n = model.nv();
  std::string header;
  for (int i = 0; i < n; ++i)
    for (int j = 0; j < n; ++j) header += (header.empty() ? "m" : ",m") + std::to_string(i) + "_" + std::to_string(j);
  MatX<S> M(n, n);
  using RowMajor = Eigen::Matrix<S, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
  return evaluate_rows<S>(model, t, cols, header + "\n", [&](const std::vector<VecX<S>>& in) {
    fill(model, ws, in[0], M);
    return Eigen::Map<const VecX<S>>(RowMajor(M).data(), n * n).eval();
  });
}

template <typename S>
int run_mass(const Chain<double>& model_f64, MassMatrixMethod method) {
  return run_matrix<S>(model_f64, [method](const Chain<S>& model, Workspace<S>& ws, const VecX<S>& q, MatX<S>& M) {
    compute_mass_matrix(method, model, ws, q, M);
  });
}

template <typename S>
int run_minv(const Chain<double>& model_f64) {
  return run_matrix<S>(model_f64, [](const Chain<S>& model, Workspace<S>& ws, const VecX<S>& q, MatX<S>& M) {
    mass_matrix_inverse(model, ws, q, M);
  });
}

}  // namespace

// --method auto / --precision auto: choose_method (core/method_choice.hpp)
// on the conditioning estimate of the rows' configurations; --tol is then the
// target relative error of qdd (default 1e-6), --explain prints the choice.
int cmd_fd(const Args& args) {
  const bool auto_method = args.get("method", "aba") == "auto";
  const bool auto_precision = args.get("precision", "f64") == "auto";
  FdReporting reporting;
  reporting.options.cg_tolerance = args.real("tol", 0.0);
  if (reporting.options.cg_tolerance < 0) throw UsageError("--tol must be non-negative (0 selects the default)");
  reporting.options.cg_max_iterations = static_cast<int>(args.integer("max-iter", 0, 0));
  reporting.verbose = args.has("verbose");
  const Chain<double> model = load_model_option(args);
  const CsvTable t = read_csv(std::cin, "stdin");
  FdMethod method = auto_method ? FdMethod::kAba : parse_fd_method(args.get("method", "aba"));
  bool f32 = !auto_precision && use_float(args);
  if (auto_method || auto_precision) {
    const double tol = reporting.options.cg_tolerance > 0 ? reporting.options.cg_tolerance : 1e-6;
    const auto cols = locate_columns(t, {{"q", model.nq()}, {"v", model.nv()}, {"tau", model.nv()}});
    std::vector<VecX<double>> qs;
    for (const std::vector<double>& row : t.rows) qs.push_back(gather<double>(row, cols[0]));
    const MethodChoice choice = choose_method(model, joint_inertia_ratio(model, qs), tol, auto_precision || f32);
    if (auto_method) method = choice.method;
    if (auto_precision) f32 = choice.precision == ChoicePrecision::kF32;
    if (auto_method) reporting.options.cg_tolerance = 0;  // tol was the accuracy target
    if (args.has("explain")) std::fprintf(stderr, "soadyn: %s\n", choice.explanation.c_str());
    else if (!choice.meets_tolerance)
      std::fprintf(stderr, "soadyn: warning: no measured method meets --tol %.3g on this model (see --explain)\n", tol);
  } else if (args.has("explain")) {
    std::fprintf(stderr, "soadyn: %s in %s as requested (--method auto chooses)\n",
                 std::string(fd_method_name(method)).c_str(), f32 ? "f32" : "f64");
  }
  return f32 ? run_fd<float>(model, method, reporting, t) : run_fd<double>(model, method, reporting, t);
}

int cmd_id(const Args& args) {
  const std::string method = args.get("method", "rnea");
  if (method != "rnea" && method != "crb")
    throw UsageError("unknown inverse dynamics method '" + method + "' (expected rnea|crb)");
  const Chain<double> model = load_model_option(args);
  const bool crb = method == "crb";
  return use_float(args) ? run_id<float>(model, crb) : run_id<double>(model, crb);
}

int cmd_mass(const Args& args) {
  MassMatrixMethod method;
  try {
    method = parse_mass_matrix_method(args.get("method", "crb"));
  } catch (const InputError& e) {
    throw UsageError(e.what());
  }
  const Chain<double> model = load_model_option(args);
  return use_float(args) ? run_mass<float>(model, method) : run_mass<double>(model, method);
}

int cmd_minv(const Args& args) {
  const Chain<double> model = load_model_option(args);
  return use_float(args) ? run_minv<float>(model) : run_minv<double>(model);
}

}  // namespace soadyn::cli
