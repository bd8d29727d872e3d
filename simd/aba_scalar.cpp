// The ABA kernel for the baseline target, one lane (plain S): SOADYN_ISA=scalar.
#define SOADYN_SIMD_NS isa_scalar

#include "simd/isa_entries.hpp"
#include "simd/kernels/aba_kernel.hpp"

namespace soadyn::simd::detail {

template <typename S>
AlgoKernels<S> aba_scalar() {
  return {1, &isa_scalar::aba_lanes<S>, &isa_scalar::aba_lanes<S>};
}

template AlgoKernels<float> aba_scalar();
template AlgoKernels<double> aba_scalar();

}  // namespace soadyn::simd::detail
