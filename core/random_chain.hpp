// A seeded generator of random serial chains for tests and benchmarks.
// The same (options, seed) gives the same chain on every platform.
#pragma once

#include <cstdint>
#include <vector>

#include "core/chain.hpp"

namespace soadyn {

struct RandomChainOptions {
  int n_links = 7;
  std::uint64_t seed = 1;
  // Joint types drawn uniformly for each link.
  std::vector<JointType> types = {JointType::kRevolute};
  // Link masses are drawn log-uniformly in [mass_min, mass_max] (kg); link
  // offsets uniformly in [length_min, length_max] (m).
  double mass_min = 0.5;
  double mass_max = 2.0;
  double length_min = 0.1;
  double length_max = 0.5;
};

Chain<double> random_chain(const RandomChainOptions& options);

// A random state of `model`: q with unit quaternions, v and a third vector
// (τ or β̇) with entries in [−1, 1]·scale.
struct RandomState {
  VecX<double> q, v, u;
};
RandomState random_state(const Chain<double>& model, std::uint64_t seed, double scale = 1.0);

}  // namespace soadyn
