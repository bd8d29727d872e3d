// Models shared by the tests.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "core/chain.hpp"

namespace soadyn::test {

// Path of a model bundled in models/ (e.g. "panda.urdf").
std::string model_path(const std::string& file);
// Path of a test fixture in tests/data/ (e.g. "branching.urdf").
std::string data_path(const std::string& file);
// The bundled arms, loaded from models/.
std::vector<Chain<double>> bundled_arms();

// A random chain of revolute and prismatic joints (the joints the independent
// reference in featherstone_reference.hpp understands).
Chain<double> random_rp_chain(int n_links, std::uint64_t seed);
// A random chain drawing from every joint type (quaternions, planar, free, …).
Chain<double> random_mixed_chain(int n_links, std::uint64_t seed);

// The same chain rebuilt through ChainBuilder with `limits` (damping,
// armature, …) on every joint; frames and gravity are kept.
Chain<double> with_joint_limits(const Chain<double>& model, const JointLimits& limits);

}  // namespace soadyn::test
