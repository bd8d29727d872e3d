// The kernel families. simd/CMakeLists.txt reads the enumerators below and
// compiles simd/kernels/<name>_kernel.hpp (its <name>_lanes) once per ISA,
// each in its own translation unit generated from simd/kernel_unit.cpp.in: a
// new family is its kernel header and one line here (simd/README.md).
#pragma once

namespace soadyn::simd {

enum class KernelFamily {
  kAba,        // kernel aba: β̇ by the AB algorithm (kernels/aba_kernel.hpp)
  kRnea,       // kernel rnea: T by Newton–Euler (kernels/rnea_kernel.hpp)
  kGravity,    // kernel gravity: g(θ) = rnea(θ, 0, 0) at rest (kernels/gravity_kernel.hpp)
  kCrba,       // kernel crba: the mass matrix by composite rigid bodies (kernels/crba_kernel.hpp)
  kFrames,     // kernel frames: world poses and velocities of frames (kernels/frames_kernel.hpp)
  kAbaFrames,  // kernel aba_frames: β̇ by AB and frames (kernels/aba_frames_kernel.hpp)
  kRneaDeriv,  // kernel rnea_deriv: T, ∂T/∂θ, ∂T/∂β, 𝔐 (kernels/rnea_deriv_kernel.hpp)
  kFdDeriv,    // kernel fd_deriv: ∂β̇/∂x, 𝔐⁻¹ by Cholesky (kernels/fd_deriv_kernel.hpp)
};

}  // namespace soadyn::simd
