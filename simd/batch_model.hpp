// The constant table the SIMD kernels read, precomputed once per model.
//
// BatchModel<S> (S = double or float) is built from a Chain<double>; every
// constant is computed in double and rounded to S once. It re-expresses the
// chain in frames that make the kernels cheap (the outputs β̇ and T are joint
// coordinates, so they do not depend on this choice):
//
//  * each link frame is rotated about its joint origin so that the axis of a
//    revolute, prismatic or cylindrical joint (the second axis of a universal
//    joint) is z: H*(k) = e_z or [0; e_z];
//  * the tree rotation into such a link is factored as Rz(α) Rx(β) Rz(γ);
//    Rz(α) is moved into the parent's frame (the parent's joint angle gains
//    the offset α, or gravity is rotated for the first link), and Rz(γ) into
//    the link's own joint angle. A revolute or prismatic link whose parent
//    allows this is "fast": φ(k+1, k) is R = Rx(β) Rz(θ + offset) with a
//    constant offset p, applied as two plane rotations;
//  * spherical, planar and free joints keep their frames (their velocity
//    coordinates are components in the child frame) and, with the links
//    after them, use the general path (full rotation, dense H*(k)), whose
//    joint motion is core/joint_motion.hpp's on lanes.
//
// It also holds the constants of the kernels' accuracy check (kernel_model.hpp
// LinkConstants, simd/README.md "Accuracy check").
//
// A BatchModel is immutable and may be shared by threads; each thread needs
// its own BatchWorkspace (simd/batch_dynamics.hpp).
#pragma once

#include <cstddef>
#include <string>
#include <vector>

#include "core/chain.hpp"
#include "simd/kernel_model.hpp"

namespace soadyn::simd {

// The kernels flag a lane when (their lower bound on λmin D(k)) <
// kKernelCheckSafety · 1e3 ε(S) · (their upper bound on λmax(H R H*)):
// conservative against the reference's test λmin(D) < 1e3 ε(S) λmax(H R H*)
// (core/fd_status.hpp) as long as the kernel's D(k) and the reference's differ
// by less than a factor 2. Near the threshold their relative difference is
// about their rounding error, C 𝔑 ε / ρ ≈ 0.7 𝔑 · 1e-3 (docs/accuracy.md's
// error model): below 2 for 𝔑 up to ~1000.
inline constexpr double kKernelCheckSafety = 2;

template <typename S>
class BatchModel {
 public:
  explicit BatchModel(const Chain<double>& chain);

  const std::string& name() const { return name_; }
  int n_links() const { return static_cast<int>(links_.size()); }
  int nq() const { return nq_; }
  int nv() const { return nv_; }
  // Number of links on the fast path (1-DOF joint, Rx(β) Rz(θ) transform).
  int fast_links() const;

  // The table handed to the kernels (points into this model).
  KernelModel<S> kernel_model() const;
  // Bytes of scratch one kernel call needs for its link records, for any lane
  // width up to 64 bytes (the staged rows of a partial block come after them,
  // simd/batch_dynamics.hpp BatchWorkspace).
  std::size_t record_bytes() const;
  // Names used in error messages.
  const std::string& joint_name(int link) const {
    return joint_names_[static_cast<std::size_t>(link)];
  }
  const std::string& link_name(int link) const {
    return link_names_[static_cast<std::size_t>(link)];
  }
  // The kernels' axes of link `link` in core's link frame, C = A Rz(α) above
  // (x_core = C x_kernel; the origin is the same); link −1: the kernels' base
  // axes in the world frame, Rz(α) of the first link. For frame poses
  // (simd/batch_frames.hpp).
  const Mat3<double>& kernel_axes(int link) const {
    return axes_[static_cast<std::size_t>(link + 1)];
  }

 private:
  std::string name_;
  int nq_ = 0;
  int nv_ = 0;
  std::vector<LinkConstants<S>> links_;
  S gravity_[3] = {0, 0, 0};
  int record_slots_ = 0;
  std::vector<std::string> joint_names_, link_names_;
  std::vector<Mat3<double>> axes_;  // kernel_axes(i) at i + 1
};

extern template class BatchModel<float>;
extern template class BatchModel<double>;

}  // namespace soadyn::simd
