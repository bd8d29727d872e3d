#include "parallel/prepared_model.hpp"

#include <memory>

#include "parallel/derivative_scratch.hpp"
#include "simd/batch_dynamics.hpp"
#include "simd/batch_model.hpp"

namespace soadyn {

namespace {

// A workspace with the staged rows of every kernel family.
template <typename S>
PreparedModel::Borrowed<S> borrow(ObjectPool<simd::BatchWorkspace<S>>& pool,
                                  const simd::BatchModel<S>& kernels) {
  return pool.lease([&] {
    return std::make_unique<simd::BatchWorkspace<S>>(kernels, simd::crba_staged_rows(kernels));
  });
}

}  // namespace

PreparedModel::PreparedModel(const Chain<double>& chain)
    : chain_(std::make_shared<const Chain<double>>(chain)),
      chain_f32_(std::make_shared<const Chain<float>>(chain.cast<float>())),
      kernels_f64_(std::make_shared<const simd::BatchModel<double>>(chain)),
      kernels_f32_(std::make_shared<const simd::BatchModel<float>>(chain)),
      workspaces_f64_(std::make_shared<ObjectPool<simd::BatchWorkspace<double>>>()),
      workspaces_f32_(std::make_shared<ObjectPool<simd::BatchWorkspace<float>>>()),
      derivative_scratch_f64_(std::make_shared<ObjectPool<DerivativeScratch<double>>>()),
      derivative_scratch_f32_(std::make_shared<ObjectPool<DerivativeScratch<float>>>()) {}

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
  return borrow(*workspaces_f64_, *kernels_f64_);
}
template <>
PreparedModel::Borrowed<float> PreparedModel::borrow_workspace<float>() const {
  return borrow(*workspaces_f32_, *kernels_f32_);
}

template <>
ObjectPool<DerivativeScratch<double>>& PreparedModel::derivative_scratch<double>() const {
  return *derivative_scratch_f64_;
}
template <>
ObjectPool<DerivativeScratch<float>>& PreparedModel::derivative_scratch<float>() const {
  return *derivative_scratch_f32_;
}

}  // namespace soadyn
