#include "simd/batch_frames.hpp"

#include <algorithm>
#include <string>
#include <utility>

#include "core/error.hpp"
#include "simd/isa_entries.hpp"

namespace soadyn::simd {

namespace {

template <typename S>
void store(const Mat3<double>& R, S (&out)[9]) {
  for (int r = 0; r < 3; ++r)
    for (int c = 0; c < 3; ++c) out[3 * r + c] = static_cast<S>(R(r, c));
}

}  // namespace

template <typename S>
BatchFrames<S>::BatchFrames(const Chain<double>& chain, const BatchModel<S>& model,
                            std::vector<int> frames)
    : indices_(std::move(frames)) {
  if (chain.n_links() != model.n_links() || chain.nq() != model.nq())
    throw InputError("BatchFrames: the BatchModel was made from another chain");
  const auto& all = chain.frames();
  for (int f : indices_) {
    if (f < 0 || f >= static_cast<int>(all.size()))
      throw InputError("BatchFrames: no frame with index " + std::to_string(f) +
                       " (the model has " + std::to_string(all.size()) + ")");
    const Frame<double>& fr = all[static_cast<std::size_t>(f)];
    // the frame in the kernels' frame of its link: C ᵀ X (x_core = C x_kernel)
    const Mat3<double> Ct = model.kernel_axes(fr.link).transpose();
    FrameConstants<S> c{};
    c.link = fr.link;
    store(Mat3<double>(Ct * fr.X.R), c.R);
    const Vec3<double> p = Ct * fr.X.p;
    for (int k = 0; k < 3; ++k) c.p[k] = static_cast<S>(p[k]);
    frames_.push_back(c);
    last_link_ = std::max(last_link_, fr.link);
  }
  store(model.kernel_axes(-1), base_R_);
  staged_rows_ = model.nq() + model.nv() + 13 * size();
}

template <typename S>
FramesKernelModel<S> BatchFrames<S>::table(const BatchModel<S>& model) const {
  FramesKernelModel<S> t{};
  static_cast<KernelModel<S>&>(t) = model.kernel_model();
  t.n_frames = size();
  t.last_link = last_link_;
  t.frames = frames_.data();
  std::copy(std::begin(base_R_), std::end(base_R_), std::begin(t.base_R));
  return t;
}

template <typename S>
void batch_frames(const BatchModel<S>& model, const BatchFrames<S>& frames, BatchWorkspace<S>& ws,
                  SoaIn<S> q, SoaIn<S> v, SoaOut<S> poses, SoaOut<S> velocities, Isa isa) {
  const std::ptrdiff_t B = q.batch;
  const int F = frames.size();
  check_view(q, model.nq(), B, "q");
  check_view(v, model.nv(), B, "v");
  check_view(poses, 7 * F, B, "poses");
  const bool with_velocities = velocities.data != nullptr;
  if (with_velocities) check_view(velocities, 6 * F, B, "velocities");
  if (B == 0 || F == 0) return;
  ws.require(model, frames.staged_rows(), "batch_frames (frames.staged_rows())");
  KernelCall<S> call{};
  call.in[0] = {q.data, q.stride, model.nq()};
  call.in[1] = {v.data, v.stride, model.nv()};
  call.out[0] = {poses.data, poses.stride, 7 * F};
  call.out[1] = {velocities.data, velocities.stride, with_velocities ? 6 * F : 0};
  call.n_in = 2;
  call.n_out = 2;
  call.count = static_cast<std::size_t>(B);
  call.scratch = ws.scratch();
  call.scratch_bytes = ws.bytes();
  const FramesKernelModel<S> table = frames.table(model);
  detail::kernels<KernelFamily::kFrames, S>(isa).batch(table, call);
}

template class BatchFrames<float>;
template class BatchFrames<double>;
template void batch_frames(const BatchModel<float>&, const BatchFrames<float>&,
                           BatchWorkspace<float>&, SoaIn<float>, SoaIn<float>, SoaOut<float>,
                           SoaOut<float>, Isa);
template void batch_frames(const BatchModel<double>&, const BatchFrames<double>&,
                           BatchWorkspace<double>&, SoaIn<double>, SoaIn<double>, SoaOut<double>,
                           SoaOut<double>, Isa);

}  // namespace soadyn::simd
