// The frames kernel on W lanes at once: the world pose (position and unit
// quaternion) and the spatial velocity of each requested frame, from a
// base-to-tip pass of the link transforms φ(k+1, k) and velocities
// V(k) = φ*(k+1, k) V(k+1) + H*(k) β(k) (Eq. 17a) that the dynamics kernels
// run, with the same link steps (kernels/link_kernel.hpp), up to the most
// outboard link a frame sits on; the poses by a FramesPass (below), which the
// AB kernel's frames variant (kernels/aba_frames_kernel.hpp) shares.
// Storage index i = paper k = n − i.
//
// Arguments: in q (nq rows), v (nv); out poses (7 rows per frame: x, y, z,
// then the quaternion w, x, y, z with w ≥ 0), velocities (6 rows per frame:
// [ω; v] in the frame's own axes, v of its origin; not computed when the
// output's data is null). Per fast revolute link ≈ 60 lane operations plus
// one sin/cos; per frame ≈ 110 more (its pose, the quaternion with one
// square root and two divisions). Allocates nothing.
#pragma once

#include "simd/batch_frames_table.hpp"
#include "simd/kernels/driver.hpp"
#include "simd/kernels/link_kernel.hpp"

namespace soadyn::simd::SOADYN_SIMD_NS {

// Lane-wise c > 0 ? a : b. Any lane type: lane by lane through memory (the
// emulated lanes and plain S); xsimd batches: one blend.
template <typename T>
struct LaneSelect {
  static T positive(const T& c, const T& a, const T& b) {
    constexpr int W = kLaneWidth<T>;
    ScalarOf<T> cc[W], aa[W], bb[W];
    LaneOps<T>::store(cc, c);
    LaneOps<T>::store(aa, a);
    LaneOps<T>::store(bb, b);
    for (int k = 0; k < W; ++k) aa[k] = cc[k] > 0 ? aa[k] : bb[k];
    return LaneOps<T>::load(aa);
  }
};

#ifdef XSIMD_VERSION_MAJOR
template <typename S, typename A>
struct LaneSelect<xsimd::batch<S, A>> {
  using B = xsimd::batch<S, A>;
  static B positive(const B& c, const B& a, const B& b) { return xsimd::select(c > B(S(0)), a, b); }
};
#endif

template <typename T>
SOADYN_SIMD_INLINE Mat3T<T> broadcast(const ScalarOf<T> (&m)[9]) {
  Mat3T<T> R;
  SOADYN_SIMD_UNROLL
  for (int r = 0; r < 3; ++r) SOADYN_SIMD_UNROLL
  for (int c = 0; c < 3; ++c) R.m[r][c] = T(m[3 * r + c]);
  return R;
}

// The unit quaternion (w, x, y, z), w ≥ 0, of a rotation matrix, by
// Shepperd's method: of 4w², 4x², 4y², 4z² (from the trace and the diagonal)
// the largest gives its component by a square root, the other three come
// from the off-diagonal sums and differences divided by it, so no component
// is taken from the square root of a small number. Normalised at the end.
template <typename T>
SOADYN_SIMD_INLINE void rotation_to_quaternion(const Mat3T<T>& R, T (&quat)[4]) {
  using Sel = LaneSelect<T>;
  const auto& m = R.m;
  const T one(1);
  const T t[4] = {one + m[0][0] + m[1][1] + m[2][2], one + m[0][0] - m[1][1] - m[2][2],
                  one - m[0][0] + m[1][1] - m[2][2], one - m[0][0] - m[1][1] + m[2][2]};
  const T dx = m[2][1] - m[1][2], dy = m[0][2] - m[2][0], dz = m[1][0] - m[0][1];
  const T sxy = m[0][1] + m[1][0], sxz = m[0][2] + m[2][0], syz = m[1][2] + m[2][1];
  // 4 w · (w, x, y, z), 4 x · (…), …: row c when t[c] is the largest
  const T num[4][4] = {
      {t[0], dx, dy, dz}, {dx, t[1], sxy, sxz}, {dy, sxy, t[2], syz}, {dz, sxz, syz, t[3]}};
  T best = t[0];
  T q[4] = {num[0][0], num[0][1], num[0][2], num[0][3]};
  for (int c = 1; c < 4; ++c) {
    const T larger = t[c] - best;
    best = Sel::positive(larger, t[c], best);
    for (int k = 0; k < 4; ++k) q[k] = Sel::positive(larger, num[c][k], q[k]);
  }
  // q = 4 q_c · quat with q_c = √best / 2; scale to unit length and w ≥ 0
  const T norm = LaneOps<T>::sqrt(q[0] * q[0] + q[1] * q[1] + q[2] * q[2] + q[3] * q[3]);
  const T scale = Sel::positive(T(0) - q[0], T(-1), one) / norm;
  for (int k = 0; k < 4; ++k) quat[k] = q[k] * scale;
}

// The world pose of a link frame: x_world = R x + p.
template <typename T>
struct WorldPose {
  Mat3T<T> R;
  Vec3T<T> p;
};

// The child's world pose from its parent's and φ(k+1, k) = X:
//   p ← p + R p(k+1, k),  R ← R R(k+1, k) (row by row: rowᵀ R(k+1, k) = (R(k+1, k)ᵀ row)ᵀ).
template <typename Frame, typename T>
SOADYN_SIMD_INLINE void pose_to_child(const Frame& X, WorldPose<T>& pose) {
  pose.p = pose.p + rotate(pose.R, X.p);
  SOADYN_SIMD_UNROLL
  for (int r = 0; r < 3; ++r) {
    const Vec3T<T> row = X.to_child(Vec3T<T>{{pose.R.m[r][0], pose.R.m[r][1], pose.R.m[r][2]}});
    SOADYN_SIMD_UNROLL
    for (int c = 0; c < 3; ++c) pose.R.m[r][c] = row[c];
  }
}

// The pose of frame F from the world pose of its link.
template <typename T>
SOADYN_SIMD_INLINE void store_pose(const FrameConstants<ScalarOf<T>>& F, const WorldPose<T>& pose,
                                   const KernelArg<ScalarOf<T>>& out) {
  const FullFrame<T> X{broadcast<T>(F.R), broadcast<T>(F.p)};  // the frame in its link
  const Vec3T<T> p = pose.p + rotate(pose.R, X.p);
  T quat[4];
  rotation_to_quaternion(pose.R * X.R, quat);
  for (int k = 0; k < 3; ++k) store_row<T>(out, 7 * F.row + k, p[k]);
  for (int k = 0; k < 4; ++k) store_row<T>(out, 7 * F.row + 3 + k, quat[k]);
}

// The velocity of frame F from its link's velocity V (in the link's frame).
template <typename T>
SOADYN_SIMD_INLINE void store_velocity(const FrameConstants<ScalarOf<T>>& F, const Vec6T<T>& V,
                                       const KernelArg<ScalarOf<T>>& out) {
  // the same motion at the frame's origin, in its axes: φ*(frame) V
  const Vec6T<T> Vf = motion_to_child(FullFrame<T>{broadcast<T>(F.R), broadcast<T>(F.p)}, V);
  for (int k = 0; k < 3; ++k) store_row<T>(out, 6 * F.row + k, Vf.ang[k]);
  for (int k = 0; k < 3; ++k) store_row<T>(out, 6 * F.row + 3 + k, Vf.lin[k]);
}

// The frames of one block from a base-to-tip pass that computes each link's
// transform φ(k+1, k) (into its record) and velocity V(k): at_link stores the
// velocities of the frames on the link as the pass goes (out of line, so
// that the pass it rides on keeps its registers); after the pass, poses()
// carries the world pose from the base along the records' transforms up to
// the most outboard link a frame sits on, storing the frames' poses (a loop
// of its own: carried along the pass, the 12 components of the pose would
// crowd its registers). Used by the frames kernel below and by the AB
// kernel's frames variant (aba_kernel.hpp's `Frames`): the poses are the same
// instructions in both. The frames are sorted by link (BatchFrames).
template <typename T>
struct FramesPass {
  explicit FramesPass(const FramesKernelModel<ScalarOf<T>>& table) : model(table) {}

  // Before each block's pass: its output rows (velocities: data null for none).
  SOADYN_SIMD_INLINE FramesPass& start(const KernelArg<ScalarOf<T>>& poses_out,
                                       const KernelArg<ScalarOf<T>>& velocities_out) {
    poses_rows = poses_out;
    velocities_rows = velocities_out;
    next_velocity = velocities_rows.data == nullptr ? model.n_frames : 0;  // none to store
    velocity_link = next_velocity < model.n_frames ? model.frames[next_velocity].link : kNone;
    at_link(-1, zero_motion<T>());  // V(n+1) = 0
    return *this;
  }

  SOADYN_SIMD_INLINE void at_link(int link, const LinkConstants<ScalarOf<T>>&, T*,
                                  const Vec6T<T>& V) {
    at_link(link, V);
  }
  SOADYN_SIMD_INLINE void at_link(int link, const Vec6T<T>& V) {
    if (link == velocity_link) store_velocities(link, V);
  }

  [[gnu::noinline]] void store_velocities(int link, const Vec6T<T>& V) {
    for (; next_velocity < model.n_frames && model.frames[next_velocity].link == link;
         ++next_velocity)
      store_velocity(model.frames[next_velocity], V, velocities_rows);
    velocity_link = next_velocity < model.n_frames ? model.frames[next_velocity].link : kNone;
  }

  // base-to-tip (paper: k = n … 1): x_world = R x + p of each link frame
  void poses(T* records) {
    const FrameConstants<ScalarOf<T>>* frame = model.frames;
    const FrameConstants<ScalarOf<T>>* const end = frame + model.n_frames;
    const LinkConstants<ScalarOf<T>>* const links = model.links;
    const int last = model.last_link;
    WorldPose<T> pose{broadcast<T>(model.base_R), {{T(0), T(0), T(0)}}};
    for (; frame != end && frame->link < 0; ++frame) store_pose(*frame, pose, poses_rows);
    int next = frame != end ? frame->link : last + 1;  // the next link with a frame
    for (int i = 0; i <= last; ++i) {
      const LinkConstants<ScalarOf<T>>& L = links[i];
      if (L.fast)
        pose_to_child(fast_frame(L, fast_record(records, L)), pose);
      else
        pose_to_child(full_frame(general_record(records, L)), pose);
      if (i != next) continue;
      for (; frame != end && frame->link == i; ++frame) store_pose(*frame, pose, poses_rows);
      next = frame != end ? frame->link : last + 1;
    }
  }

  const FramesKernelModel<ScalarOf<T>>& model;
  KernelArg<ScalarOf<T>> poses_rows{}, velocities_rows{};
  static constexpr int kNone = -2;  // no link
  int next_velocity = 0;            // the first frame whose velocity is still to store
  int velocity_link = kNone;        // its link, or kNone
};

// One block of W states; always returns −1 (nothing to flag). The velocity
// recursion is skipped when the velocity rows are not wanted.
template <typename T>
int frames_block(const FramesKernelModel<ScalarOf<T>>& model, T* records,
                 const BlockArgs<ScalarOf<T>>& io) {
  const bool velocities = io.out[1].data != nullptr;
  FramesPass<T> pass(model);
  pass.start(io.out[0], io.out[1]);
  Vec6T<T> V = zero_motion<T>();  // V(n+1) = 0
  // base-to-tip (paper: k = n … 1)
  for (int i = 0; i <= model.last_link; ++i) {
    const LinkConstants<ScalarOf<T>>& L = model.links[i];
    if (L.fast) {
      FastRecord<T>& rec = fast_record(records, L);
      fast_frame_step(L, rec, load_row<T>(io.in[0], L.iq));
      if (velocities) {
        // V(k) = φ*(k+1, k) V(k+1) + H*(k) β(k), H* = e_z or [0; e_z]
        V = motion_to_child(fast_frame(L, rec), V);
        const T qd = load_row<T>(io.in[1], L.iv);
        if (L.joint == JointType::kRevolute)
          V.ang[2] = V.ang[2] + qd;
        else
          V.lin[2] = V.lin[2] + qd;
      }
    } else {
      GeneralRecord<T>& rec = general_record(records, L);
      general_frame_step<T>(L, rec, io, nullptr);
      if (velocities) {
        V = motion_to_child(full_frame(rec), V);
        for (int r = 0; r < L.nv; ++r) {
          const T beta = load_row<T>(io.in[1], L.iv + r);
          V = V + Vec6T<T>{beta * rec.H[r].ang, beta * rec.H[r].lin};
        }
      }
    }
    pass.at_link(i, L, records, V);
  }
  pass.poses(records);
  return -1;
}

// The frames over all lanes of `call`; `model` is a FramesKernelModel
// (batch_frames passes nothing else).
template <typename T>
int frames_lanes(const KernelModel<ScalarOf<T>>& model, const KernelCall<ScalarOf<T>>& call) {
  const auto& table = static_cast<const FramesKernelModel<ScalarOf<T>>&>(model);
  return run_blocks<T>(model, call, [&](T* records, const BlockArgs<ScalarOf<T>>& io) {
    return frames_block<T>(table, records, io);
  });
}

}  // namespace soadyn::simd::SOADYN_SIMD_NS
