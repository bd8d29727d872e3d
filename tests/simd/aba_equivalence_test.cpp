// Batched ABA (every ISA this CPU has, batch and one-lane kernels) against
// core::aba on 10,000 random states of each test model.
#include <cstdio>

#include <gtest/gtest.h>

#include "simd/batch_dynamics.hpp"
#include "tests/simd/simd_test_util.hpp"

namespace soadyn::simd::test {
namespace {

constexpr int kStates = 10000;

template <typename S>
double worst_batch_error(const BatchModel<S>& bm, BatchWorkspace<S>& ws, const RowStates& s,
                         const std::vector<VecX<double>>& ref, Isa isa) {
  const SoaBatch<S> q = to_soa<S>(s.q, bm.nq()), v = to_soa<S>(s.v, bm.nv()), u = to_soa<S>(s.u, bm.nv());
  SoaBatch<S> out(bm.nv(), s.size());
  batch_aba(bm, ws, q, v, u, out, isa);
  double worst = 0;
  for (int b = 0; b < s.size(); ++b) worst = std::max(worst, relative_error(lane<S>(out, b), ref[static_cast<std::size_t>(b)]));
  return worst;
}

TEST(SimdAbaEquivalence, MeasureErrors) {
  for (const NamedModel& m : test_models()) {
    const RowStates s = random_states(m.model, kStates, 7);
    const auto ref = reference_aba<double>(m.model, s);
    const auto ref_ld = reference_aba<long double>(m.model, s);
    BatchModel<double> bm(m.model);
    BatchWorkspace<double> ws(bm);
    BatchModel<float> bmf(m.model);
    BatchWorkspace<float> wsf(bmf);
    double eref = 0;
    for (int b = 0; b < s.size(); ++b) eref = std::max(eref, relative_error(ref[b], ref_ld[b]));
    std::printf("%-10s ref f64 vs ld %.3g\n", m.label.c_str(), eref);
    for (Isa isa : supported_isas()) {
      double e = -1, ef = -1, er = -1;
      try { e = worst_batch_error(bm, ws, s, ref, isa); } catch (const std::exception& x) { std::printf("f64: %s\n", x.what()); }
      try { ef = worst_batch_error(bmf, wsf, s, ref_ld, isa); } catch (const std::exception& x) { std::printf("f32: %s\n", x.what()); }
      try { er = worst_batch_error(bm, ws, s, ref_ld, isa); } catch (const std::exception& x) { std::printf("f64: %s\n", x.what()); }
      std::printf("%-10s %-7s fast=%d/%d  f64 %.3g  (vs ld %.3g)  f32 %.3g\n", m.label.c_str(),
                  std::string(isa_name(isa)).c_str(), bm.fast_links(), bm.n_links(), e, er, ef);
    }
  }
}

}  // namespace
}  // namespace soadyn::simd::test
