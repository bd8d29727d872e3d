// The solves that turn the derivatives of inverse dynamics into those of
// forward dynamics, on W lanes at once (docs/derivatives.md):
//   ∂β̇/∂θ = −𝔐⁻¹ ∂T/∂θ,  ∂β̇/∂β = −𝔐⁻¹ ∂T/∂β,  ∂β̇/∂T = 𝔐⁻¹,
// at T = ID(θ, β, β̇(θ, β, T)), by a dense Cholesky factorisation 𝔐 = L Lᵀ
// per lane (nv³/6 multiply-adds, nv square roots and divisions) and two
// triangular solves per right-hand side (nv² each; 3 nv right-hand sides).
// Up to kFdDerivFixedNv DOFs the block is compiled for its nv, chosen at run
// time; measured 1.10 k instructions per Panda state in double on AVX2
// (docs/derivatives.md; 4.07 k with the run-time loops). Forming 𝔐⁻¹ first
// and the two products as dense nv × nv products in lanes costs the same
// multiply-adds and measured 1.48 k: the solves stay.
//
// Arguments: in 𝔐, ∂T/∂θ, ∂T/∂β (nv² rows each, row r · nv + c holds entry
// (r, c)); out ∂β̇/∂θ, ∂β̇/∂β, 𝔐⁻¹ (nv² rows each, the same layout; they may
// be the inputs' own rows: each column is read before it is written, and 𝔐
// is copied into the factor first) and one row receiving per lane the
// smallest relative pivot min_j L(j, j)² / 𝔐(j, j) (> 0: 𝔐 positive
// definite to the factorisation and every output of the lane finite; ≤ 0:
// breakdown; NaN: breakdown or some output not finite). Allocates nothing: for nv > kFdDerivFixedNv
// the scratch past the link records and the staged rows holds fd_deriv_slots(nv) lane values (the
// factor and one column), otherwise they are on the stack. Always returns −1.
#pragma once

#include "simd/kernels/driver.hpp"

namespace soadyn::simd::SOADYN_SIMD_NS {

// Lane values of the factor (nv², row-major: L(i, k) below the diagonal,
// 1 / L(j, j) on it) and one column, in the scratch for nv > kFdDerivFixedNv.
inline int fd_deriv_slots(int nv) {
  return nv * nv + nv;
}

// Up to this many DOFs the block is compiled for its nv (loops unrolled, the
// factor and the column in registers and on the stack); larger nv take the
// run-time loops over the scratch.
inline constexpr int kFdDerivFixedNv = 8;

// Solves L Lᵀ x = b in place (forward, then backward substitution), 2 nv²
// operations; b(r) = 0 for r < first (𝔐⁻¹'s unit columns) skips their share.
// NV > 0: nv == NV at compile time.
template <int NV, typename T>
SOADYN_SIMD_INLINE void cholesky_solve(const T* L, int nv_run, int first, T* x) {
  const int nv = NV > 0 ? NV : nv_run;
  for (int r = first; r < nv; ++r) {
    T s = x[r];
    for (int k = first; k < r; ++k) s = s - L[r * nv + k] * x[k];
    x[r] = s * L[r * nv + r];
  }
  for (int r = nv - 1; r >= 0; --r) {
    T s = x[r];
    for (int k = r + 1; k < nv; ++k) s = s - L[k * nv + r] * x[k];
    x[r] = s * L[r * nv + r];
  }
}

// One block of W states, the factor in L (nv² lane values) and the column in
// x (nv); NV > 0: nv == NV at compile time. Always returns −1.
template <int NV, typename T>
SOADYN_SIMD_INLINE int fd_deriv_block(int nv_run, T* L, T* x, const BlockArgs<ScalarOf<T>>& args) {
  const int nv = NV > 0 ? NV : nv_run;
  // The argument rows copied to locals: a store through an output row could
  // otherwise alias `args`, and GCC reloaded its pointers and strides after
  // every store (1.10 k → 0.97 k instructions a Panda state, AVX2).
  const BlockArgs<ScalarOf<T>> io = args;
  // 𝔐 = L Lᵀ (column by column; the pivot ratio of each column)
  T pivot = T(1);
  for (int j = 0; j < nv; ++j) {
    for (int i = j; i < nv; ++i) {
      T s = load_row<T>(io.in[0], i * nv + j);
      for (int k = 0; k < j; ++k) s = s - L[i * nv + k] * L[j * nv + k];
      if (i == j) {
        pivot = LaneOps<T>::min(pivot, s / load_row<T>(io.in[0], j * nv + j));
        L[j * nv + j] = T(1) / LaneOps<T>::sqrt(s);
      } else {
        L[i * nv + j] = s * L[j * nv + j];
      }
    }
  }
  // spread stays 0 while every output is finite (x − x is NaN for ±∞, NaN)
  T spread = T(0);
  const auto store_out = [&spread](const KernelArg<ScalarOf<T>>& arg, int row, const T& value) {
    spread = spread + (value - value);
    store_row<T>(arg, row, value);
  };
  // columns of −𝔐⁻¹ ∂T/∂θ and −𝔐⁻¹ ∂T/∂β
  for (int which = 0; which < 2; ++which) {
    for (int c = 0; c < nv; ++c) {
      for (int r = 0; r < nv; ++r) x[r] = T(0) - load_row<T>(io.in[1 + which], r * nv + c);
      cholesky_solve<NV>(L, nv, 0, x);
      for (int r = 0; r < nv; ++r) store_out(io.out[which], r * nv + c, x[r]);
    }
  }
  // column c of 𝔐⁻¹: L Lᵀ x = e_c
  for (int c = 0; c < nv; ++c) {
    for (int r = 0; r < nv; ++r) x[r] = T(r == c ? 1 : 0);
    cholesky_solve<NV>(L, nv, c, x);
    for (int r = 0; r < nv; ++r) store_out(io.out[2], r * nv + c, x[r]);
  }
  store_row<T>(io.out[3], 0, pivot + spread);
  return -1;
}

// The blocks for a compile-time NV (1 … kFdDerivFixedNv) or, NV = 0, the
// run-time nv with the factor in `scratch`.
template <int NV, typename T>
int fd_deriv_blocks(const KernelModel<ScalarOf<T>>& model, const KernelCall<ScalarOf<T>>& call,
                    T* scratch) {
  if constexpr (NV > 0) {
    return run_blocks<T>(model, call, [](T*, const BlockArgs<ScalarOf<T>>& io) {
      T L[NV * NV], x[NV];
      return fd_deriv_block<NV>(NV, L, x, io);
    });
  } else {
    return run_blocks<T>(model, call, [&](T*, const BlockArgs<ScalarOf<T>>& io) {
      return fd_deriv_block<0>(model.nv, scratch, scratch + model.nv * model.nv, io);
    });
  }
}

// fd_deriv_blocks<model.nv> for nv ≤ NV, else the run-time loops.
template <typename T, int NV = kFdDerivFixedNv>
int fd_deriv_dispatch(const KernelModel<ScalarOf<T>>& model, const KernelCall<ScalarOf<T>>& call,
                      T* scratch) {
  if constexpr (NV == 0) {
    return fd_deriv_blocks<0, T>(model, call, scratch);
  } else {
    return model.nv == NV ? fd_deriv_blocks<NV, T>(model, call, scratch)
                          : fd_deriv_dispatch<T, NV - 1>(model, call, scratch);
  }
}

// The solves over all lanes of `call`; the factor follows the staged rows.
template <typename T>
int fd_deriv_lanes(const KernelModel<ScalarOf<T>>& model, const KernelCall<ScalarOf<T>>& call) {
  int staged_rows = 0;
  for (int a = 0; a < call.n_in; ++a) staged_rows += call.in[a].rows;
  for (int a = 0; a < call.n_out; ++a) staged_rows += call.out[a].rows;
  // one staged row of W scalars is one lane value
  T* scratch = static_cast<T*>(call.scratch) + model.record_slots + staged_rows;
  assert(sizeof(T) * static_cast<std::size_t>(model.record_slots + staged_rows +
                                              fd_deriv_slots(model.nv)) <=
         call.scratch_bytes);
  return fd_deriv_dispatch<T>(model, call, scratch);
}

}  // namespace soadyn::simd::SOADYN_SIMD_NS
