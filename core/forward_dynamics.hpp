// One entry point for every forward dynamics method, selected by name — the
// API behind `soadyn fd --method …`.
#pragma once

#include <string>
#include <string_view>
#include <vector>

#include "core/chain.hpp"
#include "core/workspace.hpp"

namespace soadyn {

enum class FdMethod {
  kAba,       // articulated-body algorithm, O(n) (core/aba.hpp)
  kCholesky,  // CRB mass matrix + Cholesky, O(n³) (core/cholesky_fd.hpp)
};

std::string_view fd_method_name(FdMethod method);
const std::vector<FdMethod>& all_fd_methods();
// Throws InputError listing the known names if `name` is not one.
FdMethod parse_fd_method(std::string_view name);

template <typename S>
void forward_dynamics(FdMethod method, const Chain<S>& model, Workspace<S>& ws,
                      const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau, VecOut<S> qdd);

}  // namespace soadyn
