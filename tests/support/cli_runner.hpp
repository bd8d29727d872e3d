// Runs the `soadyn` command line (SOADYN_CLI) as a child process for the CLI
// tests: arguments, text on stdin, stdout and stderr captured, exit code.
#pragma once

#include <string>

namespace soadyn::test {

struct CliResult {
  int exit_code = -1;  // -1: killed by a signal, or popen failed
  std::string out, err;
};

// `soadyn <args>` with `input` on stdin. `args` is passed through the shell:
// quote paths.
CliResult run_cli(const std::string& args, const std::string& input = "");

// The whole file as bytes ("" if it cannot be read).
std::string read_file(const std::string& path);

}  // namespace soadyn::test
