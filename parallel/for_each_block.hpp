// One way to spread independent blocks of work over threads, with a serial,
// a oneTBB and an OpenMP backend behind one signature.
//
// for_each_block(n_blocks, options, body) calls body(block, thread) once for
// every block in [0, n_blocks), on at most options.threads threads; `thread`
// is in [0, threads) and identifies the caller's per-thread workspace. Blocks
// never share outputs and nothing is reduced across threads, so results are
// bitwise identical for every thread count and backend.
#pragma once

#include <cstddef>
#include <functional>
#include <string_view>
#include <vector>

namespace soadyn {

enum class Backend { kSerial, kTbb, kOpenMP };

std::string_view backend_name(Backend backend);
// The backends this build has (kSerial always).
const std::vector<Backend>& available_backends();
// The default: TBB when built, else OpenMP, else serial.
Backend default_backend();
// Parses "serial" | "tbb" | "openmp"; throws InputError for an unknown or unbuilt backend.
Backend parse_backend(std::string_view name);

struct ParallelOptions {
  int threads = 1;
  Backend backend = default_backend();
};

// Hardware threads of this machine (at least 1).
int hardware_threads();

using BlockBody = std::function<void(std::size_t block, int thread)>;

// Throws InputError if options.threads < 1. Exceptions thrown by body are
// rethrown on the calling thread (the first one, if several throw).
void for_each_block(std::size_t n_blocks, const ParallelOptions& options, const BlockBody& body);

}  // namespace soadyn
