#include "core/forward_dynamics.hpp"

#include "core/aba.hpp"
#include "core/cholesky_fd.hpp"
#include "core/error.hpp"

namespace soadyn {

std::string_view fd_method_name(FdMethod method) {
  switch (method) {
    case FdMethod::kAba: return "aba";
    case FdMethod::kCholesky: return "cholesky";
  }
  return "?";
}

const std::vector<FdMethod>& all_fd_methods() {
  static const std::vector<FdMethod> methods = {FdMethod::kAba, FdMethod::kCholesky};
  return methods;
}

FdMethod parse_fd_method(std::string_view name) {
  std::string known;
  for (FdMethod m : all_fd_methods()) {
    if (fd_method_name(m) == name) return m;
    known += (known.empty() ? "" : "|") + std::string(fd_method_name(m));
  }
  throw InputError("unknown forward dynamics method '" + std::string(name) + "' (expected " + known + ")");
}

template <typename S>
void forward_dynamics(FdMethod method, const Chain<S>& model, Workspace<S>& ws,
                      const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau, VecOut<S> qdd) {
  switch (method) {
    case FdMethod::kAba: aba(model, ws, q, v, tau, qdd); return;
    case FdMethod::kCholesky: cholesky_fd(model, ws, q, v, tau, qdd); return;
  }
}

template void forward_dynamics(FdMethod, const Chain<float>&, Workspace<float>&, const VecIn<float>&,
                               const VecIn<float>&, const VecIn<float>&, VecOut<float>);
template void forward_dynamics(FdMethod, const Chain<double>&, Workspace<double>&,
                               const VecIn<double>&, const VecIn<double>&, const VecIn<double>&,
                               VecOut<double>);
template void forward_dynamics(FdMethod, const Chain<long double>&, Workspace<long double>&,
                               const VecIn<long double>&, const VecIn<long double>&,
                               const VecIn<long double>&, VecOut<long double>);

}  // namespace soadyn
