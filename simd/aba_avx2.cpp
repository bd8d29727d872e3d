// The ABA kernels for AVX2 + FMA
// (this unit alone is compiled with -mavx2 -mfma):
// W lanes of xsimd::batch and one lane of plain S.
#define SOADYN_SIMD_NS isa_avx2
#define xsimd soadyn_xsimd_avx2
#include "simd/kernels/xsimd_unit.hpp"

#include "simd/isa_entries.hpp"
#include "simd/kernels/aba_kernel.hpp"

namespace soadyn::simd::detail {

template <typename S>
AlgoKernels<S> aba_avx2() {
  using Lanes = xsimd::batch<S, xsimd::fma3<xsimd::avx2>>;
  return {isa_avx2::kLaneWidth<Lanes>, &isa_avx2::aba_lanes<Lanes>, &isa_avx2::aba_lanes<S>};
}

template AlgoKernels<float> aba_avx2();
template AlgoKernels<double> aba_avx2();

}  // namespace soadyn::simd::detail
