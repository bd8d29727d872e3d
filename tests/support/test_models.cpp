#include "tests/support/test_models.hpp"

#include "io/model_file.hpp"

namespace soadyn::test {

std::string model_path(const std::string& file) { return std::string(SOADYN_MODELS_DIR) + "/" + file; }

std::vector<Chain<double>> bundled_arms() {
  return {load_model(model_path("panda.urdf")), load_model(model_path("ur5.urdf"))};
}

}  // namespace soadyn::test
