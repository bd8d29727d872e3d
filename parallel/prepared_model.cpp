#include "parallel/prepared_model.hpp"

#include <mutex>
#include <vector>

#include "parallel/derivative_scratch.hpp"
#include "simd/batch_dynamics.hpp"
#include "simd/batch_model.hpp"

namespace soadyn {

template <typename S>
struct PreparedModel::Borrowed<S>::Pool {
  std::mutex mutex;
  std::vector<std::unique_ptr<simd::BatchWorkspace<S>>> idle;
};

template <typename S>
PreparedModel::Borrowed<S>::Borrowed(std::shared_ptr<Pool> pool,
                                     std::unique_ptr<simd::BatchWorkspace<S>> ws)
    : pool_(std::move(pool)), ws_(std::move(ws)) {}

template <typename S>
PreparedModel::Borrowed<S>::Borrowed(Borrowed&&) noexcept = default;

template <typename S>
PreparedModel::Borrowed<S>::Borrowed::~Borrowed() {
  if (!ws_) return;
  const std::lock_guard<std::mutex> lock(pool_->mutex);
  pool_->idle.push_back(std::move(ws_));
}

template <typename S>
PreparedModel::Borrowed<S> PreparedModel::borrow(
    const std::shared_ptr<typename Borrowed<S>::Pool>& pool, const simd::BatchModel<S>& kernels) {
  {
    const std::lock_guard<std::mutex> lock(pool->mutex);
    if (!pool->idle.empty()) {
      std::unique_ptr<simd::BatchWorkspace<S>> ws = std::move(pool->idle.back());
      pool->idle.pop_back();
      return {pool, std::move(ws)};
    }
  }
  // staged rows for every kernel family
  return {pool,
          std::make_unique<simd::BatchWorkspace<S>>(kernels, simd::crba_staged_rows(kernels))};
}

PreparedModel::PreparedModel(const Chain<double>& chain)
    : chain_(std::make_shared<const Chain<double>>(chain)),
      chain_f32_(std::make_shared<const Chain<float>>(chain.cast<float>())),
      kernels_f64_(std::make_shared<const simd::BatchModel<double>>(chain)),
      kernels_f32_(std::make_shared<const simd::BatchModel<float>>(chain)),
      pool_f64_(std::make_shared<Borrowed<double>::Pool>()),
      pool_f32_(std::make_shared<Borrowed<float>::Pool>()),
      derivative_scratch_f64_(std::make_shared<DerivativeScratchPool<double>>()),
      derivative_scratch_f32_(std::make_shared<DerivativeScratchPool<float>>()) {}

template <>
const std::shared_ptr<const Chain<double>>& PreparedModel::chain_in<double>() const {
  return chain_;
}
template <>
const std::shared_ptr<const Chain<float>>& PreparedModel::chain_in<float>() const {
  return chain_f32_;
}
template <>
const simd::BatchModel<double>& PreparedModel::kernels<double>() const {
  return *kernels_f64_;
}
template <>
const simd::BatchModel<float>& PreparedModel::kernels<float>() const {
  return *kernels_f32_;
}
template <>
PreparedModel::Borrowed<double> PreparedModel::borrow_workspace<double>() const {
  return borrow<double>(pool_f64_, *kernels_f64_);
}
template <>
PreparedModel::Borrowed<float> PreparedModel::borrow_workspace<float>() const {
  return borrow<float>(pool_f32_, *kernels_f32_);
}

template <>
DerivativeScratchPool<double>& PreparedModel::derivative_scratch<double>() const {
  return *derivative_scratch_f64_;
}
template <>
DerivativeScratchPool<float>& PreparedModel::derivative_scratch<float>() const {
  return *derivative_scratch_f32_;
}

template class PreparedModel::Borrowed<double>;
template class PreparedModel::Borrowed<float>;

}  // namespace soadyn
