// The AB kernel's frames variant on W lanes at once: β̇ and the accuracy check
// exactly as the AB kernel (kernels/aba_kernel.hpp: the same instructions for
// β̇, so the same bits), plus the world poses and spatial velocities of the
// requested frames, read off its first base-to-tip pass — the link transforms
// φ(k+1, k) (cos θ, sin θ in the records) and the velocities V(k) of Eq. 17a
// that the dynamics compute anyway — by a FramesPass (kernels/frames_kernel.hpp).
// What the frames add per fast revolute link is the pose composition (≈ 35
// lane operations); per frame the quaternion (≈ 110). Allocates nothing.
//
// Arguments: in q (nq rows), v (nv), τ (nv); out β̇ (nv), the check (1 row, or
// data null), poses (7 rows per frame) and velocities (6 rows per frame, or
// data null), layouts as the frames kernel's. The table is a FramesKernelModel.
#pragma once

#include "simd/kernels/aba_kernel.hpp"
#include "simd/kernels/frames_kernel.hpp"

namespace soadyn::simd::SOADYN_SIMD_NS {

// β̇ and the frames over all lanes of `call`; `model` is a FramesKernelModel
// (batch_aba_frames passes nothing else). Returns the AB kernel's flag.
template <typename T>
int aba_frames_lanes(const KernelModel<ScalarOf<T>>& model, const KernelCall<ScalarOf<T>>& call) {
  const auto& table = static_cast<const FramesKernelModel<ScalarOf<T>>&>(model);
  FramesPass<T> pass(table);
  return run_blocks<T>(model, call, [&](T* records, const BlockArgs<ScalarOf<T>>& io) {
    return aba_block<T>(model, records, io, pass.start(io.out[2], io.out[3]));
  });
}

}  // namespace soadyn::simd::SOADYN_SIMD_NS
