// URDF loading (tinyxml2). Fixed joints are merged into their parent body
// (inertias summed, the merged links kept as named frames); revolute,
// continuous, prismatic, floating and planar joints become chain links in
// base → tip order. A URDF whose moving joints branch is rejected with the
// name of the branching link. Errors cite file:line.
#pragma once

#include <string>

#include "core/chain.hpp"

namespace soadyn {

Chain<double> load_urdf(const std::string& path);
// `source` names the text in error messages (a file name, "<string>").
Chain<double> parse_urdf(const std::string& xml, const std::string& source);

}  // namespace soadyn
