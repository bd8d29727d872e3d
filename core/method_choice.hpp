// `soadyn fd --method auto`: the cheapest forward dynamics method and
// precision that the measured accuracy map (docs/accuracy.md) says meets a
// tolerance on the norm-wise relative error of β̇.
//
// Error model, fitted to bench/accuracy_speed's stability map: the rounding
// error of the AB, innovations and Cholesky routes grows like ε(S) · 𝔑 / ρ,
// where ρ = min_k λmin(D(k)) / λmax(H R H*(k)) is the cheap conditioning
// estimate of core/fd_status.hpp (one O(n) sweep per state; cond(𝔐) itself
// would cost an eigen-decomposition).
#pragma once

#include <string>
#include <vector>

#include "core/chain.hpp"
#include "core/forward_dynamics.hpp"

namespace soadyn {

// Measured constants (docs/accuracy.md, "Where each method fails").
// Observed max error / (ε · 𝔑 / ρ) over the stability map, for AB in f32 and
// f64, was 0.66 (Cholesky 0.82), rounded up to 1: the estimate bounds every
// measured point of the stability map.
inline constexpr double kAbaErrorConstant = 1.0;
// Below this ρ, f64 AB loses more than its 1e3·ε detection threshold: the
// chooser then still picks f64 AB (the most accurate O(n) route measured) but
// says the tolerance is not promised.
inline constexpr double kMinTrustedRatio = 1e3 * 2.220446049250313e-16;

enum class ChoicePrecision { kF32, kF64 };

struct MethodChoice {
  FdMethod method = FdMethod::kAba;
  ChoicePrecision precision = ChoicePrecision::kF64;
  double estimated_error = 0;   // the error model's estimate for the chosen pair
  bool meets_tolerance = true;  // false: nothing measured meets tol; best effort chosen
  std::string explanation;      // one paragraph for --explain
};

// min over `qs` of the D(k) ratio ρ in double (core/fd_status.hpp); 0 when a
// D(k) is not positive definite.
double joint_inertia_ratio(const Chain<double>& model, const std::vector<VecX<double>>& qs);

// Chooses for relative tolerance `tol` > 0 on β̇, given ρ from
// joint_inertia_ratio. `allow_f32` false fixes the precision at f64
// (--precision f64); the method is always one of the direct ones (AB: the
// cheapest from 8 dof up and within 15 % of the fastest on the arms,
// docs/accuracy.md).
MethodChoice choose_method(const Chain<double>& model, double ratio, double tol, bool allow_f32);

}  // namespace soadyn
