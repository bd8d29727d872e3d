// Shared by the SIMD derivative kernels' tests (rnea_deriv_test.cpp,
// fd_deriv_test.cpp): matrices as row-major rows of double, and the models
// the kernels take — every test model without multi-DOF joints, plus random
// chains of every joint type but the universal one (which the kernels refuse).
#pragma once

#include <string>
#include <vector>

#include "core/random_chain.hpp"
#include "tests/simd/simd_test_util.hpp"

namespace soadyn::simd::test {

template <typename R>
VecX<double> row_major(const MatX<R>& m) {
  const Eigen::Matrix<R, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> r = m;
  return Eigen::Map<const VecX<R>>(r.data(), r.size()).template cast<double>();
}

inline std::vector<NamedModel> derivative_kernel_models() {
  std::vector<NamedModel> m;
  for (const NamedModel& t : test_models())
    if (!has_multi_dof_joints(t)) m.push_back(t);
  for (int n : {2, 7, 32, 128}) {
    RandomChainOptions o;
    o.n_links = n;
    o.seed = 300 + static_cast<std::uint64_t>(n);
    o.types = {JointType::kRevolute,  JointType::kPrismatic, JointType::kCylindrical,
               JointType::kSpherical, JointType::kPlanar,    JointType::kFree};
    m.push_back({"mixed_no_universal" + std::to_string(n), random_chain(o), n});
  }
  return m;
}

}  // namespace soadyn::simd::test
