#include "parallel/rollout_frames.hpp"

#include <optional>

#include <Eigen/Geometry>

#include "core/kinematics.hpp"
#include "core/workspace.hpp"
#include "simd/batch_frames.hpp"

namespace soadyn {

template <typename S>
struct RolloutFrames<S>::Engine {
  Engine(const PreparedModel& model, const std::vector<int>& frames, int threads, bool use_simd)
      : prepared(model), chain(model.chain_in<S>()), frame_indices(frames) {
    if (frames.empty()) return;  // compute() is never called
    if (use_simd) {
      kernels = &prepared.kernels<S>();
      simd_frames.emplace(prepared.chain(), *kernels, frames);
      for (int t = 0; t < threads; ++t) simd_ws.emplace_back(*kernels, simd_frames->staged_rows());
    } else {
      for (int t = 0; t < threads; ++t) reference.emplace_back(*chain);
    }
  }

  struct Reference {
    explicit Reference(const Chain<S>& m) : ws(m), q(m.nq()), v(m.nv()) {}
    Workspace<S> ws;
    VecX<S> q, v;
  };

  const PreparedModel prepared;  // a copy sharing the tables: keeps *kernels alive
  std::shared_ptr<const Chain<S>> chain;
  std::vector<int> frame_indices;
  const simd::BatchModel<S>* kernels = nullptr;  // prepared's, when on the SIMD kernels
  std::optional<simd::BatchFrames<S>> simd_frames;
  std::vector<simd::BatchWorkspace<S>> simd_ws;
  std::vector<Reference> reference;
};

template <typename S>
RolloutFrames<S>::RolloutFrames(const PreparedModel& model, std::vector<int> frames,
                                std::size_t block_size, int threads, bool use_simd)
    : n_frames_(static_cast<int>(frames.size())),
      block_size_(block_size),
      rows_(static_cast<std::size_t>(threads)),
      engine_(std::make_unique<Engine>(model, frames, threads, use_simd)) {
  for (Rows& r : rows_) {
    r.poses.resize(7 * frames.size() * block_size);
    r.velocities.resize(6 * frames.size() * block_size);
  }
}

template <typename S>
RolloutFrames<S>::~RolloutFrames() = default;
template <typename S>
RolloutFrames<S>::RolloutFrames(RolloutFrames&&) noexcept = default;

template <typename S>
bool RolloutFrames<S>::from_dynamics() const {
  return engine_->kernels != nullptr;
}

template <typename S>
FramesRequest<S> RolloutFrames<S>::request(int thread, bool with_velocities) {
  Engine& e = *engine_;
  Rows& out = rows_[static_cast<std::size_t>(thread)];
  return {*e.simd_frames, e.simd_ws[static_cast<std::size_t>(thread)], out.poses.data(),
          with_velocities ? out.velocities.data() : nullptr};
}

template <typename S>
void RolloutFrames<S>::compute(const S* q, const S* v, int thread, bool with_velocities) {
  Engine& e = *engine_;
  Rows& out = rows_[static_cast<std::size_t>(thread)];
  const auto bs = static_cast<std::ptrdiff_t>(block_size_);
  const Chain<S>& m = *e.chain;
  if (e.kernels) {
    simd::batch_frames(
        *e.kernels, *e.simd_frames, e.simd_ws[static_cast<std::size_t>(thread)],
        simd::SoaConstView<S>{q, m.nq(), bs, bs}, simd::SoaConstView<S>{v, m.nv(), bs, bs},
        simd::SoaView<S>{out.poses.data(), 7 * n_frames_, bs, bs},
        with_velocities ? simd::SoaView<S>{out.velocities.data(), 6 * n_frames_, bs, bs}
                        : simd::SoaView<S>{});
    return;
  }
  // the reference, state by state
  typename Engine::Reference& r = e.reference[static_cast<std::size_t>(thread)];
  for (std::size_t s = 0; s < block_size_; ++s) {
    for (int j = 0; j < m.nq(); ++j) r.q[j] = q[static_cast<std::size_t>(j) * block_size_ + s];
    for (int j = 0; j < m.nv(); ++j) r.v[j] = v[static_cast<std::size_t>(j) * block_size_ + s];
    forward_kinematics(m, r.ws, r.q);
    if (with_velocities) velocities_and_coriolis(m, r.ws, r.q, r.v);
    for (int f = 0; f < n_frames_; ++f) {
      const int index = e.frame_indices[static_cast<std::size_t>(f)];
      const Transform<S> X = frame_pose(m, r.ws, index);
      Eigen::Quaternion<S> quat(X.R);
      quat.normalize();
      if (quat.w() < 0) quat.coeffs() = -quat.coeffs();
      const S pose[7] = {X.p.x(), X.p.y(), X.p.z(), quat.w(), quat.x(), quat.y(), quat.z()};
      for (int k = 0; k < 7; ++k)
        out.poses[(7 * static_cast<std::size_t>(f) + k) * block_size_ + s] = pose[k];
      if (!with_velocities) continue;
      // φ*(frame) V(link): the link's motion at the frame's origin, in its axes
      const Frame<S>& fr = m.frames()[static_cast<std::size_t>(index)];
      const Vec6<S> V = fr.link < 0
                            ? Vec6<S>::Zero()
                            : fr.X.motion_to_child(r.ws.V[static_cast<std::size_t>(fr.link)]);
      for (int k = 0; k < 6; ++k)
        out.velocities[(6 * static_cast<std::size_t>(f) + k) * block_size_ + s] = V[k];
    }
  }
}

template class RolloutFrames<float>;
template class RolloutFrames<double>;

}  // namespace soadyn
