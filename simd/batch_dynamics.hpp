// Batched forward and inverse dynamics on SIMD lanes: one model, B states.
//
//   BatchModel<S>      constants precomputed once from a Chain<double> (simd/batch_model.hpp)
//   BatchWorkspace<S>  per-thread scratch, sized once; the calls allocate nothing
//   batch_aba          β̇ = 𝔐⁻¹ (T − 𝔆) by the AB algorithm (Eq. 45, 46, 61)
//   batch_rnea         T = 𝔐 β̇ + 𝔆 by Newton–Euler (Eq. 17)
//   batch_gravity      g(θ) = rnea(θ, 0, 0), the gravity torque (Eq. 17 at rest)
//   batch_crba         𝔐 by composite rigid bodies (Eq. 25, 28)
//   aba, rnea, gravity, crba  one state through the one-lane kernel (lowest latency)
//
// S is double or float. Inputs and outputs are SoA views (simd/layout.hpp):
// q has nq rows, v, tau, qdd nv rows, all with the same batch B. Results match
// core/aba.hpp, core/rnea.hpp and core/crba.hpp (same equations, gravity as the base
// acceleration, armature in D(k) and in T) to rounding: the kernels use other
// frames and fused multiply-adds (simd/README.md gives measured bounds).
//
// Unlike core/, inputs are not checked for finiteness: lanes are independent,
// and a NaN in one state's input gives NaN in that state's output only.
// batch_aba's accuracy check (simd/README.md, "Accuracy check") flags the
// lanes whose joint inertias D(k) are not positive or too small against the
// composite inertia to promise the reference's accuracy: given a `check` row
// it receives per lane a margin (> 0: passed; otherwise flagged) and nothing
// throws; without one a flagged lane throws NumericalError naming the joint.
// The batch entry points of parallel/batch_eval.hpp redo flagged lanes on the
// checked reference. Sizes are checked (InputError). `isa` defaults to
// active_isa().
#pragma once

#include <cstddef>
#include <memory>
#include <type_traits>

#include "core/spatial.hpp"
#include "simd/batch_model.hpp"
#include "simd/isa.hpp"
#include "simd/layout.hpp"

namespace soadyn::simd {

// Scratch for one kernel call at a time: the link records and the staged
// rows of a partial block (`staged_rows` W-lane rows; the default covers ABA
// and RNEA, nq + 3 nv + 1; crba_staged_rows(model) covers every family,
// the mass matrix's nq + nv² included), 64-byte aligned.
template <typename S>
class BatchWorkspace {
 public:
  explicit BatchWorkspace(const BatchModel<S>& model, int staged_rows = -1);
  std::size_t bytes() const { return bytes_; }
  void* scratch() { return data_.get(); }
  // InputError naming `call` unless this workspace holds `model`'s records
  // and `staged_rows` staged rows (one staged row: at most 64 bytes of lanes).
  void require(const BatchModel<S>& model, int staged_rows, const char* call) const;
  static constexpr std::size_t kStagedRowBytes = 64;

 private:
  struct AlignedDelete {
    void operator()(std::byte* p) const;
  };
  std::size_t bytes_;
  std::unique_ptr<std::byte[], AlignedDelete> data_;
};

// The staged rows a BatchWorkspace needs for batch_crba and crba (nq + nv²),
// or for any kernel family: nq + max(3 nv + 1, nv²).
template <typename S>
int crba_staged_rows(const BatchModel<S>& model) {
  const int nv = model.nv();
  return model.nq() + (nv * nv > 3 * nv + 1 ? nv * nv : 3 * nv + 1);
}

// View arguments in non-deduced form: S comes from the model, so SoaBatch and
// writable views convert.
template <typename S>
using SoaIn = std::type_identity_t<SoaConstView<S>>;
template <typename S>
using SoaOut = std::type_identity_t<SoaView<S>>;

template <typename S>
void batch_aba(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
               SoaIn<S> tau, SoaOut<S> qdd, Isa isa = active_isa());
// With the per-lane accuracy check into `check` (1 row, the same batch).
template <typename S>
void batch_aba(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
               SoaIn<S> tau, SoaOut<S> qdd, SoaOut<S> check, Isa isa = active_isa());

template <typename S>
void batch_rnea(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v,
                SoaIn<S> qdd, SoaOut<S> tau, Isa isa = active_isa());

// g(θ) = rnea(θ, 0, 0) of each state: q has nq rows, g nv rows. The chain
// at rest has no velocity terms, so the kernel (kernels/gravity_kernel.hpp)
// carries only gravity's acceleration base to tip and the outboard bodies'
// first moments tip to base: a fraction of batch_rnea's work.
template <typename S>
void batch_gravity(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaOut<S> g,
                   Isa isa = active_isa());

// 𝔐 of each state (symmetric, both triangles written, armature on the
// diagonal): row r · nv + c of `mass` (nv² rows) holds 𝔐(r, c). `ws` must
// have been made with crba_staged_rows(model) staged rows (InputError
// otherwise).
template <typename S>
void batch_crba(const BatchModel<S>& model, BatchWorkspace<S>& ws, SoaIn<S> q, SoaOut<S> mass,
                Isa isa = active_isa());

// One state (q: nq, v, tau, qdd: nv) through the one-lane kernel compiled for
// `isa` (the lowest latency; its bits may differ from the W-lane kernel's in
// the last place); throws NumericalError naming the joint if the accuracy
// check flags it.
template <typename S>
void aba(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
         const VecIn<S>& tau, VecOut<S> qdd, Isa isa = active_isa());
// The same with the state's accuracy margin into `check` (> 0: passed), never
// throwing for it.
template <typename S>
void aba(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
         const VecIn<S>& tau, VecOut<S> qdd, S& check, Isa isa = active_isa());

template <typename S>
void rnea(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, const VecIn<S>& v,
          const VecIn<S>& qdd, VecOut<S> tau, Isa isa = active_isa());

template <typename S>
void gravity(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, VecOut<S> g,
             Isa isa = active_isa());

// 𝔐 (nv × nv, column-major as Eigen's; symmetric) of one state q (nq)
// through the one-lane kernel; `ws` as for batch_crba.
template <typename S>
void crba(const BatchModel<S>& model, BatchWorkspace<S>& ws, const VecIn<S>& q, MatOut<S> mass,
          Isa isa = active_isa());

}  // namespace soadyn::simd
