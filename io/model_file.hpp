// Loads a model file by its extension: .urdf (io/urdf.hpp) or .json (the
// soadyn chain format, io/chain_file.hpp).
#pragma once

#include <string>

#include "core/chain.hpp"

namespace soadyn {

Chain<double> load_model(const std::string& path);

}  // namespace soadyn
