// Models and tolerances shared by the tests.
#pragma once

#include <string>
#include <vector>

#include "core/chain.hpp"

namespace soadyn::test {

// Path of a model bundled in models/ (e.g. "panda.urdf").
std::string model_path(const std::string& file);
// The bundled arms, loaded from models/.
std::vector<Chain<double>> bundled_arms();

}  // namespace soadyn::test
