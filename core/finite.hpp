// Whether every one of n numbers is finite, in one pass that the compiler
// vectorises: x · 0 is ±0 for a finite x and NaN for ±inf or NaN, and a sum
// with a NaN stays NaN, so the sum of x · 0 over several independent
// accumulators (no reassociation needed) is 0 exactly when all are finite.
// About 2 instructions per double at SSE2, against ~10 for a loop of
// std::isfinite with an early exit; the callers that must name the first
// non-finite entry run their element loop only when this says there is one.
// Never valid under -ffinite-math-only (the project never uses it).
#pragma once

#include <cstddef>

namespace soadyn {

template <typename S>
bool all_finite(const S* x, std::size_t n) {
  constexpr std::size_t kAccumulators = 32 / sizeof(S);  // two AVX vectors
  S acc[kAccumulators] = {};
  std::size_t i = 0;
  for (; i + kAccumulators <= n; i += kAccumulators)
    for (std::size_t k = 0; k < kAccumulators; ++k) acc[k] += x[i + k] * S(0);
  for (; i < n; ++i) acc[0] += x[i] * S(0);
  S sum = 0;
  for (const S a : acc) sum += a;
  return sum == 0;
}

}  // namespace soadyn
