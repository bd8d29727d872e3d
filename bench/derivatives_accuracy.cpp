// derivatives_accuracy: the error of the analytical dynamics derivatives
// against long double, and their time per state (docs/accuracy.md,
// "Derivatives"). A plain program writing derivatives.csv, which
// bench/plot_derivatives_accuracy.py draws. One row per model × precision:
//
//   model, nv, precision, states, refused,
//   err_dqdd_dq, err_dqdd_dv, err_dqdd_dtau, err_dtau_dq, err_dtau_dv,
//   seconds_per_state
//
// err_X = the largest over the states of |X − X_ld|_max / |X_ld|_max (the
// matrix max-norm, relative), X_ld the same algorithm in long double (x87,
// ε = 1.1e-19) — the error is that of the precision, not of the method;
// refused counts the states the joint-inertia check refuses in that precision
// (kTinyJointInertia: where the derivatives break), left out of the errors.
// seconds_per_state is batch_fd_derivatives (parallel/batch_derivatives.hpp)
// on one thread over the same states, the median of repeated sweeps — only
// meaningful on an idle machine; --errors-only skips it (NaN).
//
// Models: the bundled arms (models/), and random revolute chains of 8 … 256
// links (core/random_chain.hpp, seed 7).
// Usage: derivatives_accuracy [--out DIR] [--errors-only] [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <limits>
#include <string>
#include <vector>

#include "core/derivatives_workspace.hpp"
#include "core/forward_dynamics_derivatives.hpp"
#include "core/inverse_dynamics_derivatives.hpp"
#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "parallel/batch_derivatives.hpp"

namespace soadyn {
namespace {

using LD = long double;

struct Model {
  std::string name;
  Chain<double> chain;
};

// |x − truth|_max / |truth|_max, in double.
template <typename S>
double relative_error(const MatX<S>& x, const MatX<LD>& truth) {
  const LD scale = truth.cwiseAbs().maxCoeff();
  const LD err = (x.template cast<LD>() - truth).cwiseAbs().maxCoeff();
  return static_cast<double>(scale > 0 ? err / scale : err);
}

struct Errors {
  int refused = 0;
  double fd_dq = 0, fd_dv = 0, fd_dtau = 0, id_dq = 0, id_dv = 0;
};

// The errors of precision S on `states` against long double.
template <typename S>
Errors errors(const Chain<double>& model, const std::vector<RandomState>& states) {
  const Chain<S> m = model.cast<S>();
  const Chain<LD> m_ld = model.cast<LD>();
  DerivativesWorkspace<S> ws(m);
  DerivativesWorkspace<LD> ws_ld(m_ld);
  FdDerivatives<S> fd(m);
  FdDerivatives<LD> fd_ld(m_ld);
  IdDerivatives<S> id(m);
  IdDerivatives<LD> id_ld(m_ld);
  Errors e;
  for (const RandomState& s : states) {
    const VecX<LD> q = s.q.cast<LD>(), v = s.v.cast<LD>(), u = s.u.cast<LD>();
    if (!forward_dynamics_derivatives_checked<LD>(m_ld, ws_ld, q, v, u, fd_ld).ok()) continue;
    if (!forward_dynamics_derivatives_checked<S>(m, ws, s.q.cast<S>(), s.v.cast<S>(), s.u.cast<S>(),
                                                 fd)
             .ok()) {
      ++e.refused;
      continue;
    }
    e.fd_dq = std::max(e.fd_dq, relative_error(fd.dqdd_dq, fd_ld.dqdd_dq));
    e.fd_dv = std::max(e.fd_dv, relative_error(fd.dqdd_dv, fd_ld.dqdd_dv));
    e.fd_dtau = std::max(e.fd_dtau, relative_error(fd.dqdd_dtau, fd_ld.dqdd_dtau));
    // ∇ID at the true β̇, so that both precisions differentiate the same point.
    inverse_dynamics_derivatives<LD>(m_ld, ws_ld, q, v, fd_ld.qdd, id_ld);
    inverse_dynamics_derivatives<S>(m, ws, s.q.cast<S>(), s.v.cast<S>(), fd_ld.qdd.cast<S>(), id);
    e.id_dq = std::max(e.id_dq, relative_error(id.dtau_dq, id_ld.dtau_dq));
    e.id_dv = std::max(e.id_dv, relative_error(id.dtau_dv, id_ld.dtau_dv));
  }
  return e;
}

// Median seconds per state of batch_fd_derivatives<S> on one thread, on a
// PreparedModel as Python and the CLI call it.
template <typename S>
double seconds_per_state(const Chain<double>& model, const std::vector<RandomState>& states) {
  const PreparedModel prepared(model);
  const Chain<S>& m = *prepared.chain_in<S>();
  const auto B = static_cast<int>(states.size());
  const auto nv = static_cast<std::size_t>(m.nv());
  std::vector<S> q, v, u;
  for (const RandomState& s : states)
    for (Eigen::Index k = 0; k < s.q.size(); ++k) q.push_back(S(s.q[k]));
  for (const RandomState& s : states)
    for (Eigen::Index k = 0; k < s.v.size(); ++k) {
      v.push_back(S(s.v[k]));
      u.push_back(S(s.u[k]));
    }
  std::vector<S> qdd(states.size() * nv), a(states.size() * nv * nv), b(a.size()), c(a.size());
  const FdDerivativeOutputs<S> out{qdd.data(), a.data(), b.data(), c.data()};
  std::vector<double> times;
  const auto start = std::chrono::steady_clock::now();
  do {
    const auto t0 = std::chrono::steady_clock::now();
    batch_fd_derivatives<S>(prepared, B, q.data(), v.data(), u.data(), out, ParallelOptions{});
    times.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count() /
                    B);
  } while (std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() < 0.5 ||
           times.size() < 5);
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

int run(int argc, char** argv) {
  std::string out_dir = "accuracy";
  bool errors_only = false, quick = false;
  for (int i = 1; i < argc; ++i) {
    if (!std::strcmp(argv[i], "--out") && i + 1 < argc)
      out_dir = argv[++i];
    else if (!std::strcmp(argv[i], "--errors-only"))
      errors_only = true;
    else if (!std::strcmp(argv[i], "--quick"))
      quick = true;
    else {
      std::fprintf(stderr, "usage: derivatives_accuracy [--out DIR] [--errors-only] [--quick]\n");
      return 2;
    }
  }
  std::vector<Model> models;
  for (const char* file : {"panda.urdf", "ur5.urdf", "humanoid_arm.json", "spherical_chain.json"})
    models.push_back({std::filesystem::path(file).stem().string(),
                      load_model(std::string(SOADYN_MODELS_DIR) + "/" + file)});
  for (const int n : quick ? std::vector<int>{8, 32} : std::vector<int>{8, 16, 32, 64, 128, 256}) {
    RandomChainOptions o;
    o.n_links = n;
    o.seed = 7;
    models.push_back({"chain" + std::to_string(n), random_chain(o)});
  }
  std::filesystem::create_directories(out_dir);
  const std::string path = out_dir + "/derivatives.csv";
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) {
    std::fprintf(stderr, "derivatives_accuracy: cannot write %s\n", path.c_str());
    return 1;
  }
  std::fprintf(f,
               "model,nv,precision,states,refused,err_dqdd_dq,err_dqdd_dv,err_dqdd_dtau,"
               "err_dtau_dq,err_dtau_dv,seconds_per_state\n");
  for (const Model& model : models) {
    const int n_states = quick ? 3 : (model.chain.nv() >= 128 ? 10 : 50);
    std::vector<RandomState> states;
    for (int s = 0; s < n_states; ++s)
      states.push_back(random_state(model.chain, 1000 + static_cast<std::uint64_t>(s)));
    for (const bool f32 : {false, true}) {
      const Errors e =
          f32 ? errors<float>(model.chain, states) : errors<double>(model.chain, states);
      const bool all_refused = e.refused == n_states;
      const double t = errors_only || all_refused
                           ? std::numeric_limits<double>::quiet_NaN()
                           : (f32 ? seconds_per_state<float>(model.chain, states)
                                  : seconds_per_state<double>(model.chain, states));
      auto err = [&](double x) {
        return all_refused ? std::numeric_limits<double>::quiet_NaN() : x;
      };
      std::fprintf(f, "%s,%d,%s,%d,%d,%.3e,%.3e,%.3e,%.3e,%.3e,%.4e\n", model.name.c_str(),
                   model.chain.nv(), f32 ? "f32" : "f64", n_states, e.refused, err(e.fd_dq),
                   err(e.fd_dv), err(e.fd_dtau), err(e.id_dq), err(e.id_dv), t);
      std::fflush(f);
    }
    std::printf("%s (nv = %d) done\n", model.name.c_str(), model.chain.nv());
  }
  std::fclose(f);
  return 0;
}

}  // namespace
}  // namespace soadyn

int main(int argc, char** argv) {
  return soadyn::run(argc, argv);
}
