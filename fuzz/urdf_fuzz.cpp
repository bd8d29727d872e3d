// libFuzzer target: the URDF loader must turn any byte string into a Chain or
// a ModelError — never a crash, a hang or another exception type.
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "io/urdf.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const soadyn::Chain<double> chain = soadyn::parse_urdf(text, "<fuzz>");
    if (chain.nv() <= 0) __builtin_trap();  // a built chain always has a moving joint
  } catch (const soadyn::ModelError&) {
  }
  return 0;
}
