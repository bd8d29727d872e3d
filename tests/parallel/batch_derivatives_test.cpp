// The batched derivatives (parallel/batch_derivatives.hpp): state by state the
// core reference to rounding (the SIMD kernels; tests/simd/rnea_deriv_test.cpp
// and fd_deriv_test.cpp bound them), in the documented row-major layout, bitwise the same for
// every thread count; bad input refused before any work naming the state;
// failed states NaN-filled and every one of them reported; on a PreparedModel,
// whose scratch is reused between calls and shared by concurrent callers, the
// bits of a first call on a fresh model.
#include "parallel/batch_derivatives.hpp"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <limits>
#include <string>
#include <thread>
#include <vector>

#include <gtest/gtest.h>

#include "core/error.hpp"
#include "core/forward_dynamics_derivatives.hpp"
#include "core/inverse_dynamics_derivatives.hpp"
#include "core/random_chain.hpp"
#include "io/model_file.hpp"
#include "tests/support/derivatives_test_support.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

struct Batch {
  int B, nq, nv;
  std::vector<double> q, v, u;
  Batch(const Chain<double>& model, int batch) : B(batch), nq(model.nq()), nv(model.nv()) {
    for (int s = 0; s < B; ++s) {
      const RandomState r = random_state(model, 100 + static_cast<std::uint64_t>(s), 2.0);
      q.insert(q.end(), r.q.data(), r.q.data() + nq);
      v.insert(v.end(), r.v.data(), r.v.data() + nv);
      u.insert(u.end(), r.u.data(), r.u.data() + nv);
    }
  }
  Eigen::Map<const VecX<double>> state(const std::vector<double>& x, int s, int n) const {
    return {x.data() + static_cast<std::ptrdiff_t>(s) * n, n};
  }
};

struct Outputs {
  std::vector<double> vec, m1, m2, m3;
  Outputs(int B, int nv)
      : vec(static_cast<size_t>(B * nv), -1.0),
        m1(static_cast<size_t>(B * nv * nv), -1.0),
        m2(m1),
        m3(m1) {}
  FdDerivativeArrays fd() { return {vec.data(), m1.data(), m2.data(), m3.data()}; }
  IdDerivativeArrays id() { return {vec.data(), m1.data(), m2.data(), m3.data()}; }
  bool operator==(const Outputs& o) const {
    return vec == o.vec && m1 == o.m1 && m2 == o.m2 && m3 == o.m3;
  }
  // The same bits, NaNs included.
  bool bitwise_equal(const Outputs& o) const {
    auto same = [](const std::vector<double>& a, const std::vector<double>& b) {
      return a.size() == b.size() &&
             std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
    };
    return same(vec, o.vec) && same(m1, o.m1) && same(m2, o.m2) && same(m3, o.m3);
  }
};

// Row-major (nv, nv) block s of a batch array.
MatX<double> block(const std::vector<double>& x, int s, int nv) {
  return Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      x.data() + static_cast<std::ptrdiff_t>(s) * nv * nv, nv, nv);
}

// Within 1e-12 of the reference, relative to its norm (the arms here: the
// kernels' measured worst is 2e-14, tests/simd/fd_deriv_test.cpp).
template <typename A, typename B>
bool close(const A& x, const B& ref) {
  return (x - ref).norm() <= 1e-12 * std::max(1.0, static_cast<double>(ref.norm()));
}

ParallelOptions threads(int n) {
  return ParallelOptions{n, default_backend()};
}

TEST(BatchDerivatives, EachStateMatchesTheCoreReferenceInRowMajorLayout) {
  for (const Chain<double>& model :
       {bundled_arms()[0], load_model(model_path("humanoid_arm.json"))}) {
    SCOPED_TRACE(model.name());
    const Batch b(model, 21);
    Outputs fd(b.B, b.nv), id(b.B, b.nv);
    EXPECT_TRUE(
        batch_fd_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), fd.fd(), threads(2))
            .ok());
    EXPECT_TRUE(
        batch_id_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), id.id(), threads(2))
            .ok());
    DerivativesWorkspace<double> ws(model);
    FdDerivatives<double> f(model);
    IdDerivatives<double> d(model);
    for (int s = 0; s < b.B; ++s) {
      forward_dynamics_derivatives(model, ws, b.state(b.q, s, b.nq), b.state(b.v, s, b.nv),
                                   b.state(b.u, s, b.nv), f);
      EXPECT_TRUE(close(b.state(fd.vec, s, b.nv), f.qdd));
      EXPECT_TRUE(close(block(fd.m1, s, b.nv), f.dqdd_dq));
      EXPECT_TRUE(close(block(fd.m2, s, b.nv), f.dqdd_dv));
      EXPECT_TRUE(close(block(fd.m3, s, b.nv), f.dqdd_dtau));
      inverse_dynamics_derivatives(model, ws, b.state(b.q, s, b.nq), b.state(b.v, s, b.nv),
                                   b.state(b.u, s, b.nv), d);
      EXPECT_TRUE(close(b.state(id.vec, s, b.nv), d.tau));
      EXPECT_TRUE(close(block(id.m1, s, b.nv), d.dtau_dq));
      EXPECT_TRUE(close(block(id.m2, s, b.nv), d.dtau_dv));
      EXPECT_TRUE(close(block(id.m3, s, b.nv), d.dtau_dqdd));
    }
  }
}

// Float: batch_id_derivatives<float> within float's rounding of the double
// reference (tests/simd/rnea_deriv_test.cpp measures ≤ 2.1e-6 on the arms;
// 1e-4 of each matrix's largest entry leaves room for the 49-entry rows).
TEST(BatchDerivatives, FloatInverseDynamicsDerivativesMatchDouble) {
  const Chain<double> model = bundled_arms()[0];
  const Chain<float> model_f = model.cast<float>();
  const Batch b(model, 19);
  const std::vector<float> q(b.q.begin(), b.q.end()), v(b.v.begin(), b.v.end()),
      u(b.u.begin(), b.u.end());
  const auto n = static_cast<size_t>(b.B * b.nv);
  std::vector<float> tau(n), m1(n * size_t(b.nv)), m2(m1), m3(m1);
  ASSERT_TRUE(batch_id_derivatives<float>(model_f, b.B, q.data(), v.data(), u.data(),
                                          {tau.data(), m1.data(), m2.data(), m3.data()}, threads(2))
                  .ok());
  Outputs id(b.B, b.nv);
  batch_id_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), id.id(), threads(1));
  auto near = [](const std::vector<float>& x, const std::vector<double>& ref, size_t first,
                 size_t count) {
    double scale = 0, err = 0;
    for (size_t k = first; k < first + count; ++k) {
      scale = std::max(scale, std::abs(ref[k]));
      err = std::max(err, std::abs(double(x[k]) - ref[k]));
    }
    return err <= 1e-4 * std::max(scale, 1.0);
  };
  const auto nv = size_t(b.nv);
  for (size_t s = 0; s < size_t(b.B); ++s) {
    EXPECT_TRUE(near(tau, id.vec, s * nv, nv)) << s;
    EXPECT_TRUE(near(m1, id.m1, s * nv * nv, nv * nv)) << s;
    EXPECT_TRUE(near(m2, id.m2, s * nv * nv, nv * nv)) << s;
    EXPECT_TRUE(near(m3, id.m3, s * nv * nv, nv * nv)) << s;
  }
}

TEST(BatchDerivatives, ThreadCountsGiveBitwiseEqualResults) {
  const Chain<double> model = random_mixed_chain(9, 4);
  const Batch b(model, 53);
  Outputs one(b.B, b.nv), one_id(b.B, b.nv);
  batch_fd_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), one.fd(), threads(1));
  batch_id_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), one_id.id(), threads(1));
  for (int t : {2, 3}) {
    for (Backend backend : available_backends()) {
      SCOPED_TRACE(std::to_string(t) + " threads, " + std::string(backend_name(backend)));
      Outputs many(b.B, b.nv), many_id(b.B, b.nv);
      const ParallelOptions options{t, backend};
      batch_fd_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), many.fd(), options);
      batch_id_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), many_id.id(), options);
      EXPECT_TRUE(many == one);
      EXPECT_TRUE(many_id == one_id);
    }
  }
}

// States 3 and 27 have velocities so large that their forces overflow: those
// two, and only those, are reported and NaN; the rest are computed.
TEST(BatchDerivatives, EveryFailedStateIsReportedAndNaNFilled) {
  const Chain<double> model = bundled_arms()[0];
  Batch b(model, 40);
  for (int s : {3, 27}) b.v[static_cast<size_t>(s * b.nv)] = 1e200;
  for (int t : {1, 2}) {
    SCOPED_TRACE(std::to_string(t) + " threads");
    Outputs fd(b.B, b.nv), id(b.B, b.nv);
    const BatchReport rf =
        batch_fd_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), fd.fd(), threads(t));
    const BatchReport ri =
        batch_id_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), id.id(), threads(t));
    for (const BatchReport* r : {&rf, &ri}) {
      ASSERT_EQ(r->failed().size(), 2u);
      EXPECT_EQ(r->failed()[0].index, 3u);
      EXPECT_EQ(r->failed()[1].index, 27u);
      EXPECT_EQ(r->failed()[0].status.kind, Failure::kNonFinite);
    }
    EXPECT_THROW(rf.throw_if_failed(), NumericalError);
    for (int s = 0; s < b.B; ++s) {
      const bool bad = s == 3 || s == 27;
      EXPECT_EQ(block(fd.m1, s, b.nv).array().isNaN().all(), bad) << s;
      EXPECT_EQ(block(id.m2, s, b.nv).array().isNaN().all(), bad) << s;
      EXPECT_EQ(block(fd.m3, s, b.nv).allFinite(), !bad) << s;
    }
  }
}

TEST(BatchDerivatives, SingularJointInertiaNamesTheJointForEveryState) {
  const Chain<double> model = massless_tip_chain();
  const Batch b(model, 5);
  Outputs fd(b.B, b.nv);
  const BatchReport r =
      batch_fd_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), fd.fd(), threads(2));
  ASSERT_EQ(r.failed().size(), 5u);
  for (const FailedState& f : r.failed()) {
    EXPECT_EQ(f.status.kind, Failure::kTinyJointInertia);
    EXPECT_TRUE(contains(f.status.detail, "joint 'j1'"));
  }
  EXPECT_TRUE(contains(r.summary(), "5 of 5 states failed: state 0: tiny_joint_inertia"));
  for (double x : fd.m1) EXPECT_TRUE(std::isnan(x));
}

// Bad input throws before any state is computed: the outputs keep their −1.
TEST(BatchDerivatives, BadInputIsRefusedBeforeAnyWorkNamingTheState) {
  const Chain<double> model = load_model(model_path("spherical_chain.json"));
  auto refused = [&](Batch b, const std::string& part) {
    Outputs fd(b.B, b.nv), id(b.B, b.nv);
    try {
      batch_fd_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), fd.fd(), threads(2));
      ADD_FAILURE() << "fd accepted: " << part;
    } catch (const InputError& e) {
      EXPECT_TRUE(contains(e.what(), part));
    }
    try {
      batch_id_derivatives(model, b.B, b.q.data(), b.v.data(), b.u.data(), id.id(), threads(2));
      ADD_FAILURE() << "id accepted: " << part;
    } catch (const InputError& e) {
      EXPECT_TRUE(contains(e.what(), part));
    }
    EXPECT_TRUE(fd == Outputs(b.B, b.nv));
    EXPECT_TRUE(id == Outputs(b.B, b.nv));
  };
  Batch nan_q(model, 30);
  nan_q.q[static_cast<size_t>(17 * nan_q.nq + 2)] = std::numeric_limits<double>::quiet_NaN();
  refused(nan_q, "state 17: q[2] is not a finite number");
  Batch inf_u(model, 30);
  inf_u.u[static_cast<size_t>(4 * inf_u.nv)] = std::numeric_limits<double>::infinity();
  refused(inf_u, "state 4: ");
  Batch quaternion(model, 30);
  for (int k = 0; k < 4; ++k) quaternion.q[static_cast<size_t>(9 * quaternion.nq + 4 + k)] *= 2;
  refused(quaternion, "state 9: the quaternion (w, x, y, z) of joint 'ball2'");
}

// A batch of B states of which `huge` (those below B) have velocities so
// large that their forces overflow: the kernels flag them and the reference
// redoes them (NaN outputs, reported).
Batch with_overflowing_states(const Chain<double>& model, int B, std::initializer_list<int> huge) {
  Batch b(model, B);
  for (int s : huge)
    if (s < B) b.v[static_cast<size_t>(s * b.nv)] = 1e200;
  return b;
}

// Calls on one PreparedModel one after the other — the same batch twice, then
// other batch sizes (partial tiles and lanes of every kind, so a reused
// scratch holds another call's values past the current count) and thread
// counts — give bitwise what the first call on a fresh model gives, and what
// the Chain overload gives, failed states and reports included.
TEST(BatchDerivatives, ReusedPreparedModelGivesTheBitsOfAFreshOne) {
  for (const Chain<double>& model : {bundled_arms()[0], random_mixed_chain(9, 4)}) {
    SCOPED_TRACE(model.name());
    const PreparedModel reused(model);
    const std::pair<int, int> calls[] = {{53, 1}, {53, 1}, {130, 3}, {7, 2},
                                         {1, 1},  {64, 2}, {53, 2},  {3, 1}};
    for (const auto& [B, t] : calls) {
      SCOPED_TRACE(std::to_string(B) + " states, " + std::to_string(t) + " threads");
      const Batch b = with_overflowing_states(model, B, {5, 40});
      const PreparedModel fresh(model);
      Outputs fd_fresh(B, b.nv), fd_reused(B, b.nv), fd_chain(B, b.nv);
      const BatchReport r_fresh = batch_fd_derivatives(fresh, B, b.q.data(), b.v.data(), b.u.data(),
                                                       fd_fresh.fd(), threads(t));
      const BatchReport r_reused = batch_fd_derivatives(reused, B, b.q.data(), b.v.data(),
                                                        b.u.data(), fd_reused.fd(), threads(t));
      batch_fd_derivatives(model, B, b.q.data(), b.v.data(), b.u.data(), fd_chain.fd(), threads(t));
      EXPECT_TRUE(fd_reused.bitwise_equal(fd_fresh));
      EXPECT_TRUE(fd_chain.bitwise_equal(fd_fresh));
      EXPECT_EQ(r_reused.summary(), r_fresh.summary());
      EXPECT_EQ(r_fresh.failed().size(), static_cast<size_t>((B > 5) + (B > 40)));
      Outputs id_fresh(B, b.nv), id_reused(B, b.nv);
      batch_id_derivatives(fresh, B, b.q.data(), b.v.data(), b.u.data(), id_fresh.id(), threads(t));
      batch_id_derivatives(reused, B, b.q.data(), b.v.data(), b.u.data(), id_reused.id(),
                           threads(t));
      EXPECT_TRUE(id_reused.bitwise_equal(id_fresh));
    }
  }
}

// Float on a PreparedModel, call after call: the bits of a first call on a
// fresh model. Its kernels' table is derived from the double chain (like the
// batched fd's, parallel/batch_eval.hpp), the Chain<float> overload's from the
// float chain, so the two differ in the last bits only: within 1e-4 of the
// largest entry (float's rounding through the 49-entry rows, as above).
TEST(BatchDerivatives, ReusedPreparedModelInFloatGivesTheBitsOfAFreshOne) {
  const Chain<double> model = bundled_arms()[0];
  const PreparedModel reused(model);
  const Chain<float>& model_f = *reused.chain_in<float>();
  for (const auto& [B, t] : {std::pair{37, 2}, std::pair{5, 1}, std::pair{37, 1}}) {
    const Batch b(model, B);
    const std::vector<float> q(b.q.begin(), b.q.end()), v(b.v.begin(), b.v.end()),
        u(b.u.begin(), b.u.end());
    const auto n = static_cast<size_t>(B * b.nv), n2 = n * static_cast<size_t>(b.nv);
    std::vector<std::vector<float>> x(3, std::vector<float>(n + 3 * n2));
    auto out = [&](size_t k) {
      float* p = x[k].data();
      return FdDerivativeOutputs<float>{p, p + n, p + n + n2, p + n + 2 * n2};
    };
    const PreparedModel fresh(model);
    ASSERT_TRUE(
        batch_fd_derivatives<float>(fresh, B, q.data(), v.data(), u.data(), out(0), threads(1))
            .ok());
    ASSERT_TRUE(
        batch_fd_derivatives<float>(reused, B, q.data(), v.data(), u.data(), out(1), threads(t))
            .ok());
    ASSERT_TRUE(
        batch_fd_derivatives<float>(model_f, B, q.data(), v.data(), u.data(), out(2), threads(t))
            .ok());
    EXPECT_EQ(std::memcmp(x[0].data(), x[1].data(), x[0].size() * sizeof(float)), 0) << B;
    float scale = 0, err = 0;
    for (size_t k = 0; k < x[0].size(); ++k) {
      scale = std::max(scale, std::abs(x[0][k]));
      err = std::max(err, std::abs(x[2][k] - x[0][k]));
    }
    EXPECT_LE(err, 1e-4f * std::max(scale, 1.0f)) << B;
  }
}

// Several caller threads on one PreparedModel at once (as Python threads with
// the GIL released), each spreading its batches over two threads of every
// backend and taking its scratch from the model's pool: every caller gets the
// serial bits, the redone (overflowing) states included. (CI runs the
// parallel suite under ThreadSanitizer.)
TEST(BatchDerivatives, ConcurrentCallersOnOnePreparedModelGetTheSerialBits) {
  const Chain<double> model = bundled_arms()[0];
  const PreparedModel prepared(model);
  constexpr int kCallers = 4;
  const int sizes[] = {301, 45};
  std::vector<Batch> batches;
  std::vector<Outputs> serial_fd, serial_id;
  for (int B : sizes) {
    batches.push_back(with_overflowing_states(model, B, {17, 200}));
    const Batch& b = batches.back();
    serial_fd.emplace_back(B, b.nv);
    serial_id.emplace_back(B, b.nv);
    const PreparedModel fresh(model);
    batch_fd_derivatives(fresh, B, b.q.data(), b.v.data(), b.u.data(), serial_fd.back().fd(),
                         threads(1));
    batch_id_derivatives(fresh, B, b.q.data(), b.v.data(), b.u.data(), serial_id.back().id(),
                         threads(1));
  }
  for (Backend backend : available_backends()) {
    SCOPED_TRACE(std::string(backend_name(backend)));
    std::vector<int> mismatches(kCallers, 0);
    std::vector<std::thread> callers;
    for (int c = 0; c < kCallers; ++c)
      callers.emplace_back([&, c] {
        for (int repeat = 0; repeat < 3; ++repeat)
          for (size_t k = 0; k < batches.size(); ++k) {
            const Batch& b = batches[(k + static_cast<size_t>(c)) % batches.size()];
            const size_t i = (k + static_cast<size_t>(c)) % batches.size();
            Outputs fd(b.B, b.nv), id(b.B, b.nv);
            batch_fd_derivatives(prepared, b.B, b.q.data(), b.v.data(), b.u.data(), fd.fd(),
                                 ParallelOptions{2, backend});
            batch_id_derivatives(prepared, b.B, b.q.data(), b.v.data(), b.u.data(), id.id(),
                                 ParallelOptions{2, backend});
            mismatches[static_cast<size_t>(c)] +=
                !fd.bitwise_equal(serial_fd[i]) + !id.bitwise_equal(serial_id[i]);
          }
      });
    for (std::thread& t : callers) t.join();
    for (int c = 0; c < kCallers; ++c) EXPECT_EQ(mismatches[static_cast<size_t>(c)], 0) << c;
  }
}

}  // namespace
}  // namespace soadyn::test
