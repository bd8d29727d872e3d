// xsimd for one per-ISA translation unit. The unit first defines the macro
// `xsimd` to a name of its own (e.g. soadyn_xsimd_avx2): xsimd's non-template
// inline helpers (the large-argument sin/cos reduction, …) then get symbols
// private to this ISA, so the linker cannot hand the SSE2 kernels a copy
// compiled for AVX-512 (simd/README.md, "ISA selection").
#pragma once

#ifndef xsimd
#error "#define xsimd soadyn_xsimd_<isa> before including simd/kernels/xsimd_unit.hpp"
#endif

// GCC 12 reports -Wuninitialized inside its own AVX-512 intrinsics (the
// `__Y = __Y` idiom of _mm512_undefined_*, GCC bug 105593).
#if defined(__GNUC__) && !defined(__clang__)
#pragma GCC diagnostic push
#pragma GCC diagnostic ignored "-Wuninitialized"
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"
#include <xsimd/xsimd.hpp>
#pragma GCC diagnostic pop
#else
#include <xsimd/xsimd.hpp>
#endif
