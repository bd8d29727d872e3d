// soadyn bench fd: times forward dynamics on a batch of random states and
// prints one JSON line (keys are a stable interface, docs/cli.md).
#include <algorithm>
#include <chrono>
#include <cstdio>
#include <string>
#include <vector>

#include "apps/cli.hpp"
#include "core/aba.hpp"
#include "core/random_chain.hpp"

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

template <typename S>
double reference_states_per_s(const Chain<double>& model_f64, long long batch, double seconds) {
  const Chain<S> model = model_f64.cast<S>();
  Workspace<S> ws(model);
  std::vector<VecX<S>> q, v, tau;
  for (long long b = 0; b < batch; ++b) {
    const RandomState s = random_state(model_f64, static_cast<std::uint64_t>(b) + 1);
    q.push_back(s.q.cast<S>());
    v.push_back(s.v.cast<S>());
    tau.push_back(s.u.cast<S>());
  }
  VecX<S> qdd(model.nv());
  volatile S sink = 0;
  const double t = median_pass_seconds(
      [&] {
        for (long long b = 0; b < batch; ++b) {
          aba(model, ws, q[static_cast<size_t>(b)], v[static_cast<size_t>(b)], tau[static_cast<size_t>(b)], qdd);
          sink = sink + qdd[0];
        }
      },
      seconds);
  return static_cast<double>(batch) / t;
}

}  // namespace

int cmd_bench(const Args& args) {
  if (args.positional().size() != 1 || args.positional()[0] != "fd")
    throw UsageError("usage: soadyn bench fd --model FILE --batch B [--precision f64|f32] [--seconds S]");
  const Chain<double> model = load_model_option(args);
  const long long batch = args.integer("batch", 1024, 1);
  const double seconds = args.real("seconds", 1.0);
  const bool f32 = use_float(args);
  const double ref = f32 ? reference_states_per_s<float>(model, batch, seconds / 2)
                         : reference_states_per_s<double>(model, batch, seconds / 2);
  std::printf(
      "{\"model\":\"%s\",\"nv\":%d,\"batch\":%lld,\"precision\":\"%s\",\"isa\":\"scalar\","
      "\"threads\":1,\"states_per_s\":%.6g,\"reference_states_per_s\":%.6g}\n",
      model.name().c_str(), model.nv(), batch, f32 ? "f32" : "f64", ref, ref);
  return 0;
}

}  // namespace soadyn::cli
