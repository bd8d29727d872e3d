#include "parallel/block_dynamics.hpp"

namespace soadyn {

template <typename S>
std::unique_ptr<BlockDynamics<S>> make_block_dynamics(const Chain<S>& model, int threads, bool use_simd) {
  (void)use_simd;  // the SIMD path joins here when simd/ provides a BlockDynamics
  return make_reference_dynamics(model, threads);
}

template std::unique_ptr<BlockDynamics<float>> make_block_dynamics(const Chain<float>&, int, bool);
template std::unique_ptr<BlockDynamics<double>> make_block_dynamics(const Chain<double>&, int, bool);

}  // namespace soadyn
