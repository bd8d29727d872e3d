#include "parallel/batch_eval.hpp"

#include <algorithm>
#include <string>
#include <vector>

#include "core/crba.hpp"
#include "core/error.hpp"
#include "core/rnea.hpp"

namespace soadyn {

namespace {

constexpr int kStatesPerBlock = 32;

// Runs eval(thread workspace, state) over every state, naming the state in errors.
template <typename Eval>
void for_each_state(const Chain<double>& model, int batch, const ParallelOptions& options, Eval eval) {
  if (batch < 0) throw InputError("batch size must not be negative");
  std::vector<Workspace<double>> ws(static_cast<size_t>(options.threads), Workspace<double>(model));
  const auto n_blocks = static_cast<std::size_t>((batch + kStatesPerBlock - 1) / kStatesPerBlock);
  for_each_block(n_blocks, options, [&](std::size_t block, int thread) {
    const int end = std::min(batch, static_cast<int>(block + 1) * kStatesPerBlock);
    for (int s = static_cast<int>(block) * kStatesPerBlock; s < end; ++s) {
      try {
        eval(ws[static_cast<size_t>(thread)], s);
      } catch (const InputError& e) {
        throw InputError("state " + std::to_string(s) + ": " + e.what());
      } catch (const NumericalError& e) {
        throw NumericalError("state " + std::to_string(s) + ": " + e.what());
      }
    }
  });
}

using ConstMap = Eigen::Map<const VecX<double>>;
using Map = Eigen::Map<VecX<double>>;

}  // namespace

void batch_forward_dynamics(const Chain<double>& m, FdMethod method, int batch, const double* q,
                            const double* v, const double* tau, double* qdd, const ParallelOptions& options) {
  const int nq = m.nq(), nv = m.nv();
  for_each_state(m, batch, options, [&](Workspace<double>& ws, int s) {
    forward_dynamics<double>(method, m, ws, ConstMap(q + s * nq, nq), ConstMap(v + s * nv, nv),
                             ConstMap(tau + s * nv, nv), Map(qdd + s * nv, nv));
  });
}

void batch_inverse_dynamics(const Chain<double>& m, int batch, const double* q, const double* v,
                            const double* qdd, double* tau, const ParallelOptions& options) {
  const int nq = m.nq(), nv = m.nv();
  for_each_state(m, batch, options, [&](Workspace<double>& ws, int s) {
    rnea(m, ws, ConstMap(q + s * nq, nq), ConstMap(v + s * nv, nv), ConstMap(qdd + s * nv, nv),
         Map(tau + s * nv, nv));
  });
}

void batch_mass_matrix(const Chain<double>& m, int batch, const double* q, double* mass,
                       const ParallelOptions& options) {
  const int nq = m.nq(), nv = m.nv();
  for_each_state(m, batch, options, [&](Workspace<double>& ws, int s) {
    // Row-major (B, nv, nv): the symmetric matrix is its own transpose.
    Eigen::Map<MatX<double>> M(mass + static_cast<std::ptrdiff_t>(s) * nv * nv, nv, nv);
    crba(m, ws, ConstMap(q + s * nq, nq), M);
  });
}

}  // namespace soadyn
