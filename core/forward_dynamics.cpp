#include "core/forward_dynamics.hpp"

#include <cmath>
#include <cstddef>
#include <cstdio>
#include <string>
#include <utility>

#include "core/aba.hpp"
#include "core/cholesky_fd.hpp"
#include "core/error.hpp"
#include "core/innovations.hpp"
#include "core/kinematics.hpp"
#include "core/mass_matrix.hpp"
#include "core/minv.hpp"
#include "core/rnea.hpp"

namespace soadyn {

namespace {

// The NumericalError of the dense routes: their Cholesky factorisation of 𝔐
// met a non-positive pivot (core/cholesky_fd.hpp), told apart from the D(k)
// failures of the recursive methods by its type.
class CholeskyBreakdown : public NumericalError {
 public:
  using NumericalError::NumericalError;
};

// Runs a dense route, whose only NumericalError is its Cholesky factorisation.
template <typename Route>
void dense_route(Route route) {
  try {
    route();
  } catch (const NumericalError& e) {
    throw CholeskyBreakdown(e.what());
  }
}

// Eq. 22 with the mass matrix from `route`: 𝔐 β̇ = T − 𝔆, dense Cholesky.
template <typename S>
void mass_matrix_route_fd(MassMatrixMethod route, const Chain<S>& model, Workspace<S>& ws,
                          const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau,
                          VecOut<S> qdd) {
  check_vector<S>(tau, model.nv(), "tau");
  check_size(qdd.size(), model.nv(), "qdd");
  subtract_bias_force(model, ws, q, v, tau, ws.bias);
  compute_mass_matrix(route, model, ws, q, ws.sized(ws.mass_matrix));
  solve_mass_matrix(ws, ws.bias, qdd);
}

// "qdd[3] = -nan": the first non-finite entry of x.
template <typename Derived>
std::string first_non_finite(const Eigen::MatrixBase<Derived>& x, const char* name) {
  for (Eigen::Index k = 0; k < x.size(); ++k)
    if (!std::isfinite(x[k])) {
      char buf[80];
      std::snprintf(buf, sizeof buf, "%s[%td] = %g", name, static_cast<std::ptrdiff_t>(k),
                    static_cast<double>(x[k]));
      return buf;
    }
  return "";
}

}  // namespace

std::string_view fd_method_name(FdMethod method) {
  switch (method) {
    case FdMethod::kAba: return "aba";
    case FdMethod::kCholesky: return "cholesky";
    case FdMethod::kCholeskyDirect: return "cholesky-direct";
    case FdMethod::kCholeskySymmetric: return "cholesky-symmetric";
    case FdMethod::kCg: return "cg";
    case FdMethod::kPcg: return "pcg";
    case FdMethod::kInnovations: return "innovations";
    case FdMethod::kMinv: return "minv";
  }
  return "?";
}

const std::vector<FdMethod>& all_fd_methods() {
  static const std::vector<FdMethod> methods = {
      FdMethod::kAba, FdMethod::kCholesky, FdMethod::kCholeskyDirect, FdMethod::kCholeskySymmetric,
      FdMethod::kCg,  FdMethod::kPcg,      FdMethod::kInnovations,    FdMethod::kMinv};
  return methods;
}

FdMethod parse_fd_method(std::string_view name) {
  std::string known;
  for (FdMethod m : all_fd_methods()) {
    if (fd_method_name(m) == name) return m;
    known += (known.empty() ? "" : "|") + std::string(fd_method_name(m));
  }
  throw InputError("unknown forward dynamics method '" + std::string(name) + "' (expected " +
                   known + ")");
}

bool is_iterative(FdMethod method) {
  return method == FdMethod::kCg || method == FdMethod::kPcg;
}

template <typename S>
CgResult forward_dynamics(FdMethod method, const Chain<S>& model, Workspace<S>& ws,
                          const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau, VecOut<S> qdd,
                          const FdOptions& options, MassProduct<S>* product) {
  CgOptions cg;
  cg.tolerance = options.cg_tolerance;
  cg.max_iterations = options.cg_max_iterations;
  switch (method) {
    case FdMethod::kAba: aba(model, ws, q, v, tau, qdd); break;
    case FdMethod::kCholesky: dense_route([&] { cholesky_fd(model, ws, q, v, tau, qdd); }); break;
    case FdMethod::kCholeskyDirect:
      dense_route(
          [&] { mass_matrix_route_fd(MassMatrixMethod::kDirect, model, ws, q, v, tau, qdd); });
      break;
    case FdMethod::kCholeskySymmetric:
      dense_route(
          [&] { mass_matrix_route_fd(MassMatrixMethod::kSymmetric, model, ws, q, v, tau, qdd); });
      break;
    case FdMethod::kCg:
      cg.preconditioner = Preconditioner::kIdentity;
      return cg_fd(model, ws, q, v, tau, qdd, cg, product);
    case FdMethod::kPcg:
      cg.preconditioner = Preconditioner::kCrbDiagonal;
      return cg_fd(model, ws, q, v, tau, qdd, cg, product);
    case FdMethod::kInnovations: innovations_fd(model, ws, q, v, tau, qdd); break;
    case FdMethod::kMinv: minv_fd(model, ws, q, v, tau, qdd); break;
  }
  return {};
}

template <typename S>
FdStatus forward_dynamics_checked(FdMethod method, const Chain<S>& model, Workspace<S>& ws,
                                  const VecIn<S>& q, const VecIn<S>& v, const VecIn<S>& tau,
                                  VecOut<S> qdd, const FdOptions& options,
                                  MassProduct<S>* product) {
  check_size(q.size(), model.nq(), "q");
  check_size(v.size(), model.nv(), "v");
  check_size(tau.size(), model.nv(), "tau");
  check_size(qdd.size(), model.nv(), "qdd");
  FdStatus status;
  for (const auto& [x, what] : {std::pair{&q, "q"}, std::pair{&v, "v"}, std::pair{&tau, "tau"}}) {
    if (!x->allFinite()) {
      status.kind = Failure::kNonFinite;
      status.detail = "input " + first_non_finite(*x, what);
      return status;
    }
  }
  // Every method: 𝔐 is as ill-conditioned as its D(k) are, whichever method factors it.
  status = check_joint_inertias(model, ws, q);
  if (!status.ok()) return status;
  try {
    status.cg = forward_dynamics(method, model, ws, q, v, tau, qdd, options, product);
  } catch (const CholeskyBreakdown& e) {
    status.kind = Failure::kCholeskyBreakdown;
    status.detail = e.what();
    return status;
  } catch (const NumericalError& e) {
    // The recursive methods (aba, innovations, minv, PCG's blocks H R H* ≥ D(k)) refuse a joint
    // inertia that is not positive definite.
    status.kind = Failure::kTinyJointInertia;
    status.detail = e.what();
    if (const auto* singular = dynamic_cast<const SingularJointInertia*>(&e))
      status.link = singular->link();
    return status;
  }
  if (!status.cg.converged) {
    const double tolerance =
        options.cg_tolerance > 0 ? options.cg_tolerance : default_cg_tolerance<S>();
    const int cap = options.cg_max_iterations > 0 ? options.cg_max_iterations
                                                  : default_cg_max_iterations(model.nv());
    char buf[200];
    std::snprintf(buf, sizeof buf,
                  "%s reached relative residual %.3g after %d iterations (tolerance %.3g, at most "
                  "%d iterations)",
                  std::string(fd_method_name(method)).c_str(), status.cg.residual,
                  status.cg.iterations, tolerance, cap);
    status.kind = Failure::kCgNotConverged;
    status.detail = buf;
    return status;
  }
  if (const std::string bad = first_non_finite(qdd, "qdd"); !bad.empty()) {
    status.kind = Failure::kNonFinite;
    status.detail = "output " + bad;
  }
  return status;
}

#define SOADYN_INSTANTIATE(S)                                                                   \
  template CgResult forward_dynamics(FdMethod, const Chain<S>&, Workspace<S>&, const VecIn<S>&, \
                                     const VecIn<S>&, const VecIn<S>&, VecOut<S>,               \
                                     const FdOptions&, MassProduct<S>*);                        \
  template FdStatus forward_dynamics_checked(FdMethod, const Chain<S>&, Workspace<S>&,          \
                                             const VecIn<S>&, const VecIn<S>&, const VecIn<S>&, \
                                             VecOut<S>, const FdOptions&, MassProduct<S>*);
SOADYN_INSTANTIATE(float)
SOADYN_INSTANTIATE(double)
SOADYN_INSTANTIATE(long double)
#undef SOADYN_INSTANTIATE

}  // namespace soadyn
