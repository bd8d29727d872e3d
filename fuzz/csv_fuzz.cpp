// libFuzzer target: the CSV reader must turn any byte string into a table or
// an InputError, and every table it returns is rectangular and finite.
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <string>

#include "core/error.hpp"
#include "io/csv.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string text(reinterpret_cast<const char*>(data), size);
  try {
    const soadyn::CsvTable t = soadyn::parse_csv(text, "<fuzz>");
    for (const auto& row : t.rows) {
      if (row.size() != t.header.size()) __builtin_trap();
      for (double x : row)
        if (!std::isfinite(x)) __builtin_trap();
    }
  } catch (const soadyn::InputError&) {
  }
  return 0;
}
