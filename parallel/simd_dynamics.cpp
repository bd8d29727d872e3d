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
    Scratch& s = scratch_[static_cast<std::size_t>(thread)];
    const auto n = static_cast<std::ptrdiff_t>(count);
    const int nq = kernels_.nq(), nv = kernels_.nv();
    if (s.check.size() < count) {
      s.check.resize(count);
      s.redo.resize(count);
    }
    simd::batch_aba(kernels_, s.ws, simd::SoaConstView<S>{q, nq, n, stride},
                    simd::SoaConstView<S>{v, nv, n, stride},
                    simd::SoaConstView<S>{tau, nv, n, stride}, simd::SoaView<S>{qdd, nv, n, stride},
                    simd::SoaView<S>{s.check.data(), 1, n, n}, isa_);
    // A lane is redone when the kernel flagged it or any β̇ is non-finite: one
    // vectorisable pass over the rows (|x| ≤ max is false for NaN and ±∞).
    const S huge = std::numeric_limits<S>::max();
    for (std::size_t k = 0; k < count; ++k) s.redo[k] = s.check[k] > S(0) ? S(0) : S(1);
    for (int j = 0; j < nv; ++j) {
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
