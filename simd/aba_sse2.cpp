// The ABA kernels for SSE2 (the baseline x86-64 flags):
// W lanes of xsimd::batch and one lane of plain S.
#define SOADYN_SIMD_NS isa_sse2
#define xsimd soadyn_xsimd_sse2
#include "simd/kernels/xsimd_unit.hpp"

#include "simd/isa_entries.hpp"
#include "simd/kernels/aba_kernel.hpp"

namespace soadyn::simd::detail {

template <typename S>
AlgoKernels<S> aba_sse2() {
  using Lanes = xsimd::batch<S, xsimd::sse2>;
  return {isa_sse2::kLaneWidth<Lanes>, &isa_sse2::aba_lanes<Lanes>, &isa_sse2::aba_lanes<S>};
}

template AlgoKernels<float> aba_sse2();
template AlgoKernels<double> aba_sse2();

}  // namespace soadyn::simd::detail
