// NumPy .npy files (format 1.0): little-endian float64 arrays in C order.
// Reading accepts '<f8' and '<f4' C-order arrays and reports the shape.
#pragma once

#include <cstddef>
#include <string>
#include <vector>

namespace soadyn {

struct NpyArray {
  std::vector<std::size_t> shape;
  std::vector<double> data;
};

NpyArray read_npy(const std::string& path);
// Writes `data` with `shape` (product must match) as '<f8'.
void write_npy(const std::string& path, const std::vector<std::size_t>& shape, const double* data);

}  // namespace soadyn
