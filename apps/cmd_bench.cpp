// soadyn bench fd: times batched forward dynamics (simd/batch_dynamics.hpp)
// on random states and prints one JSON line. The first keys are a stable
// interface (docs/cli.md):
//   {"model", "nv", "batch", "precision", "isa", "threads", "states_per_s",
//    "reference_states_per_s", …}
// reference_states_per_s is the scalar core::aba looped over the same states
// in the same run and precision.
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "core/aba.hpp"
#include "core/random_chain.hpp"
#include "simd/batch_dynamics.hpp"

namespace soadyn::cli {

namespace {

using Clock = std::chrono::steady_clock;

// Repeats `pass` (one sweep over the batch) for about `seconds` and returns
// the median sweep time in seconds.
template <typename Pass>
double median_pass_seconds(Pass pass, double seconds) {
  std::vector<double> times;
  const auto start = Clock::now();
  do {
    const auto t0 = Clock::now();
    pass();
    times.push_back(std::chrono::duration<double>(Clock::now() - t0).count());
  } while (std::chrono::duration<double>(Clock::now() - start).count() < seconds || times.size() < 3);
  std::sort(times.begin(), times.end());
  return times[times.size() / 2];
}

struct Rates {
  double simd, reference;
};

template <typename S>
Rates measure(const Chain<double>& model_f64, long long batch, double seconds) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  const simd::BatchModel<S> batch_model(model_f64);
  simd::BatchWorkspace<S> batch_ws(batch_model);
  const auto B = static_cast<std::ptrdiff_t>(batch);
  simd::SoaBatch<S> q(model.nq(), B), v(model.nv(), B), tau(model.nv(), B), qdd(model.nv(), B);
  std::vector<VecX<S>> rows_q, rows_v, rows_tau;
  for (std::ptrdiff_t b = 0; b < B; ++b) {
    const RandomState s = random_state(model_f64, static_cast<std::uint64_t>(b) + 1);
    rows_q.push_back(s.q.cast<S>());
    rows_v.push_back(s.v.cast<S>());
    rows_tau.push_back(s.u.cast<S>());
    for (int j = 0; j < model.nq(); ++j) q(j, b) = rows_q.back()[j];
    for (int j = 0; j < model.nv(); ++j) v(j, b) = rows_v.back()[j];
    for (int j = 0; j < model.nv(); ++j) tau(j, b) = rows_tau.back()[j];
  }
  VecX<S> out(model.nv());
  volatile S sink = 0;
  const double t_reference = median_pass_seconds(
      [&] {
        for (std::size_t b = 0; b < rows_q.size(); ++b) {
          aba(model, ws, rows_q[b], rows_v[b], rows_tau[b], out);
          sink = sink + out[0];
        }
      },
      seconds / 2);
  const double t_simd = median_pass_seconds(
      [&] {
        simd::batch_aba(batch_model, batch_ws, q, v, tau, qdd);
        sink = sink + qdd(0, 0);
      },
      seconds / 2);
  return {static_cast<double>(batch) / t_simd, static_cast<double>(batch) / t_reference};
}

std::string json_string(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

}  // namespace

int cmd_bench(const Args& args) {
  constexpr const char* kUsage =
      "usage: soadyn bench fd --model FILE --batch B [--precision f64|f32] [--threads 1] [--seconds S]";
  if (args.positional().size() != 1 || args.positional()[0] != "fd") throw UsageError(kUsage);
  const long long threads = args.integer("threads", 1, 1);
  if (threads != 1) throw UsageError("bench fd: only --threads 1 is supported (one core, batched SIMD)");
  const Chain<double> model = load_model_option(args);
  const long long batch = args.integer("batch", 1024, 1);
  const double seconds = args.real("seconds", 1.0);
  if (!(seconds > 0)) throw UsageError("bench fd: --seconds must be positive");
  const bool f32 = use_float(args);
  const simd::Isa isa = simd::active_isa();
  const Rates r = f32 ? measure<float>(model, batch, seconds) : measure<double>(model, batch, seconds);
  std::printf(
      "{\"model\":%s,\"nv\":%d,\"batch\":%lld,\"precision\":\"%s\",\"isa\":\"%s\",\"threads\":%lld,"
      "\"states_per_s\":%.6g,\"reference_states_per_s\":%.6g,\"speedup\":%.4g,\"lanes\":%d}\n",
      json_string(model.name()).c_str(), model.nv(), batch, f32 ? "f32" : "f64",
      std::string(simd::isa_name(isa)).c_str(), threads, r.simd, r.reference, r.simd / r.reference,
      f32 ? simd::lane_width<float>(isa) : simd::lane_width<double>(isa));
  return 0;
}

}  // namespace soadyn::cli
