// BlockDynamics on the batched SIMD kernels (simd/batch_dynamics.hpp). The
// lanes the ABA kernel's accuracy check flags (and any non-finite result) are
// redone state by state on the checked reference, whose verdict stands: its
// β̇ replaces the kernel's, or the state fails with its Failure and NaN.
// Every block goes through the W-lane kernel (a partial one staged), so a
// state gets the same bits whatever batch it is in.
#include <cmath>
#include <limits>
#include <optional>
#include <vector>

#include "core/error.hpp"
#include "parallel/block_dynamics.hpp"
#include "parallel/prepared_model.hpp"
#include "parallel/reference_dynamics.hpp"
#include "simd/batch_dynamics.hpp"
#include "simd/batch_frames.hpp"

namespace soadyn {

namespace {

template <typename S>
class SimdDynamics final : public BlockDynamics<S> {
 public:
  SimdDynamics(const PreparedModel& model, int threads)
      : model_(model), kernels_(model_.kernels<S>()), isa_(simd::active_isa()) {
    for (int t = 0; t < threads; ++t) scratch_.emplace_back(kernels_);
  }

  void forward(const S* q, const S* v, const S* tau, S* qdd, std::size_t count,
               std::ptrdiff_t stride, int thread, StateStatus* status) override {
    Scratch& s = scratch(thread, count);
    const auto n = static_cast<std::ptrdiff_t>(count);
    const int nq = kernels_.nq(), nv = kernels_.nv();
    simd::batch_aba(kernels_, s.ws, simd::SoaConstView<S>{q, nq, n, stride},
                    simd::SoaConstView<S>{v, nv, n, stride},
                    simd::SoaConstView<S>{tau, nv, n, stride}, simd::SoaView<S>{qdd, nv, n, stride},
                    simd::SoaView<S>{s.check.data(), 1, n, n}, isa_);
    redo_flagged(s, q, v, tau, qdd, count, stride, status);
  }

  // The same β̇ (the frames variant of the AB kernel computes it with the same
  // instructions) and the same redoing, with the frames of its pass.
  bool forward_with_frames(const S* q, const S* v, const S* tau, S* qdd, std::size_t count,
                           std::ptrdiff_t stride, int thread, StateStatus* status,
                           const FramesRequest<S>& request) override {
    Scratch& s = scratch(thread, count);
    const auto n = static_cast<std::ptrdiff_t>(count);
    const int nq = kernels_.nq(), nv = kernels_.nv(), F = request.frames.size();
    simd::batch_aba_frames(
        kernels_, request.frames, request.ws, simd::SoaConstView<S>{q, nq, n, stride},
        simd::SoaConstView<S>{v, nv, n, stride}, simd::SoaConstView<S>{tau, nv, n, stride},
        simd::SoaView<S>{qdd, nv, n, stride}, simd::SoaView<S>{s.check.data(), 1, n, n},
        simd::SoaView<S>{request.poses, 7 * F, n, stride},
        request.velocities ? simd::SoaView<S>{request.velocities, 6 * F, n, stride}
                           : simd::SoaView<S>{},
        isa_);
    redo_flagged(s, q, v, tau, qdd, count, stride, status);
    return true;
  }

  // g(q) = rnea(q, 0, 0) by the gravity kernel (simd/kernels/gravity_kernel.hpp).
  void gravity(const S* q, S* g, std::size_t count, std::ptrdiff_t stride, int thread) override {
    Scratch& s = scratch_[static_cast<std::size_t>(thread)];
    const auto n = static_cast<std::ptrdiff_t>(count);
    simd::batch_gravity(kernels_, s.ws, simd::SoaConstView<S>{q, kernels_.nq(), n, stride},
                        simd::SoaView<S>{g, kernels_.nv(), n, stride}, isa_);
  }

  const char* name() const override { return simd::isa_name(isa_).data(); }

 private:
  struct Scratch {
    explicit Scratch(const simd::BatchModel<S>& m) : ws(m) {}
    simd::BatchWorkspace<S> ws;
    std::vector<S> check, redo;                    // redo: 1 for a lane the reference redoes
    std::optional<CheckedReference<S>> reference;  // made for the first flagged state
  };

  Scratch& scratch(int thread, std::size_t count) {
    Scratch& s = scratch_[static_cast<std::size_t>(thread)];
    if (s.check.size() < count) {
      s.check.resize(count);
      s.redo.resize(count);
    }
    return s;
  }

  // After the kernel: β̇ of the lanes it flagged, or that came out non-finite,
  // from the checked reference; status (when given) of every lane.
  void redo_flagged(Scratch& s, const S* q, const S* v, const S* tau, S* qdd, std::size_t count,
                    std::ptrdiff_t stride, StateStatus* status) {
    // A lane is redone when the kernel flagged it or any β̇ is non-finite: one
    // vectorisable pass over the rows (|x| ≤ max is false for NaN and ±∞).
    const S huge = std::numeric_limits<S>::max();
    for (std::size_t k = 0; k < count; ++k) s.redo[k] = s.check[k] > S(0) ? S(0) : S(1);
    for (int j = 0; j < kernels_.nv(); ++j) {
      const S* row = qdd + j * stride;
      for (std::size_t k = 0; k < count; ++k)
        s.redo[k] = std::abs(row[k]) <= huge ? s.redo[k] : S(1);
    }
    for (std::size_t k = 0; k < count; ++k) {
      if (s.redo[k] != S(0)) {
        StateStatus st = reference(s).forward(FdMethod::kAba, q, v, tau, qdd, k, stride);
        if (status) status[k] = std::move(st);
      } else if (status && (!status[k].ok() || status[k].link != -1 || !status[k].detail.empty())) {
        status[k] = StateStatus{};  // (an ok status is left as it is: no string work per lane)
      }
    }
  }

  CheckedReference<S>& reference(Scratch& s) {
    if (!s.reference) s.reference.emplace(*model_.chain_in<S>());
    return *s.reference;
  }

  const PreparedModel model_;
  const simd::BatchModel<S>& kernels_;
  const simd::Isa isa_;
  std::vector<Scratch> scratch_;
};

}  // namespace

template <typename S>
std::unique_ptr<BlockDynamics<S>> make_block_dynamics(const PreparedModel& model, int threads,
                                                      bool use_simd) {
  if (use_simd) return std::make_unique<SimdDynamics<S>>(model, threads);
  return make_reference_dynamics<S>(model.chain_in<S>(), threads);
}

template <typename S>
std::unique_ptr<BlockDynamics<S>> make_block_dynamics(const Chain<double>& model, int threads,
                                                      bool use_simd) {
  return make_block_dynamics<S>(PreparedModel(model), threads, use_simd);
}

template std::unique_ptr<BlockDynamics<float>> make_block_dynamics(const PreparedModel&, int, bool);
template std::unique_ptr<BlockDynamics<double>> make_block_dynamics(const PreparedModel&, int,
                                                                    bool);
template std::unique_ptr<BlockDynamics<float>> make_block_dynamics(const Chain<double>&, int, bool);
template std::unique_ptr<BlockDynamics<double>> make_block_dynamics(const Chain<double>&, int,
                                                                    bool);

}  // namespace soadyn
