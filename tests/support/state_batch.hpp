// A batch of random start states, batch-first as the rollout entry points
// (parallel/rollout.hpp) take them: state i is random_state(model, seed + i,
// speed) of core/random_chain.hpp.
#pragma once

#include <cstdint>
#include <vector>

#include "core/chain.hpp"
#include "core/random_chain.hpp"

namespace soadyn::test {

struct StateBatch {
  std::vector<double> q, v;  // B × nq and B × nv, row-major
};

inline StateBatch random_state_batch(const Chain<double>& m, int B, std::uint64_t seed,
                                     double speed) {
  StateBatch b;
  for (int i = 0; i < B; ++i) {
    const RandomState s = random_state(m, seed + static_cast<std::uint64_t>(i), speed);
    b.q.insert(b.q.end(), s.q.data(), s.q.data() + m.nq());
    b.v.insert(b.v.end(), s.v.data(), s.v.data() + m.nv());
  }
  return b;
}

}  // namespace soadyn::test
