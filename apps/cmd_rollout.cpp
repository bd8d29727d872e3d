// soadyn rollout: a batch of trajectories from seeded random initial states,
// with a progress bar on a terminal, a summary line, and --out written
// atomically (a temporary file renamed on success; Ctrl-C leaves the old file).
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <csignal>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <random>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "core/error.hpp"
#include "io/csv.hpp"
#include "io/npy.hpp"
#include "parallel/rollout.hpp"

namespace soadyn::cli {

namespace {

std::atomic<bool> g_interrupted{false};
extern "C" void on_sigint(int) { g_interrupted.store(true); }

bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() && s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}

// Trajectory b's initial state depends only on (seed, b): joint positions
// uniform within the model's limits (±π where unbounded, identity
// quaternions), zero velocities.
void initial_states(const Chain<double>& m, long long batch, unsigned long long seed,
                    std::vector<double>& q, std::vector<double>& v) {
  q.resize(static_cast<size_t>(batch * m.nq()));
  v.assign(static_cast<size_t>(batch * m.nv()), 0.0);
  for (long long b = 0; b < batch; ++b) {
    std::mt19937_64 rng(seed * 0x9E3779B97F4A7C15ull + static_cast<unsigned long long>(b));
    double* qb = q.data() + b * m.nq();
    for (const Link<double>& l : m.links()) neutral_configuration(l.joint, qb + l.joint.iq);
    for (const Link<double>& l : m.links()) {
      if (l.joint.type == JointType::kSpherical || l.joint.type == JointType::kFree) continue;
      for (int k = 0; k < l.joint.nq; ++k) {
        const int i = l.joint.iq + k;
        const double lo = std::max(m.q_lower()[i], -M_PI), hi = std::min(m.q_upper()[i], M_PI);
        qb[i] = lo + (hi - lo) * (static_cast<double>(rng() >> 11) * 0x1.0p-53);
      }
    }
  }
}

// Open-loop torques from .npy (B, T, nv) or CSV (columns tau0…, B·T rows,
// trajectory-major).
std::vector<double> read_controls(const std::string& path, long long batch, int steps, int nv) {
  const std::string expected = "(" + std::to_string(batch) + ", " + std::to_string(steps) + ", " + std::to_string(nv) + ")";
  if (ends_with(path, ".npy")) {
    NpyArray a = read_npy(path);
    if (a.shape != std::vector<size_t>{size_t(batch), size_t(steps), size_t(nv)}) {
      std::string got;
      for (size_t d : a.shape) got += (got.empty() ? "" : ", ") + std::to_string(d);
      throw InputError(path + ": controls have shape (" + got + "), expected " + expected + " (batch, steps, nv)");
    }
    return a.data;
  }
  std::ifstream in(path);
  if (!in) throw InputError(path + ": cannot open the file");
  const CsvTable t = read_csv(in, path);
  std::vector<int> cols;
  for (int j = 0; j < nv; ++j) {
    cols.push_back(t.column("tau" + std::to_string(j)));
    if (cols.back() < 0 || t.header.size() != size_t(nv))
      throw InputError(path + ":1: controls need exactly the columns tau0..tau" + std::to_string(nv - 1));
  }
  if (t.rows.size() != size_t(batch) * size_t(steps))
    throw InputError(path + ": " + std::to_string(t.rows.size()) + " control rows, expected batch × steps = " +
                     std::to_string(batch * steps));
  std::vector<double> u;
  for (const auto& row : t.rows)
    for (int c : cols) u.push_back(row[size_t(c)]);
  return u;
}

// q and v of every record: .npy (B, records, nq + nv) or CSV traj,step,q…,v…
void write_states(const std::string& path, bool npy, const RolloutResult& r) {
  const size_t B = size_t(r.batch), R = size_t(r.records), nq = size_t(r.nq), nv = size_t(r.nv);
  if (npy) {
    std::vector<double> x(B * R * (nq + nv));
    for (size_t b = 0; b < B; ++b)
      for (size_t k = 0; k < R; ++k) {
        double* row = &x[(b * R + k) * (nq + nv)];
        std::copy_n(&r.q[(b * R + k) * nq], nq, row);
        std::copy_n(&r.v[(b * R + k) * nv], nv, row + nq);
      }
    write_npy(path, {B, R, nq + nv}, x.data());
    return;
  }
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw InputError(path + ": cannot write the file");
  std::fprintf(f, "traj,step");
  for (size_t j = 0; j < nq; ++j) std::fprintf(f, ",q%zu", j);
  for (size_t j = 0; j < nv; ++j) std::fprintf(f, ",v%zu", j);
  std::fprintf(f, "\n");
  for (size_t b = 0; b < B; ++b)
    for (size_t k = 0; k < R; ++k) {
      std::fprintf(f, "%zu,%d", b, r.recorded_steps[k]);
      for (size_t j = 0; j < nq; ++j) std::fprintf(f, ",%.17g", r.q[(b * R + k) * nq + j]);
      for (size_t j = 0; j < nv; ++j) std::fprintf(f, ",%.17g", r.v[(b * R + k) * nv + j]);
      std::fprintf(f, "\n");
    }
  if (std::fclose(f) != 0) throw InputError(path + ": write failed");
}

class ProgressBar {
 public:
  ProgressBar(int steps, bool enabled) : steps_(steps), enabled_(enabled) {}
  void update(int done) {
    if (!enabled_) return;
    const int percent = static_cast<int>(100LL * done / steps_);
    if (percent == last_ && done != steps_) return;
    last_ = percent;
    const int width = 40, fill = width * percent / 100;
    std::fprintf(stderr, "\r[%s%s] %3d%% (%d/%d steps)", std::string(size_t(fill), '#').c_str(),
                 std::string(size_t(width - fill), ' ').c_str(), percent, done, steps_);
    if (done == steps_) std::fprintf(stderr, "\n");
    std::fflush(stderr);
  }

 private:
  int steps_;
  bool enabled_;
  int last_ = -1;
};

}  // namespace

int cmd_rollout(const Args& args) {
  const Chain<double> model = load_model_option(args);
  const long long batch = args.integer("batch", 1024, 1);
  const long long steps = args.integer("steps", 1000, 1);
  if (steps > 1'000'000'000) throw UsageError("--steps is absurdly large");
  RolloutOptions o;
  o.dt = args.real("dt", 1e-3);
  if (!(o.dt > 0)) throw UsageError("--dt must be positive");
  o.steps = static_cast<int>(steps);
  o.integrator = parse_integrator(args.get("integrator", "semi-implicit"));
  o.precision = use_float(args) ? Precision::kF32 : Precision::kF64;
  o.parallel.threads = static_cast<int>(args.integer("threads", 1, 1));
  if (args.has("backend")) o.parallel.backend = parse_backend(args.get("backend", ""));
  const std::string impl = args.get("impl", "simd");
  if (impl != "simd" && impl != "reference") throw UsageError("unknown --impl '" + impl + "' (expected reference|simd)");
  o.use_simd = impl == "simd";
  o.record_every = static_cast<int>(args.integer("record-every", 0, 0));
  const std::string out = args.get("out", "");
  if (!out.empty() && !ends_with(out, ".npy") && !ends_with(out, ".csv"))
    throw UsageError("--out must name a .npy or .csv file");
  if (batch * std::max<long long>(1, o.record_every ? steps / o.record_every : 1) * (model.nq() + model.nv()) > (1LL << 31))
    throw UsageError("the recorded output would exceed 16 GiB; record less often (--record-every) or fewer states");

  std::vector<double> q0, v0, controls;
  initial_states(model, batch, static_cast<unsigned long long>(args.integer("seed", 1, 0)), q0, v0);
  Controls c;
  if (args.has("controls")) {
    controls = read_controls(args.get("controls", ""), batch, o.steps, model.nv());
    c.open_loop = controls.data();
  }
  ProgressBar bar(o.steps, isatty(fileno(stderr)) != 0);
  o.progress = [&bar](int done) { bar.update(done); };
  g_interrupted.store(false);
  o.cancel = &g_interrupted;
  const auto previous = std::signal(SIGINT, on_sigint);
  RolloutResult r;
  try {
    r = rollout(model, static_cast<int>(batch), q0.data(), v0.data(), c, o);
  } catch (const RolloutCancelled& e) {
    std::signal(SIGINT, previous);
    std::fprintf(stderr, "\nsoadyn: interrupted: %s; %s\n", e.what(),
                 out.empty() ? "nothing written" : (out + " left unchanged").c_str());
    return 130;
  }
  std::signal(SIGINT, previous);
  if (!out.empty()) {
    const std::string tmp = out + ".tmp." + std::to_string(getpid());
    try {
      write_states(tmp, ends_with(out, ".npy"), r);
      std::filesystem::rename(tmp, out);
    } catch (...) {
      std::filesystem::remove(tmp);
      throw;
    }
  }
  int limited = 0;
  for (int n : r.limit_violations) limited += n > 0;
  std::printf("rollout: %s batch=%lld steps=%d dt=%g %s %s threads=%d engine=%s: %.3f s, %.4g states*steps/s, "
              "failures %d/%lld, joint-limit excursions in %d trajectories%s%s\n",
              model.name().c_str(), batch, o.steps, o.dt, std::string(integrator_name(o.integrator)).c_str(),
              o.precision == Precision::kF32 ? "f32" : "f64", o.parallel.threads, r.engine, r.seconds,
              r.states_steps_per_second(o.steps), r.failures(), batch, limited, out.empty() ? "" : ", wrote ",
              out.c_str());
  int shown = 0;
  for (int b = 0; b < r.batch && shown < 5; ++b)
    if (r.failure[size_t(b)] != Failure::kNone) {
      std::fprintf(stderr, "  trajectory %d %s at step %d\n", b,
                   r.failure[size_t(b)] == Failure::kNonFinite ? "became non-finite" : "diverged", r.failed_step[size_t(b)]);
      ++shown;
    }
  return 0;
}

}  // namespace soadyn::cli
