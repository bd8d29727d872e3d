#include "simd/isa.hpp"

#include <array>
#include <cstdlib>
#include <string>

#include "core/error.hpp"
#include "simd/isa_entries.hpp"

namespace soadyn::simd {

namespace {

constexpr std::array<Isa, 4> kAllIsas = {Isa::kAvx512, Isa::kAvx2, Isa::kSse2, Isa::kScalar};

// What this build has kernels for and the CPU (and the OS, which must save
// the wider registers) can run; __builtin_cpu_supports checks both.
bool cpu_runs(Isa isa) {
  if (!detail::isa_built(isa)) return false;
  switch (isa) {
    case Isa::kScalar: return true;
#if SOADYN_SIMD_X86
    case Isa::kSse2: return __builtin_cpu_supports("sse2");
    case Isa::kAvx2: return __builtin_cpu_supports("avx2") && __builtin_cpu_supports("fma");
    case Isa::kAvx512:
      return __builtin_cpu_supports("avx512f") && __builtin_cpu_supports("avx512cd") &&
             __builtin_cpu_supports("avx512dq") && __builtin_cpu_supports("avx512bw") &&
             __builtin_cpu_supports("avx512vl") && __builtin_cpu_supports("fma");
#else
    default: return false;
#endif
  }
  return false;
}

std::string names_of(const std::vector<Isa>& isas) {
  std::string s;
  for (Isa i : isas) s += (s.empty() ? "" : ", ") + std::string(isa_name(i));
  return s;
}

Isa select_isa() {
  const char* forced = std::getenv("SOADYN_ISA");
  if (forced == nullptr || *forced == '\0') return supported_isas().front();
  const Isa isa = parse_isa(forced);
  if (!isa_supported(isa))
    throw InputError("SOADYN_ISA=" + std::string(forced) +
                     ": this CPU or build cannot run it (supported: " + names_of(supported_isas()) +
                     ")");
  return isa;
}

}  // namespace

std::string_view isa_name(Isa isa) {
  switch (isa) {
    case Isa::kScalar: return "scalar";
    case Isa::kSse2: return "sse2";
    case Isa::kAvx2: return "avx2";
    case Isa::kAvx512: return "avx512";
  }
  return "?";
}

Isa parse_isa(std::string_view name) {
  for (Isa isa : kAllIsas)
    if (isa_name(isa) == name) return isa;
  throw InputError("unknown ISA '" + std::string(name) +
                   "' (expected avx512, avx2, sse2 or scalar)");
}

bool isa_supported(Isa isa) {
  static const std::array<bool, 4> supported = [] {
    std::array<bool, 4> s{};
    for (Isa i : kAllIsas) s[static_cast<std::size_t>(i)] = cpu_runs(i);
    return s;
  }();
  return supported[static_cast<std::size_t>(isa)];
}

const std::vector<Isa>& supported_isas() {
  static const std::vector<Isa> isas = [] {
    std::vector<Isa> s;
    for (Isa i : kAllIsas)
      if (isa_supported(i)) s.push_back(i);
    return s;
  }();
  return isas;
}

Isa active_isa() {
  static const Isa isa = select_isa();
  return isa;
}

template <typename S>
int lane_width(Isa isa) {
  return detail::kernels<KernelFamily::kAba, S>(isa).width;
}

namespace detail {

void require_supported(Isa isa) {
  if (!isa_supported(isa))
    throw InputError("ISA " + std::string(isa_name(isa)) +
                     " is not supported here (supported: " + names_of(supported_isas()) + ")");
}

}  // namespace detail

template int lane_width<float>(Isa);
template int lane_width<double>(Isa);

}  // namespace soadyn::simd
