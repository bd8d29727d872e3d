// A model prepared once for batch calls: the chain, its cast to float and the
// SIMD kernels' constant tables in both precisions (simd/batch_model.hpp),
// derived at construction so that no batch call pays for them (one Panda
// state through batch_forward_dynamics costs the kernel, not the set-up).
// Immutable and cheap to copy (shared parts); any number of threads may use
// one at once. The Python Model keeps one; the CLI makes one per model.
//
// It also keeps two pools (parallel/object_pool.hpp): kernel workspaces for
// one-state calls (borrow_workspace), so repeated one-state calls allocate
// nothing after the first (parallel/batch_eval.hpp), and the batched
// derivatives' per-thread scratch (derivative_scratch: the SoA tiles and
// kernel workspace of parallel/derivative_scratch.hpp), so repeated
// batch_fd_derivatives / batch_id_derivatives calls allocate only their
// bookkeeping. The pools are the only mutable part, each behind its mutex;
// copies share them.
#pragma once

#include <memory>

#include "core/chain.hpp"
#include "parallel/object_pool.hpp"

namespace soadyn {

namespace simd {
template <typename S>
class BatchModel;
template <typename S>
class BatchWorkspace;
}  // namespace simd
template <typename S>
class DerivativeScratch;

class PreparedModel {
 public:
  explicit PreparedModel(const Chain<double>& chain);

  const Chain<double>& chain() const { return *chain_; }
  // The chain in precision S (float or double), for the reference paths.
  template <typename S>
  const std::shared_ptr<const Chain<S>>& chain_in() const;
  // The SIMD kernels' table in precision S.
  template <typename S>
  const simd::BatchModel<S>& kernels() const;

  // A workspace for this model's kernels (every family, one call at a time)
  // for as long as the lease lives; back to the pool when it ends.
  template <typename S>
  using Borrowed = typename ObjectPool<simd::BatchWorkspace<S>>::Lease;
  template <typename S>
  Borrowed<S> borrow_workspace() const;

  // The pool of this model's batched-derivative scratch in precision S.
  template <typename S>
  ObjectPool<DerivativeScratch<S>>& derivative_scratch() const;

 private:
  std::shared_ptr<const Chain<double>> chain_;
  std::shared_ptr<const Chain<float>> chain_f32_;
  std::shared_ptr<const simd::BatchModel<double>> kernels_f64_;
  std::shared_ptr<const simd::BatchModel<float>> kernels_f32_;
  std::shared_ptr<ObjectPool<simd::BatchWorkspace<double>>> workspaces_f64_;
  std::shared_ptr<ObjectPool<simd::BatchWorkspace<float>>> workspaces_f32_;
  std::shared_ptr<ObjectPool<DerivativeScratch<double>>> derivative_scratch_f64_;
  std::shared_ptr<ObjectPool<DerivativeScratch<float>>> derivative_scratch_f32_;
};

template <>
const std::shared_ptr<const Chain<double>>& PreparedModel::chain_in<double>() const;
template <>
const std::shared_ptr<const Chain<float>>& PreparedModel::chain_in<float>() const;
template <>
const simd::BatchModel<double>& PreparedModel::kernels<double>() const;
template <>
const simd::BatchModel<float>& PreparedModel::kernels<float>() const;
template <>
PreparedModel::Borrowed<double> PreparedModel::borrow_workspace<double>() const;
template <>
PreparedModel::Borrowed<float> PreparedModel::borrow_workspace<float>() const;
template <>
ObjectPool<DerivativeScratch<double>>& PreparedModel::derivative_scratch<double>() const;
template <>
ObjectPool<DerivativeScratch<float>>& PreparedModel::derivative_scratch<float>() const;

}  // namespace soadyn
