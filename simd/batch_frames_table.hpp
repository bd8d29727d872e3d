// The constant table of the frames kernel (simd/kernels/frames_kernel.hpp):
// the model's KernelModel plus, per requested frame, its link and its pose in
// that link's kernel frame. Plain aggregates, no code (simd/kernel_model.hpp
// says why). BatchFrames (simd/batch_frames.hpp) derives it.
#pragma once

#include "simd/kernel_model.hpp"

namespace soadyn::simd {

template <typename S>
struct FrameConstants {
  int link;  // storage index of the link it is attached to; −1: the base
  int row;   // its place in the caller's list: rows 7 row … (poses), 6 row … (velocities)
  S R[9];    // its axes in the link's kernel frame (row-major)
  S p[3];    // its origin in the link's kernel frame
};

// Handed to the kernel as its KernelModel (KernelFn's signature): the kernel
// casts back, and only batch_frames calls it, always with this type.
template <typename S>
struct FramesKernelModel : KernelModel<S> {
  int n_frames;
  int last_link;  // the most outboard link a frame sits on: the recursion stops there
  const FrameConstants<S>* frames;  // sorted by link (base first)
  S base_R[9];                      // the kernels' base axes in the world frame (row-major)
};

}  // namespace soadyn::simd
