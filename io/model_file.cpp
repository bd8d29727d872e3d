#include "io/model_file.hpp"

#include "core/error.hpp"
#include "io/chain_file.hpp"
#include "io/urdf.hpp"

namespace soadyn {

namespace {
bool ends_with(const std::string& s, const std::string& suffix) {
  return s.size() >= suffix.size() &&
         s.compare(s.size() - suffix.size(), suffix.size(), suffix) == 0;
}
}  // namespace

Chain<double> load_model(const std::string& path) {
  if (ends_with(path, ".urdf") || ends_with(path, ".xml")) return load_urdf(path);
  if (ends_with(path, ".json")) return load_chain_file(path);
  throw ModelError(path + ": unknown model format (expected a .urdf or .json file)");
}

}  // namespace soadyn
