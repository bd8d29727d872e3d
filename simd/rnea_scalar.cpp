// The RNEA kernel for the baseline target, one lane (plain S): SOADYN_ISA=scalar.
#define SOADYN_SIMD_NS isa_scalar

#include "simd/isa_entries.hpp"
#include "simd/kernels/rnea_kernel.hpp"

namespace soadyn::simd::detail {

template <typename S>
AlgoKernels<S> rnea_scalar() {
  return {1, &isa_scalar::rnea_lanes<S>, &isa_scalar::rnea_lanes<S>};
}

template AlgoKernels<float> rnea_scalar();
template AlgoKernels<double> rnea_scalar();

}  // namespace soadyn::simd::detail
