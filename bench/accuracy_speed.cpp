// accuracy_speed: speed against accuracy of every forward dynamics method, and
// where each one fails (docs/accuracy.md). A plain program writing CSV files
// that bench/plot_accuracy.py draws:
//
//   speed.csv       model × method × precision: time per state and the
//                   norm-wise relative error of β̇ (and of 𝔐 for the mass-
//                   matrix routes) against the long-double truth
//   stability.csv   chains pushed towards failure (length, mass ratios,
//                   near-massless tips, near-singular configurations):
//                   cond(𝔐), the D(k) ratio, error and detected failure
//   cg.csv          CG / PCG iterations against cond(𝔐)
//   rollout.csv     energy error over 1 s against dt per integrator
//   stable_dt.csv   largest dt with energy error < 10 %, by bisection
//   trajectory.csv  f64 / f32 rollouts against a long-double rollout
//   joints.csv      SIMD AB kernel: a revolute chain (every link on the fast
//                   path) vs the same links after a spherical first joint
//
// Truth: core/ algorithms in long double (x87, ε = 1.1e-19), β̇ from
// aba<long double>. Usage: accuracy_speed [--out DIR] [--quick]
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

#include <Eigen/Eigenvalues>

#include "core/aba.hpp"
#include "core/cholesky_fd.hpp"
#include "core/crb_inverse_dynamics.hpp"
#include "core/crba.hpp"
#include "core/forward_dynamics.hpp"
#include "core/kinematics.hpp"
#include "core/mass_matrix.hpp"
#include "core/random_chain.hpp"
#include "io/urdf.hpp"
#include "parallel/rollout.hpp"
#ifdef SOADYN_HAVE_SIMD
#include "simd/batch_dynamics.hpp"
#endif

namespace soadyn {
namespace {

using LD = long double;
using Clock = std::chrono::steady_clock;

bool g_quick = false;

// ---------------------------------------------------------------- helpers

template <typename S>
double rel_err(const VecX<S>& x, const VecX<LD>& truth) {
  if (!x.allFinite()) return std::numeric_limits<double>::infinity();
  return static_cast<double>((x.template cast<LD>() - truth).norm() / truth.norm());
}

double median(std::vector<double> x) {
  if (x.empty()) return std::numeric_limits<double>::quiet_NaN();
  std::sort(x.begin(), x.end());
  return x[x.size() / 2];
}

double max_of(const std::vector<double>& x) {
  double m = 0;
  for (double e : x) m = std::max(m, std::isnan(e) ? std::numeric_limits<double>::infinity() : e);
  return m;
}

// Seconds per call of f(): median over `reps` repetitions of a loop that runs
// at least ~2 ms (quick: 0.2 ms).
double time_per_call(const std::function<void()>& f, int reps = 5) {
  const double min_seconds = g_quick ? 2e-4 : 2e-3;
  std::vector<double> t;
  for (int r = 0; r < reps; ++r) {
    int calls = 0;
    const auto t0 = Clock::now();
    double elapsed = 0;
    do {
      f();
      ++calls;
      elapsed = std::chrono::duration<double>(Clock::now() - t0).count();
    } while (elapsed < min_seconds);
    t.push_back(elapsed / calls);
  }
  return median(t);
}

std::string fmt(double x) {
  char b[32];
  std::snprintf(b, sizeof b, "%.6g", x);
  return b;
}

struct Csv {
  std::FILE* f;
  Csv(const std::filesystem::path& p, const char* header) : f(std::fopen(p.c_str(), "w")) {
    if (!f) throw std::runtime_error("cannot write " + p.string());
    std::fprintf(f, "%s\n", header);
  }
  ~Csv() { std::fclose(f); }
  void row(const std::vector<std::string>& cells) {
    for (size_t k = 0; k < cells.size(); ++k)
      std::fprintf(f, "%s%s", k ? "," : "", cells[k].c_str());
    std::fprintf(f, "\n");
    std::fflush(f);
  }
};

bool is_cubic(FdMethod m) {
  return m == FdMethod::kCholesky || m == FdMethod::kCholeskyDirect ||
         m == FdMethod::kCholeskySymmetric;
}
bool is_quadratic(FdMethod m) {
  return m == FdMethod::kCg || m == FdMethod::kPcg || m == FdMethod::kInnovations ||
         m == FdMethod::kMinv;
}

// The chain rebuilt link by link, inertia of link i scaled by scale(i), no
// damping (armature and geometry kept, frames dropped).
Chain<double> rebuilt(const Chain<double>& c, const std::function<double(int)>& scale,
                      const std::string& name) {
  ChainBuilder<double> b(name);
  for (int i = 0; i < c.n_links(); ++i) {
    const Link<double>& l = c.link(i);
    RigidInertia<double> in = l.inertia;
    in.mass *= scale(i);
    in.I_com *= scale(i);
    JointLimits lim;
    lim.armature = c.armature()[l.joint.iv];
    b.add_link(l.name, l.joint_name, l.joint.type, l.X_tree, in, l.joint.axis, lim, l.joint.axis2);
  }
  b.gravity(c.gravity());
  return b.build();
}

Chain<double> random_revolute(int n, std::uint64_t seed = 1) {
  RandomChainOptions o;
  o.n_links = n;
  o.seed = seed;
  return random_chain(o);
}

// ---------------------------------------------------------------- truth

// β̇ in long double by the AB algorithm.
VecX<LD> truth_qdd(const Chain<LD>& m, Workspace<LD>& ws, const RandomState& s) {
  VecX<LD> qdd(m.nv());
  aba<LD>(m, ws, s.q.cast<LD>(), s.v.cast<LD>(), s.u.cast<LD>(), qdd);
  return qdd;
}

// cond₂(𝔐(q)) in long double: the eigenvalues for 𝔑 ≤ 256; beyond, power
// iteration for λmax with 𝔐 p (CRB products, O(n)) and for 1/λmin with 𝔐⁻¹ p
// (AB with zero velocity and gravity, O(n)), 300 steps each.
double condition_number(const Chain<LD>& m0, const VecX<double>& q) {
  const Chain<LD> m = m0.with_gravity(Vec3<LD>::Zero());
  Workspace<LD> ws(m);
  const VecX<LD> ql = q.cast<LD>();
  const int n = m.nv();
  if (n <= 256) {
    MatX<LD> M(n, n);
    crba<LD>(m, ws, ql, M);
    const Eigen::SelfAdjointEigenSolver<MatX<LD>> eig(M, Eigen::EigenvaluesOnly);
    const LD lo = eig.eigenvalues().minCoeff(), hi = eig.eigenvalues().maxCoeff();
    return lo > 0 ? static_cast<double>(hi / lo) : std::numeric_limits<double>::infinity();
  }
  const VecX<LD> zero = VecX<LD>::Zero(n);
  VecX<LD> x = VecX<LD>::Ones(n), y(n);
  LD hi = 0, inv_lo = 0;
  for (int k = 0; k < 300; ++k) {
    crb_inverse_dynamics<LD>(m, ws, ql, zero, x / x.norm(), y);
    hi = y.norm();
    x = y;
  }
  x = VecX<LD>::Ones(n);
  for (int k = 0; k < 300; ++k) {
    aba<LD>(m, ws, ql, zero, x / x.norm(), y);
    inv_lo = y.norm();
    x = y;
  }
  return static_cast<double>(hi * inv_lo);
}

// ---------------------------------------------------------------- speed.csv

struct Model {
  std::string name;
  Chain<double> chain;
};

template <typename S>
void speed_rows(Csv& csv, const Model& md, const std::vector<RandomState>& states,
                const std::vector<VecX<LD>>& truth, const std::vector<MatX<LD>>& truth_mass) {
  const Chain<S> m = md.chain.cast<S>();
  Workspace<S> ws(m);
  const char* prec = sizeof(S) == 4 ? "f32" : "f64";
  std::vector<VecX<S>> q, v, u;
  for (const RandomState& s : states) {
    q.push_back(s.q.cast<S>());
    v.push_back(s.v.cast<S>());
    u.push_back(s.u.cast<S>());
  }
  VecX<S> qdd(m.nv());
  for (FdMethod method : all_fd_methods()) {
    if (is_cubic(method) && m.nv() > 512) continue;
    std::vector<double> err, err_mass;
    bool failed = false;
    for (size_t k = 0; k < states.size(); ++k) {
      try {
        forward_dynamics<S>(method, m, ws, q[k], v[k], u[k], qdd);
        err.push_back(rel_err(qdd, truth[k]));
      } catch (const std::exception&) {
        err.push_back(std::numeric_limits<double>::infinity());
        failed = true;
      }
      if (is_cubic(method) && !truth_mass.empty()) {
        const MassMatrixMethod route = method == FdMethod::kCholesky ? MassMatrixMethod::kCrb
                                       : method == FdMethod::kCholeskyDirect
                                           ? MassMatrixMethod::kDirect
                                           : MassMatrixMethod::kSymmetric;
        MatX<S> M(m.nv(), m.nv());
        compute_mass_matrix<S>(route, m, ws, q[k], M);
        err_mass.push_back(static_cast<double>((M.template cast<LD>() - truth_mass[k]).norm() /
                                               truth_mass[k].norm()));
      }
    }
    const int reps = m.nv() >= 256 ? 3 : 5;
    const double t = failed ? std::numeric_limits<double>::quiet_NaN()
                            : time_per_call(
                                  [&] {
                                    for (size_t k = 0; k < states.size(); ++k)
                                      forward_dynamics<S>(method, m, ws, q[k], v[k], u[k], qdd);
                                  },
                                  reps) /
                                  static_cast<double>(states.size());
    csv.row({md.name, std::to_string(m.nv()), std::string(fd_method_name(method)), prec,
             fmt(t * 1e6), fmt(median(err)), fmt(max_of(err)),
             err_mass.empty() ? "" : fmt(median(err_mass))});
    std::printf("  %-10s %-18s %s %10.3f us  err %.2e\n", md.name.c_str(),
                std::string(fd_method_name(method)).c_str(), prec, t * 1e6, median(err));
  }
}

#ifdef SOADYN_HAVE_SIMD
// The batched SIMD AB kernel: time per state of a 64-state batch.
template <typename S>
void simd_rows(Csv& csv, const Model& md, const std::vector<RandomState>& states,
               const std::vector<VecX<LD>>& truth) {
  const simd::BatchModel<S> bm(md.chain);
  simd::BatchWorkspace<S> bws(bm);
  const int B = 64, nq = bm.nq(), nv = bm.nv();
  std::vector<S> q(size_t(B) * nq), v(size_t(B) * nv), u(size_t(B) * nv);
  for (int b = 0; b < B; ++b) {
    const RandomState& s = states[size_t(b) % states.size()];
    for (int j = 0; j < nq; ++j) q[size_t(b) * nq + j] = S(s.q[j]);
    for (int j = 0; j < nv; ++j)
      v[size_t(b) * nv + j] = S(s.v[j]), u[size_t(b) * nv + j] = S(s.u[j]);
  }
  simd::SoaBatch<S> Q(nq, B), V(nv, B), U(nv, B), A(nv, B);
  Q.pack_from(q.data());
  V.pack_from(v.data());
  U.pack_from(u.data());
  std::vector<double> err;
  try {
    simd::batch_aba<S>(bm, bws, Q, V, U, A);
  } catch (const std::exception&) {
    return;
  }
  std::vector<S> a(size_t(B) * nv);
  A.unpack_to(a.data());
  for (size_t k = 0; k < std::min<size_t>(states.size(), B); ++k)
    err.push_back(rel_err(VecX<S>(Eigen::Map<VecX<S>>(a.data() + k * nv, nv)), truth[k]));
  const double t = time_per_call([&] { simd::batch_aba<S>(bm, bws, Q, V, U, A); }) / B;
  const char* prec = sizeof(S) == 4 ? "f32" : "f64";
  csv.row({md.name, std::to_string(nv), "simd-aba", prec, fmt(t * 1e6), fmt(median(err)),
           fmt(max_of(err)), ""});
  std::printf("  %-10s %-18s %s %10.3f us  err %.2e\n", md.name.c_str(), "simd-aba", prec, t * 1e6,
              median(err));
}
#endif

void run_speed(const std::filesystem::path& out) {
  std::printf("speed.csv\n");
  Csv csv(out / "speed.csv",
          "model,nv,method,precision,time_us,err_median,err_max,err_mass_median");
  std::vector<Model> models = {{"panda", load_urdf(SOADYN_MODELS_DIR "/panda.urdf")},
                               {"ur5", load_urdf(SOADYN_MODELS_DIR "/ur5.urdf")}};
  const std::vector<int> sizes =
      g_quick ? std::vector<int>{8} : std::vector<int>{8, 16, 32, 64, 128, 256, 512, 1024};
  for (int n : sizes) models.push_back({"chain" + std::to_string(n), random_revolute(n)});
  for (Model& md : models) {
    md.chain = rebuilt(
        md.chain, [](int) { return 1.0; }, md.name);  // no damping: not part of fd
    const int n_states = g_quick ? 3 : md.chain.nv() >= 512 ? 3 : md.chain.nv() >= 128 ? 8 : 20;
    const Chain<LD> ml = md.chain.cast<LD>();
    Workspace<LD> wl(ml);
    std::vector<RandomState> states;
    std::vector<VecX<LD>> truth;
    std::vector<MatX<LD>> truth_mass;
    for (int k = 0; k < n_states; ++k) {
      states.push_back(random_state(md.chain, 100 + k));
      truth.push_back(truth_qdd(ml, wl, states.back()));
      if (md.chain.nv() <= 512) {
        MatX<LD> M(ml.nv(), ml.nv());
        crba<LD>(ml, wl, states.back().q.cast<LD>(), M);
        truth_mass.push_back(M);
      }
    }
    speed_rows<double>(csv, md, states, truth, truth_mass);
    speed_rows<float>(csv, md, states, truth, truth_mass);
#ifdef SOADYN_HAVE_SIMD
    simd_rows<double>(csv, md, states, truth);
    simd_rows<float>(csv, md, states, truth);
#endif
  }
}

// ---------------------------------------------------------------- stability.csv, cg.csv

struct Case {
  std::string family;
  double param;
  Chain<double> chain;
  std::vector<RandomState> states;
};

// Two revolute joints about one line with the link after the shared axis
// `ratio` times the first one's mass: D(k) of the first joint is `ratio` of
// its H R H* (the tiny-D construction of tests/core/fd_status_test.cpp).
Chain<double> coaxial(double ratio) {
  RigidInertia<double> a{
      1.0, {0.2, 0, 0}, Mat3<double>((Vec3<double>(0.13, 0.1, 0.05) / 12.0).asDiagonal())};
  RigidInertia<double> b{1.0 / ratio, {0.3, 0.1, 0}, a.I_com / ratio};
  return ChainBuilder<double>("coaxial")
      .add_link("light", "j0", JointType::kRevolute,
                {Mat3<double>::Identity(), Vec3<double>::Zero()}, a)
      .add_link("heavy", "j1", JointType::kRevolute,
                {Mat3<double>::Identity(), Vec3<double>(0, 0, 0.3)}, b)
      .build();
}

// A z-x-z gimbal with feather (1e-9) inner links and a unit tip body: at
// q₂ = 0 the first and third axes coincide and 𝔐 is singular; q₂ = δ.
Case gimbal(double delta) {
  const RigidInertia<double> feather{1e-9, Vec3<double>::Zero(), Mat3<double>::Identity() * 1e-9};
  const RigidInertia<double> tip{1.0, Vec3<double>(0.05, 0.02, 0.3),
                                 Mat3<double>(Vec3<double>(0.05, 0.04, 0.02).asDiagonal())};
  const Transform<double> I{Mat3<double>::Identity(), Vec3<double>::Zero()};
  Case c{"gimbal",
         delta,
         ChainBuilder<double>("gimbal")
             .add_link("l0", "j0", JointType::kRevolute, I, feather, Vec3<double>::UnitZ())
             .add_link("l1", "j1", JointType::kRevolute, I, feather, Vec3<double>::UnitX())
             .add_link("l2", "j2", JointType::kRevolute, I, tip, Vec3<double>::UnitZ())
             .build(),
         {}};
  for (int k = 0; k < 3; ++k) {
    RandomState s = random_state(c.chain, 200 + k);
    s.q[1] = delta;
    c.states.push_back(s);
  }
  return c;
}

std::vector<Case> stability_cases() {
  std::vector<Case> cases;
  auto add = [&](std::string family, double param, Chain<double> chain, int n_states) {
    Case c{std::move(family), param, std::move(chain), {}};
    for (int k = 0; k < n_states; ++k) c.states.push_back(random_state(c.chain, 200 + k));
    cases.push_back(std::move(c));
  };
  const std::vector<int> lengths =
      g_quick ? std::vector<int>{8, 64}
              : std::vector<int>{8, 16, 32, 64, 128, 256, 512, 1024, 2048, 4096};
  for (int n : lengths) add("length", n, random_revolute(n), n >= 1024 ? 1 : 2);
  const std::vector<double> ratios =
      g_quick ? std::vector<double>{1, 1e8}
              : std::vector<double>{1, 1e1, 1e2, 1e3, 1e4, 1e5, 1e6, 1e7, 1e8};
  const int n = 16;
  const Chain<double> base = random_revolute(n, 7);
  for (double r : ratios) {
    add("heavy-base", r,
        rebuilt(
            base, [=](int i) { return i < n / 2 ? 1.0 : 1.0 / r; }, "heavy_base"),
        3);
    add("heavy-tip", r,
        rebuilt(
            base, [=](int i) { return i < n / 2 ? 1.0 : r; }, "heavy_tip"),
        3);
    add("alternating", r,
        rebuilt(
            base, [=](int i) { return i % 2 ? 1.0 / r : 1.0; }, "alternating"),
        3);
  }
  const Chain<double> arm = random_revolute(8, 11);
  for (double mu : g_quick
                       ? std::vector<double>{1e-4}
                       : std::vector<double>{1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14, 1e-16})
    add("light-tip", mu,
        rebuilt(
            arm, [&](int i) { return i == arm.n_links() - 1 ? mu : 1.0; }, "light_tip"),
        3);
  for (double r : g_quick ? std::vector<double>{1e-6}
                          : std::vector<double>{1e-2, 1e-4, 1e-6, 1e-8, 1e-10, 1e-12, 1e-14})
    add("coaxial", r, coaxial(r), 3);
  for (double d : g_quick ? std::vector<double>{1e-3}
                          : std::vector<double>{1e-1, 1e-2, 1e-3, 1e-4, 1e-5, 1e-6, 1e-7})
    cases.push_back(gimbal(d));
  return cases;
}

template <typename S>
void stability_rows(Csv& csv, Csv& cg_csv, const Case& c, double cond,
                    const std::vector<VecX<LD>>& truth) {
  const Chain<S> m = c.chain.cast<S>();
  Workspace<S> ws(m);
  const char* prec = sizeof(S) == 4 ? "f32" : "f64";
  VecX<S> qdd(m.nv());
  for (FdMethod method : all_fd_methods()) {
    if (is_cubic(method) && m.nv() > 512) continue;
    if (is_quadratic(method) &&
        m.nv() > (method == FdMethod::kCg || method == FdMethod::kPcg ? 4096 : 1024))
      continue;
    if (sizeof(S) == 4 && m.nv() > 1024 && method != FdMethod::kAba) continue;
    std::vector<double> err;
    FdStatus worst;
    double ratio = 1;
    int iters = 0;
    bool converged = true;
    for (size_t k = 0; k < c.states.size(); ++k) {
      const RandomState& s = c.states[k];
      const VecX<S> q = s.q.cast<S>(), v = s.v.cast<S>(), u = s.u.cast<S>();
      try {
        const CgResult r = forward_dynamics<S>(method, m, ws, q, v, u, qdd);
        err.push_back(rel_err(qdd, truth[k]));
        iters = std::max(iters, r.iterations);
        converged = converged && r.converged;
      } catch (const std::exception&) {
        err.push_back(std::numeric_limits<double>::infinity());
      }
      const FdStatus st = forward_dynamics_checked<S>(method, m, ws, q, v, u, qdd);
      if (!st.ok() && worst.ok()) worst = st;
      if (st.min_joint_inertia_ratio < ratio) ratio = st.min_joint_inertia_ratio;
    }
    csv.row({c.family, fmt(c.param), std::to_string(m.nv()), fmt(cond), fmt(ratio),
             std::string(fd_method_name(method)), prec, fmt(median(err)), fmt(max_of(err)),
             std::string(failure_name(worst.kind)),
             is_iterative(method) ? std::to_string(iters) : ""});
    if (is_iterative(method) && sizeof(S) == 8) {
      // The iterations to reach the default tolerance without the 𝔑 cap (up to 20 𝔑).
      int uncapped = -1;
      if (m.nv() <= 256) {
        FdOptions o;
        o.cg_max_iterations = 20 * m.nv();
        const RandomState& s = c.states[0];
        const CgResult r =
            forward_dynamics<S>(method, m, ws, s.q.cast<S>(), s.v.cast<S>(), s.u.cast<S>(), qdd, o);
        uncapped = r.converged ? r.iterations : -1;
      }
      cg_csv.row({c.family, fmt(c.param), std::to_string(m.nv()), fmt(cond),
                  std::string(fd_method_name(method)), std::to_string(iters), converged ? "1" : "0",
                  std::to_string(uncapped)});
    }
  }
}

void run_stability(const std::filesystem::path& out) {
  std::printf("stability.csv, cg.csv\n");
  Csv csv(out / "stability.csv",
          "family,param,nv,cond,d_ratio,method,precision,err_median,err_max,status,cg_iterations");
  Csv cg_csv(out / "cg.csv",
             "family,param,nv,cond,method,iterations,converged,iterations_uncapped");
  Csv truth_csv(out / "truth_check.csv", "family,param,nv,cond,aba_vs_cholesky_ld");
  for (const Case& c : stability_cases()) {
    const Chain<LD> ml = c.chain.cast<LD>();
    Workspace<LD> wl(ml);
    std::vector<VecX<LD>> truth;
    for (const RandomState& s : c.states) truth.push_back(truth_qdd(ml, wl, s));
    const double cond = condition_number(ml, c.states[0].q);
    // How far the long-double truth itself can be trusted: AB against
    // Cholesky, both in long double.
    if (ml.nv() <= 512) {
      VecX<LD> chol(ml.nv());
      const RandomState& s = c.states[0];
      double spread = std::numeric_limits<double>::infinity();
      try {
        cholesky_fd<LD>(ml, wl, s.q.cast<LD>(), s.v.cast<LD>(), s.u.cast<LD>(), chol);
        spread = static_cast<double>((chol - truth[0]).norm() / truth[0].norm());
      } catch (const std::exception&) {
      }
      truth_csv.row({c.family, fmt(c.param), std::to_string(ml.nv()), fmt(cond), fmt(spread)});
    }
    std::printf("  %-12s %-8g nv %-5d cond %.3g\n", c.family.c_str(), c.param, ml.nv(), cond);
    stability_rows<double>(csv, cg_csv, c, cond, truth);
    stability_rows<float>(csv, cg_csv, c, cond, truth);
  }
}

// ---------------------------------------------------------------- rollouts

struct Energy {
  const Chain<LD> m;
  mutable Workspace<LD> ws;
  explicit Energy(const Chain<double>& c) : m(c.cast<LD>()), ws(m) {}
  LD kinetic(const VecX<LD>& q, const VecX<LD>& v) const {
    MatX<LD> M(m.nv(), m.nv());
    crba<LD>(m, ws, q, M);
    return LD(0.5) * v.dot(M * v);
  }
  // ½ vᵀ𝔐v − Σ m g·c (gravity g in the base frame).
  LD total(const VecX<LD>& q, const VecX<LD>& v) const {
    LD potential = 0;
    forward_kinematics<LD>(m, ws, q);
    for (int i = 0; i < m.n_links(); ++i) {
      const RigidInertia<LD>& in = m.link(i).inertia;
      potential -= in.mass * m.gravity().dot(ws.X_world[i].point_to_parent(in.com));
    }
    return kinetic(q, v) + potential;
  }
};

// max_t |E(t) − E(0)| / max_t KE(t) over a 1 s rollout without damping or
// control; infinity when the rollout diverged.
double energy_error(const Chain<double>& chain, const Energy& energy, const RandomState& s,
                    Integrator integ, double dt, Precision precision = Precision::kF64) {
  RolloutOptions o;
  o.dt = dt;
  o.steps = std::max(1, static_cast<int>(std::lround(1.0 / dt)));
  o.integrator = integ;
  o.precision = precision;
  o.record_every = std::max(1, o.steps / 400);
  o.parallel.threads = 1;
  const RolloutResult r = rollout(chain, 1, s.q.data(), s.v.data(), Controls{}, o);
  if (r.failures() > 0) return std::numeric_limits<double>::infinity();
  const int nq = r.nq, nv = r.nv;
  const LD e0 = energy.total(s.q.cast<LD>(), s.v.cast<LD>());
  LD worst = 0, ke_max = energy.kinetic(s.q.cast<LD>(), s.v.cast<LD>());
  for (int k = 0; k < r.records; ++k) {
    const VecX<LD> q = Eigen::Map<const VecX<double>>(r.q.data() + size_t(k) * nq, nq).cast<LD>();
    const VecX<LD> v = Eigen::Map<const VecX<double>>(r.v.data() + size_t(k) * nv, nv).cast<LD>();
    if (!q.allFinite() || !v.allFinite()) return std::numeric_limits<double>::infinity();
    worst = std::max(worst, std::abs(energy.total(q, v) - e0));
    ke_max = std::max(ke_max, energy.kinetic(q, v));
  }
  return static_cast<double>(worst / ke_max);
}

// The long-double semi-implicit Euler stepper: v ← v + dt β̇(q, v), q ← q ⊕ dt v.
VecX<LD> rollout_ld(const Chain<double>& chain, const RandomState& s, double dt, int steps) {
  const Chain<LD> m = chain.cast<LD>();
  Workspace<LD> ws(m);
  VecX<LD> q = s.q.cast<LD>(), v = s.v.cast<LD>(), qdd(m.nv());
  const VecX<LD> tau = VecX<LD>::Zero(m.nv());
  for (int k = 0; k < steps; ++k) {
    aba<LD>(m, ws, q, v, tau, qdd);
    v += LD(dt) * qdd;
    for (const Link<LD>& l : m.links())
      integrate_configuration<LD>(l.joint, q.data() + l.joint.iq, v.data() + l.joint.iv, LD(dt),
                                  q.data() + l.joint.iq);
  }
  return q;
}

void run_rollouts(const std::filesystem::path& out) {
  std::printf("rollout.csv, stable_dt.csv, trajectory.csv\n");
  Csv csv(out / "rollout.csv", "model,integrator,dt,energy_error");
  Csv sdt(out / "stable_dt.csv", "model,integrator,stable_dt");
  Csv traj(out / "trajectory.csv", "model,precision,dt,steps,q_rel_error");
  const Chain<double> base = random_revolute(4, 3);
  const std::vector<Model> models = {
      {"panda", rebuilt(
                    load_urdf(SOADYN_MODELS_DIR "/panda.urdf"), [](int) { return 1.0; }, "panda")},
      // light links after heavy ones: 10 kg, 10 kg, then 1 g and 1 g
      {"stiff", rebuilt(
                    base, [](int i) { return i < 2 ? 10.0 : 1e-3; }, "stiff")}};
  const std::vector<Integrator> integrators = {Integrator::kSemiImplicitEuler, Integrator::kRk4,
                                               Integrator::kExplicitEuler};
  for (const Model& md : models) {
    const Energy energy(md.chain);
    const RandomState s = random_state(md.chain, 300);
    for (Integrator integ : integrators) {
      const std::string iname(integrator_name(integ));
      double good = 0, bad = 0;
      const std::vector<double> grid =
          g_quick ? std::vector<double>{1e-3, 1e-2}
                  : std::vector<double>{3e-5, 1e-4, 3e-4, 1e-3, 3e-3, 1e-2, 3e-2, 1e-1};
      for (double dt : grid) {
        const double e = energy_error(md.chain, energy, s, integ, dt);
        csv.row({md.name, iname, fmt(dt), fmt(e)});
        if (e < 0.1 && bad == 0)
          good = dt;
        else if (!(e < 0.1) && bad == 0 && good > 0)
          bad = dt;
      }
      // bisection (geometric) on "energy error < 10 % over 1 s"
      if (good > 0 && bad > 0)
        for (int k = 0; k < (g_quick ? 2 : 7); ++k) {
          const double mid = std::sqrt(good * bad);
          (energy_error(md.chain, energy, s, integ, mid) < 0.1 ? good : bad) = mid;
        }
      sdt.row({md.name, iname, fmt(good)});
      std::printf("  %-6s %-14s stable dt %.3g\n", md.name.c_str(), iname.c_str(), good);
    }
    // f64 / f32 semi-implicit rollouts against the long-double one (final q).
    for (double dt : {1e-3, 1e-4}) {
      const int steps = g_quick ? 50 : static_cast<int>(std::lround(0.5 / dt));
      const VecX<LD> qt = rollout_ld(md.chain, s, dt, steps);
      for (Precision p : {Precision::kF64, Precision::kF32}) {
        RolloutOptions o;
        o.dt = dt;
        o.steps = steps;
        o.precision = p;
        o.record_every = 0;
        o.parallel.threads = 1;
        const RolloutResult r = rollout(md.chain, 1, s.q.data(), s.v.data(), Controls{}, o);
        const VecX<LD> q = Eigen::Map<const VecX<double>>(r.q.data(), r.nq).cast<LD>();
        traj.row({md.name, p == Precision::kF64 ? "f64" : "f32", fmt(dt), std::to_string(steps),
                  fmt(static_cast<double>((q - qt).norm() / qt.norm()))});
      }
    }
  }
}

// ---------------------------------------------------------------- joints.csv

void run_joints(const std::filesystem::path& out) {
#ifdef SOADYN_HAVE_SIMD
  std::printf("joints.csv\n");
  Csv csv(out / "joints.csv", "variant,n_revolute,nv,fast_links,precision,time_us_per_state");
  for (int n : g_quick ? std::vector<int>{8} : std::vector<int>{8, 32, 128}) {
    const Chain<double> rev = random_revolute(n, 5);
    // The same revolute links after a spherical first joint: the kernel puts
    // the spherical link and the link after it on the general path (a 1-DOF
    // link is fast when its parent's joint takes an axis: simd/batch_model.cpp).
    ChainBuilder<double> b("spherical_then_revolute");
    b.add_link("ball", "ball_joint", JointType::kSpherical,
               {Mat3<double>::Identity(), Vec3<double>::Zero()}, rev.link(0).inertia);
    for (int i = 0; i < n; ++i) {
      const Link<double>& l = rev.link(i);
      b.add_link(l.name, l.joint_name, l.joint.type, l.X_tree, l.inertia, l.joint.axis);
    }
    const Chain<double> general = b.build();
    ChainBuilder<double> bs("spherical_alone");
    bs.add_link("ball", "ball_joint", JointType::kSpherical,
                {Mat3<double>::Identity(), Vec3<double>::Zero()}, rev.link(0).inertia);
    const Chain<double> ball = bs.build();
    auto time_chain = [&](const Chain<double>& c, auto tag) {
      using S = decltype(tag);
      const simd::BatchModel<S> bm(c);
      simd::BatchWorkspace<S> bws(bm);
      const int B = 64;
      // check: the kernel's per-lane accuracy check, recorded rather than
      // thrown on (a long random chain flags some float states; timed the same)
      simd::SoaBatch<S> Q(bm.nq(), B), V(bm.nv(), B), U(bm.nv(), B), A(bm.nv(), B), check(1, B);
      std::vector<S> q(size_t(B) * bm.nq()), v(size_t(B) * bm.nv(), S(0.1));
      for (int k = 0; k < B; ++k) {
        const RandomState s = random_state(c, 400 + k);
        for (int j = 0; j < bm.nq(); ++j) q[size_t(k) * bm.nq() + j] = S(s.q[j]);
      }
      Q.pack_from(q.data());
      V.pack_from(v.data());
      U.pack_from(v.data());
      return std::pair{bm.fast_links(),
                       time_per_call([&] { simd::batch_aba<S>(bm, bws, Q, V, U, A, check); }) / B};
    };
    for (int prec = 0; prec < 2; ++prec) {
      const char* p = prec ? "f32" : "f64";
      const auto [f_rev, t_rev] = prec ? time_chain(rev, 0.0f) : time_chain(rev, 0.0);
      const auto [f_gen, t_gen] = prec ? time_chain(general, 0.0f) : time_chain(general, 0.0);
      const auto [f_ball, t_ball] = prec ? time_chain(ball, 0.0f) : time_chain(ball, 0.0);
      csv.row({"revolute-fast", std::to_string(n), std::to_string(rev.nv()), std::to_string(f_rev),
               p, fmt(t_rev * 1e6)});
      csv.row({"spherical+revolute-general", std::to_string(n), std::to_string(general.nv()),
               std::to_string(f_gen), p, fmt(t_gen * 1e6)});
      csv.row({"spherical-alone", "0", std::to_string(ball.nv()), std::to_string(f_ball), p,
               fmt(t_ball * 1e6)});
      std::printf(
          "  n %4d %s: fast path %.3f us (%d fast links), general path %.3f us (minus the ball "
          "%.3f us)\n",
          n, p, t_rev * 1e6, f_rev, t_gen * 1e6, (t_gen - t_ball) * 1e6);
    }
  }
#else
  (void)out;
#endif
}

}  // namespace
}  // namespace soadyn

int main(int argc, char** argv) {
  std::filesystem::path out = "accuracy";
  std::string only;
  for (int k = 1; k < argc; ++k) {
    if (!std::strcmp(argv[k], "--quick"))
      soadyn::g_quick = true;
    else if (!std::strcmp(argv[k], "--out") && k + 1 < argc)
      out = argv[++k];
    else if (!std::strcmp(argv[k], "--only") && k + 1 < argc)
      only = argv[++k];
    else {
      std::fprintf(stderr,
                   "usage: %s [--out DIR] [--quick] [--only speed|stability|rollout|joints]\n",
                   argv[0]);
      return 2;
    }
  }
  std::filesystem::create_directories(out);
  if (only.empty() || only == "speed") soadyn::run_speed(out);
  if (only.empty() || only == "stability") soadyn::run_stability(out);
  if (only.empty() || only == "rollout") soadyn::run_rollouts(out);
  if (only.empty() || only == "joints") soadyn::run_joints(out);
  std::printf("CSV written to %s\n", out.c_str());
  return 0;
}
