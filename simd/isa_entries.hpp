// Internal: the kernels each per-ISA translation unit exports and the table
// that maps an Isa to them. Declarations of plain aggregates and templates
// only (see simd/README.md on the ODR): each generated unit
// (simd/kernel_unit.cpp.in) defines isa_kernels for its family and ISA.
#pragma once

#include <array>

#include "simd/isa.hpp"
#include "simd/kernel_families.hpp"
#include "simd/kernel_model.hpp"

namespace soadyn::simd::detail {

// A family's kernels for one ISA: W lanes per vector, the W-lane batch
// kernel and the one-lane kernel (plain S) compiled with the same flags.
template <typename S>
struct AlgoKernels {
  int width;
  KernelFn<S> batch;
  KernelFn<S> single;
};

// Defined in the generated unit of family F and ISA I, for S = float, double.
template <KernelFamily F, Isa I, typename S>
AlgoKernels<S> isa_kernels();

// Whether this build compiled kernels for `isa` (simd/CMakeLists.txt,
// SOADYN_SIMD_ISAS); the scalar kernels always are.
constexpr bool isa_built(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return true;
#ifdef SOADYN_SIMD_BUILT_SSE2
    case Isa::kSse2: return true;
#endif
#ifdef SOADYN_SIMD_BUILT_AVX2
    case Isa::kAvx2: return true;
#endif
#ifdef SOADYN_SIMD_BUILT_AVX512
    case Isa::kAvx512: return true;
#endif
    default: return false;
  }
}

// isa_kernels of a built ISA; an empty entry (never dispatched to:
// require_supported refuses the ISA) for one this build left out.
template <KernelFamily F, Isa I, typename S>
AlgoKernels<S> built_kernels() {
  if constexpr (isa_built(I)) {
    return isa_kernels<F, I, S>();
  } else {
    return {0, nullptr, nullptr};
  }
}

// Throws InputError naming the supported ISAs unless `isa` is one (simd/isa.cpp).
void require_supported(Isa isa);

// The kernels of family F for `isa`; throws InputError if it is not supported here.
template <KernelFamily F, typename S>
const AlgoKernels<S>& kernels(Isa isa) {
  static const std::array<AlgoKernels<S>, 4> table = {
      built_kernels<F, Isa::kScalar, S>(),
      built_kernels<F, Isa::kSse2, S>(),
      built_kernels<F, Isa::kAvx2, S>(),
      built_kernels<F, Isa::kAvx512, S>(),
  };
  require_supported(isa);
  return table[static_cast<std::size_t>(isa)];
}

}  // namespace soadyn::simd::detail
