// Scratch lane values of the batched ∇ID kernel's records
// (simd/kernels/rnea_deriv_kernel.hpp), shared with the entry points that
// size the scratch (simd/batch_derivatives.cpp). Not ISA-specific.
#pragma once

namespace soadyn::simd {

// Per link: its pose in the base frame (R, p: 12), V, A, f (18), the
// composite inertia R(k) (I, h, m: 10) and the composite B(k) (S, k, g: 12).
inline constexpr int kRneaDerivLinkSlots = 12 + 18 + 10 + 12;

// Per degree of freedom: the world columns J, Ḣ, Ḧ, Γ.
inline constexpr int kRneaDerivColumnSlots = 24;

}  // namespace soadyn::simd
