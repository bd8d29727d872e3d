// Instruction sets the SIMD kernels are built for, and the one in use.
//
// Each ISA has its own translation units (simd/<algo>_<isa>.cpp) compiled
// with that ISA's flags only; the rest of soadyn is built for the baseline
// target. At run time the kernels of one ISA are picked from an explicit
// list: the environment variable SOADYN_ISA=avx512|avx2|sse2|scalar forces
// one (an error if this CPU or build lacks it); otherwise the best the CPU
// supports is used.
#pragma once

#include <string_view>
#include <vector>

namespace soadyn::simd {

enum class Isa {
  kScalar,  // one lane, plain C++ (baseline flags)
  kSse2,    // 2 doubles / 4 floats per lane
  kAvx2,    // AVX2 + FMA: 4 doubles / 8 floats
  kAvx512,  // AVX-512 F, CD, DQ, BW, VL + FMA: 8 doubles / 16 floats
};

std::string_view isa_name(Isa isa);
// Throws InputError listing the names for an unknown name.
Isa parse_isa(std::string_view name);
// True if this build has kernels for `isa` and this CPU can run them.
bool isa_supported(Isa isa);
// The supported ISAs, best first (scalar always last).
const std::vector<Isa>& supported_isas();
// SOADYN_ISA if set (throws InputError if it names an unknown or unsupported
// ISA), else supported_isas().front(). Read once per process.
Isa active_isa();

// Lanes per vector of `isa` for scalar S (1 for scalar).
template <typename S>
int lane_width(Isa isa);

}  // namespace soadyn::simd
