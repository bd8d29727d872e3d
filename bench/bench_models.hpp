// The benchmarks' models by key (SOADYN_MODELS_DIR is set by bench/CMakeLists.txt):
//   "random/n:N"  random revolute chain of N links (core/random_chain.hpp, default options)
//   otherwise     the bundled model models/<key>.urdf (models/<key>.json for humanoid_arm)
// and a per-key cache of a benchmark's fixture, built on first use.
#pragma once

#include <map>
#include <memory>
#include <string>

#include "core/random_chain.hpp"
#include "io/model_file.hpp"

namespace soadyn::bench {

inline Chain<double> bench_model(const std::string& key) {
  if (key.rfind("random/n:", 0) == 0) {
    RandomChainOptions o;
    o.n_links = std::stoi(key.substr(9));
    return random_chain(o);
  }
  const std::string dir = std::string(SOADYN_MODELS_DIR) + "/";
  return load_model(dir + key + (key == "humanoid_arm" ? ".json" : ".urdf"));
}

// The fixture of `key`, built as Fixture(bench_model(key)) the first time.
template <typename Fixture>
Fixture& cached_fixture(const std::string& key) {
  static std::map<std::string, std::unique_ptr<Fixture>> cache;
  auto& f = cache[key];
  if (!f) f = std::make_unique<Fixture>(bench_model(key));
  return *f;
}

}  // namespace soadyn::bench
