// The batch entry points on the kernels (parallel/batch_eval.hpp): id on the
// Newton–Euler kernel, mass on the CRB kernel, and the one-state path.
//  * batch_mass_matrix on the kernel agrees with the reference path in float
//    and double (1e-12 / 2e-6 relative to the largest entry: the kernel sums
//    the same products of link constants in other frames, with FMA);
//  * a state alone (B = 1: the one-lane kernel, pooled workspace) agrees with
//    the same state inside a batch (the W-lane kernel) to 1e-12 relative to
//    the largest entry — the same recursions, rounded apart only by fused
//    multiply-adds and sin/cos —, and a batch gives the same bits for 1 and
//    2 threads;
//  * a non-finite result fails that state only (kNonFinite, NaN row);
//  * repeated one-state calls allocate nothing after the first (a counting
//    operator new in this test binary).
#include <algorithm>
#include <atomic>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <new>
#include <vector>

#include <gtest/gtest.h>

#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "parallel/batch_eval.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace {
std::atomic<long> g_allocations{0};
}  // namespace

void* operator new(std::size_t n) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  if (void* p = std::malloc(n == 0 ? 1 : n)) return p;
  throw std::bad_alloc();
}
void* operator new(std::size_t n, std::align_val_t a) {
  g_allocations.fetch_add(1, std::memory_order_relaxed);
  const auto align = static_cast<std::size_t>(a);
  if (void* p = std::aligned_alloc(align, (n + align - 1) / align * align)) return p;
  throw std::bad_alloc();
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return operator new(n, a);
}
void operator delete(void* p) noexcept {
  std::free(p);
}
void operator delete(void* p, std::size_t) noexcept {
  std::free(p);
}
void operator delete(void* p, std::align_val_t) noexcept {
  std::free(p);
}
void operator delete[](void* p, std::align_val_t) noexcept {
  std::free(p);
}

namespace soadyn {
namespace {

template <typename S>
struct Rows {
  std::vector<S> q, v, u;
  std::size_t size = 0;
};

template <typename S>
Rows<S> random_rows(const Chain<double>& m, int B, std::uint64_t seed) {
  Rows<S> r;
  for (int b = 0; b < B; ++b) {
    const RandomState s = random_state(m, seed + static_cast<std::uint64_t>(b));
    for (double x : s.q) r.q.push_back(static_cast<S>(x));
    for (double x : s.v) r.v.push_back(static_cast<S>(x));
    for (double x : s.u) r.u.push_back(static_cast<S>(x));
  }
  r.size = static_cast<std::size_t>(B);
  return r;
}

std::vector<Chain<double>> models() {
  std::vector<Chain<double>> m = test::bundled_arms();
  m.push_back(load_model(test::model_path("humanoid_arm.json")));
  m.push_back(test::random_rp_chain(32, 7));
  return m;
}

template <typename S>
void mass_matches_reference(double rtol) {
  for (const Chain<double>& model : models()) {
    SCOPED_TRACE(model.name());
    const PreparedModel prepared(model);
    const Rows<S> x = random_rows<S>(model, 77, 5);
    const auto n2 = static_cast<std::size_t>(model.nv() * model.nv());
    std::vector<S> kernel(x.size * n2), reference(x.size * n2);
    BatchOptions ref;
    ref.impl = Implementation::kReference;
    ASSERT_TRUE(
        batch_mass_matrix<S>(prepared, MassMatrixMethod::kCrb, x.size, x.q.data(), kernel.data())
            .ok());
    ASSERT_TRUE(batch_mass_matrix<S>(prepared, MassMatrixMethod::kCrb, x.size, x.q.data(),
                                     reference.data(), ref)
                    .ok());
    for (std::size_t s = 0; s < x.size; ++s) {
      const Eigen::Map<const VecX<S>> a(kernel.data() + s * n2, static_cast<Eigen::Index>(n2));
      const Eigen::Map<const VecX<S>> b(reference.data() + s * n2, static_cast<Eigen::Index>(n2));
      EXPECT_TRUE(test::is_near(a.template cast<double>().eval(), b.template cast<double>().eval(),
                                0, rtol * static_cast<double>(b.cwiseAbs().maxCoeff())))
          << "state " << s;
    }
  }
}

TEST(BatchKernels, MassOnTheCrbKernelMatchesTheReferenceDouble) {
  mass_matches_reference<double>(1e-12);
}
TEST(BatchKernels, MassOnTheCrbKernelMatchesTheReferenceFloat) {
  mass_matches_reference<float>(2e-6);
}

// Every entry point on the kernels: state 100 alone, state 100 of a batch of
// 150 (three blocks) on 1 and on 2 threads — the same bits.
TEST(BatchKernels, OneStateAgreesWithItsBatchAndBatchesGiveTheSameBitsForAnyThreadCount) {
  for (const Chain<double>& model : models()) {
    SCOPED_TRACE(model.name());
    const PreparedModel prepared(model);
    const Rows<double> x = random_rows<double>(model, 150, 11);
    const auto nq = static_cast<std::size_t>(model.nq()), nv = static_cast<std::size_t>(model.nv());
    const std::size_t s = 100;
    auto run = [&](int which, std::size_t B, std::size_t first, int threads) {
      std::vector<double> out(B * nv * nv);
      BatchOptions o{ParallelOptions{threads}};
      const double* q = x.q.data() + first * nq;
      const double* v = x.v.data() + first * nv;
      const double* u = x.u.data() + first * nv;
      BatchReport r =
          which == 0
              ? batch_forward_dynamics<double>(prepared, FdMethod::kAba, B, q, v, u, out.data(), o)
          : which == 1
              ? batch_inverse_dynamics<double>(prepared, IdMethod::kRnea, B, q, v, u, out.data(), o)
              : batch_mass_matrix<double>(prepared, MassMatrixMethod::kCrb, B, q, out.data(), o);
      EXPECT_TRUE(r.ok()) << r.summary();
      const std::size_t width = which == 2 ? nv * nv : nv;
      const std::size_t at = (s - first) * width;
      return std::vector<double>(out.begin() + static_cast<std::ptrdiff_t>(at),
                                 out.begin() + static_cast<std::ptrdiff_t>(at + width));
    };
    for (int which = 0; which < 3; ++which) {
      SCOPED_TRACE(which);
      const std::vector<double> alone = run(which, 1, s, 1);
      const std::vector<double> batched = run(which, x.size, 0, 1);
      EXPECT_EQ(batched, run(which, x.size, 0, 2));
      double largest = 0, off = 0;
      for (std::size_t k = 0; k < alone.size(); ++k) {
        largest = std::max(largest, std::abs(batched[k]));
        off = std::max(off, std::abs(alone[k] - batched[k]));
      }
      EXPECT_LE(off, 1e-12 * largest);
    }
  }
}

TEST(BatchKernels, ANonFiniteResultFailsThatStateOnly) {
  const Chain<double> model = test::bundled_arms().front();
  const PreparedModel prepared(model);
  Rows<double> x = random_rows<double>(model, 3, 2);
  // finite inputs whose torque overflows: a velocity of 1e200 squared
  x.v[model.nv() * 1] = 1e200;
  std::vector<double> tau(x.size * static_cast<std::size_t>(model.nv()));
  const BatchReport r = batch_inverse_dynamics<double>(
      prepared, IdMethod::kRnea, x.size, x.q.data(), x.v.data(), x.u.data(), tau.data());
  ASSERT_EQ(r.failed().size(), 1u);
  EXPECT_EQ(r.failed()[0].index, 1u);
  EXPECT_EQ(r.failed()[0].status.kind, Failure::kNonFinite);
  EXPECT_TRUE(std::isnan(tau[static_cast<std::size_t>(model.nv())]));
  EXPECT_TRUE(std::isfinite(tau[0]));
  // and alone, through the one-state path
  std::vector<double> one(static_cast<std::size_t>(model.nv()));
  const BatchReport r1 =
      batch_inverse_dynamics<double>(prepared, IdMethod::kRnea, 1, x.q.data() + model.nq(),
                                     x.v.data() + model.nv(), x.u.data() + model.nv(), one.data());
  ASSERT_EQ(r1.failed().size(), 1u);
  EXPECT_EQ(r1.failed()[0].status.kind, Failure::kNonFinite);
  EXPECT_TRUE(std::isnan(one[0]));
}

TEST(BatchKernels, RepeatedOneStateCallsAllocateNothing) {
  const Chain<double> model = load_model(test::model_path("panda.urdf"));
  const PreparedModel prepared(model);
  const Rows<double> x = random_rows<double>(model, 1, 3);
  const auto nv = static_cast<std::size_t>(model.nv());
  std::vector<double> out(nv * nv);
  auto calls = [&] {
    EXPECT_TRUE(batch_forward_dynamics<double>(prepared, FdMethod::kAba, 1, x.q.data(), x.v.data(),
                                               x.u.data(), out.data())
                    .ok());
    EXPECT_TRUE(batch_inverse_dynamics<double>(prepared, IdMethod::kRnea, 1, x.q.data(), x.v.data(),
                                               x.u.data(), out.data())
                    .ok());
    EXPECT_TRUE(
        batch_mass_matrix<double>(prepared, MassMatrixMethod::kCrb, 1, x.q.data(), out.data())
            .ok());
  };
  calls();  // the first call fills the pool
  {
    // the counter sees this binary's allocations
    const long start = g_allocations.load();
    const PreparedModel probe(model);  // copies the chain, builds tables
    ASSERT_GT(g_allocations.load() - start, 0);
  }
  const long before = g_allocations.load();
  for (int i = 0; i < 10; ++i) calls();
  EXPECT_EQ(g_allocations.load() - before, 0);
}

}  // namespace
}  // namespace soadyn
