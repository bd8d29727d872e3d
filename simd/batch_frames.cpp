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
    c.row = static_cast<int>(frames_.size());
    store(Mat3<double>(Ct * fr.X.R), c.R);
    const Vec3<double> p = Ct * fr.X.p;
    for (int k = 0; k < 3; ++k) c.p[k] = static_cast<S>(p[k]);
    frames_.push_back(c);
    last_link_ = std::max(last_link_, fr.link);
  }
  // base to tip, as the kernels' pass meets them
  std::stable_sort(
      frames_.begin(), frames_.end(),
      [](const FrameConstants<S>& a, const FrameConstants<S>& b) { return a.link < b.link; });
  store(model.kernel_axes(-1), base_R_);
  staged_rows_ = model.nq() + 3 * model.nv() + 1 + 13 * size();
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

namespace {

// The views of both calls: sizes checked, the KernelCall's frames outputs set.
template <typename S>
void check_frames_views(const BatchModel<S>& model, const BatchFrames<S>& frames, SoaIn<S> q,
                        SoaIn<S> v, SoaOut<S> poses, SoaOut<S> velocities) {
  const std::ptrdiff_t B = q.batch;
  check_view(q, model.nq(), B, "q");
  check_view(v, model.nv(), B, "v");
  check_view(poses, 7 * frames.size(), B, "poses");
  if (velocities.data != nullptr) check_view(velocities, 6 * frames.size(), B, "velocities");
}

template <typename S>
KernelCall<S> frames_call(const BatchModel<S>& model, const BatchFrames<S>& frames,
                          BatchWorkspace<S>& ws, std::size_t count, const char* name) {
  ws.require(model, frames.staged_rows(), name);
  KernelCall<S> call{};
  call.count = count;
  call.scratch = ws.scratch();
  call.scratch_bytes = ws.bytes();
  return call;
}

template <typename S>
KernelArg<S> rows(const SoaView<S>& view, int n) {
  return {view.data, view.stride, view.data ? n : 0};
}

}  // namespace

template <typename S>
void batch_frames(const BatchModel<S>& model, const BatchFrames<S>& frames, BatchWorkspace<S>& ws,
                  SoaIn<S> q, SoaIn<S> v, SoaOut<S> poses, SoaOut<S> velocities, Isa isa) {
  check_frames_views(model, frames, q, v, poses, velocities);
  const int F = frames.size();
  if (q.batch == 0 || F == 0) return;
  KernelCall<S> call = frames_call(model, frames, ws, static_cast<std::size_t>(q.batch),
                                   "batch_frames (frames.staged_rows())");
  call.in[0] = {q.data, q.stride, model.nq()};
  call.in[1] = {v.data, v.stride, model.nv()};
  call.out[0] = rows<S>(poses, 7 * F);
  call.out[1] = rows<S>(velocities, 6 * F);
  call.n_in = 2;
  call.n_out = 2;
  const FramesKernelModel<S> table = frames.table(model);
  detail::kernels<KernelFamily::kFrames, S>(isa).batch(table, call);
}

template <typename S>
void batch_aba_frames(const BatchModel<S>& model, const BatchFrames<S>& frames,
                      BatchWorkspace<S>& ws, SoaIn<S> q, SoaIn<S> v, SoaIn<S> tau, SoaOut<S> qdd,
                      SoaOut<S> check, SoaOut<S> poses, SoaOut<S> velocities, Isa isa) {
  check_frames_views(model, frames, q, v, poses, velocities);
  const std::ptrdiff_t B = q.batch;
  check_view(tau, model.nv(), B, "tau");
  check_view(qdd, model.nv(), B, "qdd");
  check_view(check, 1, B, "check");
  if (B == 0) return;
  KernelCall<S> call = frames_call(model, frames, ws, static_cast<std::size_t>(B),
                                   "batch_aba_frames (frames.staged_rows())");
  const int F = frames.size();
  call.in[0] = {q.data, q.stride, model.nq()};
  call.in[1] = {v.data, v.stride, model.nv()};
  call.in[2] = {tau.data, tau.stride, model.nv()};
  call.out[0] = rows<S>(qdd, model.nv());
  call.out[1] = rows<S>(check, 1);
  call.out[2] = rows<S>(poses, 7 * F);
  call.out[3] = rows<S>(velocities, 6 * F);
  call.n_in = 3;
  call.n_out = 4;
  const FramesKernelModel<S> table = frames.table(model);
  detail::kernels<KernelFamily::kAbaFrames, S>(isa).batch(table, call);
}

template class BatchFrames<float>;
template class BatchFrames<double>;
template void batch_frames(const BatchModel<float>&, const BatchFrames<float>&,
                           BatchWorkspace<float>&, SoaIn<float>, SoaIn<float>, SoaOut<float>,
                           SoaOut<float>, Isa);
template void batch_frames(const BatchModel<double>&, const BatchFrames<double>&,
                           BatchWorkspace<double>&, SoaIn<double>, SoaIn<double>, SoaOut<double>,
                           SoaOut<double>, Isa);
template void batch_aba_frames(const BatchModel<float>&, const BatchFrames<float>&,
                               BatchWorkspace<float>&, SoaIn<float>, SoaIn<float>, SoaIn<float>,
                               SoaOut<float>, SoaOut<float>, SoaOut<float>, SoaOut<float>, Isa);
template void batch_aba_frames(const BatchModel<double>&, const BatchFrames<double>&,
                               BatchWorkspace<double>&, SoaIn<double>, SoaIn<double>, SoaIn<double>,
                               SoaOut<double>, SoaOut<double>, SoaOut<double>, SoaOut<double>, Isa);

}  // namespace soadyn::simd
