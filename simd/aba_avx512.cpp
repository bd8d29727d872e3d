// The ABA kernels for AVX-512
// (this unit alone is compiled with -mavx512f -mavx512cd -mavx512dq -mavx512bw -mavx512vl -mfma):
// W lanes of xsimd::batch and one lane of plain S.
#define SOADYN_SIMD_NS isa_avx512
#define xsimd soadyn_xsimd_avx512
#include "simd/kernels/xsimd_unit.hpp"

#include "simd/isa_entries.hpp"
#include "simd/kernels/aba_kernel.hpp"

namespace soadyn::simd::detail {

template <typename S>
AlgoKernels<S> aba_avx512() {
  using Lanes = xsimd::batch<S, xsimd::avx512bw>;
  return {isa_avx512::kLaneWidth<Lanes>, &isa_avx512::aba_lanes<Lanes>, &isa_avx512::aba_lanes<S>};
}

template AlgoKernels<float> aba_avx512();
template AlgoKernels<double> aba_avx512();

}  // namespace soadyn::simd::detail
