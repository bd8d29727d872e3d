// The RNEA kernels for SSE2 (the baseline x86-64 flags):
// W lanes of xsimd::batch and one lane of plain S.
#define SOADYN_SIMD_NS isa_sse2
#define xsimd soadyn_xsimd_sse2
#include "simd/kernels/xsimd_unit.hpp"

#include "simd/isa_entries.hpp"
#include "simd/kernels/rnea_kernel.hpp"

namespace soadyn::simd::detail {

template <typename S>
AlgoKernels<S> rnea_sse2() {
  using Lanes = xsimd::batch<S, xsimd::sse2>;
  return {isa_sse2::kLaneWidth<Lanes>, &isa_sse2::rnea_lanes<Lanes>, &isa_sse2::rnea_lanes<S>};
}

template AlgoKernels<float> rnea_sse2();
template AlgoKernels<double> rnea_sse2();

}  // namespace soadyn::simd::detail
