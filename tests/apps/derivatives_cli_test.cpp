// `soadyn fd --derivatives` and `soadyn bench derivatives` (docs/derivatives.md,
// "The command line"), run as a child process on models/panda.urdf: the
// columns and their order, the numbers against the core reference's analytical
// derivatives (printed with %.17g; the CLI runs the SIMD kernels, within 1e-12
// of the reference on the Panda, tests/simd/fd_deriv_test.cpp), f32 within float's accuracy,
// failed rows named with exit 3 and nothing written, usage errors; the bench's
// JSON keys and positive rates.
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "core/derivatives_workspace.hpp"
#include "core/forward_dynamics_derivatives.hpp"
#include "core/random_chain.hpp"
#include "io/csv.hpp"
#include "io/model_file.hpp"
#include "tests/support/cli_runner.hpp"
#include "tests/support/matchers.hpp"
#include "tests/support/test_models.hpp"

namespace soadyn::test {
namespace {

const std::string kPanda = "--model '" + model_path("panda.urdf") + "'";

std::string number(double x) {
  char buf[40];
  std::snprintf(buf, sizeof buf, "%.17g", x);
  return buf;
}

class FdDerivativesCli : public ::testing::Test {
 protected:
  Chain<double> panda = load_model(model_path("panda.urdf"));
  std::vector<RandomState> states = {random_state(panda, 5), random_state(panda, 6)};

  std::string input() const {
    std::string in;
    for (const char* g : {"q", "v", "tau"})
      for (int k = 0; k < 7; ++k)
        in += (in.empty() ? "" : ",") + std::string(g) + std::to_string(k);
    in += "\n";
    for (const RandomState& s : states) {
      std::string r;
      for (const VecX<double>* x : {&s.q, &s.v, &s.u})
        for (Eigen::Index k = 0; k < x->size(); ++k) r += (r.empty() ? "" : ",") + number((*x)[k]);
      in += r + "\n";
    }
    return in;
  }
};

// The documented header: qdd<j>, then each matrix row-major as <name><i>_<j>.
std::string expected_header(int nv) {
  std::string h;
  for (int j = 0; j < nv; ++j) h += (h.empty() ? "" : ",") + ("qdd" + std::to_string(j));
  for (const char* m : {"dqdd_dq", "dqdd_dv", "dqdd_dtau"})
    for (int i = 0; i < nv; ++i)
      for (int j = 0; j < nv; ++j)
        h += "," + std::string(m) + std::to_string(i) + "_" + std::to_string(j);
  return h + "\n";
}

TEST_F(FdDerivativesCli, WritesTheThreeMatricesRowMajorAfterQdd) {
  const CliResult r = run_cli("fd --derivatives --threads 2 " + kPanda, input());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  ASSERT_EQ(r.out.substr(0, r.out.find('\n') + 1), expected_header(7));
  const CsvTable t = parse_csv(r.out, "stdout");
  ASSERT_EQ(t.rows.size(), states.size());
  DerivativesWorkspace<double> ws(panda);
  FdDerivatives<double> d(panda);
  for (size_t s = 0; s < states.size(); ++s) {
    forward_dynamics_derivatives(panda, ws, states[s].q, states[s].v, states[s].u, d);
    const std::vector<double>& row = t.rows[s];
    ASSERT_EQ(row.size(), 7u + 3u * 49u);
    for (int j = 0; j < 7; ++j)
      EXPECT_NEAR(row[size_t(j)], d.qdd[j], 1e-12 * d.qdd.lpNorm<Eigen::Infinity>());
    int col = 7;
    for (const MatX<double>* m : {&d.dqdd_dq, &d.dqdd_dv, &d.dqdd_dtau})
      for (int i = 0; i < 7; ++i)
        for (int j = 0; j < 7; ++j)
          EXPECT_NEAR(row[size_t(col++)], (*m)(i, j), 1e-12 * m->lpNorm<Eigen::Infinity>())
              << i << "," << j;
  }
}

// f32: float's derivatives within 1e-3 of double's (docs/derivatives.md
// measures ≤ 6e-6 relative on the arms), relative to each matrix's largest entry.
TEST_F(FdDerivativesCli, Float32IsWithinFloatAccuracy) {
  const CliResult r64 = run_cli("fd --derivatives " + kPanda, input());
  const CliResult r32 = run_cli("fd --derivatives --precision f32 " + kPanda, input());
  ASSERT_EQ(r64.exit_code, 0) << r64.err;
  ASSERT_EQ(r32.exit_code, 0) << r32.err;
  const CsvTable a = parse_csv(r64.out, "f64"), b = parse_csv(r32.out, "f32");
  ASSERT_EQ(a.header, b.header);
  for (size_t s = 0; s < a.rows.size(); ++s)
    for (size_t block = 0; block < 4; ++block) {
      const size_t begin = block == 0 ? 0 : 7 + (block - 1) * 49, end = block == 0 ? 7 : begin + 49;
      double scale = 0, err = 0;
      for (size_t k = begin; k < end; ++k) {
        scale = std::max(scale, std::abs(a.rows[s][k]));
        err = std::max(err, std::abs(a.rows[s][k] - b.rows[s][k]));
      }
      EXPECT_LT(err, 1e-3 * scale) << "row " << s << " block " << block;
    }
}

// A massless tip link: D(k) = H P H* = 0 for its joint (tests/apps/bad_input_test.cpp).
TEST_F(FdDerivativesCli, FailedRowsAreNamedAndNothingIsWritten) {
  const std::string urdf = " --model '" + data_path("bad/massless_tip.urdf") + "'";
  for (const char* precision : {"f64", "f32"}) {
    const CliResult r = run_cli("fd --derivatives --precision " + std::string(precision) + urdf,
                                "q0,q1,v0,v1,tau0,tau1\n0,0,0,0,0,0\n");
    EXPECT_EQ(r.exit_code, 3) << r.err;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_TRUE(contains(r.err,
                         "1 of 1 row failed, nothing written: stdin:2: tiny_joint_inertia: "
                         "joint 'wrist' (link 'tip')"))
        << r.err;
  }
  const CliResult r = run_cli("bench derivatives --batch 8 --seconds 0.01" + urdf);
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_TRUE(contains(r.err, "bench derivatives: 8 of 8 random states failed")) << r.err;
  EXPECT_TRUE(contains(r.err, "no timing is reported")) << r.err;
}

TEST_F(FdDerivativesCli, RefusesWhatItCannotDo) {
  for (const char* args :
       {"--method cholesky", "--precision auto", "--impl simd", "--tol 1e-3", "--explain"}) {
    const CliResult r = run_cli("fd --derivatives " + std::string(args) + " " + kPanda, input());
    EXPECT_EQ(r.exit_code, 2) << args << ": " << r.err;
    EXPECT_TRUE(contains(r.err, "soadyn: error:")) << r.err;
    EXPECT_TRUE(r.out.empty());
  }
  std::string bad = input();
  bad.replace(bad.find('\n') + 1, 3, "nan");  // q0 of the first row
  const CliResult r = run_cli("fd --derivatives " + kPanda, bad);
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(contains(r.err, "stdin:2")) << r.err;
}

TEST(BenchDerivativesCli, PrintsOneJsonLineWithTheDocumentedKeys) {
  for (const char* precision : {"f64", "f32"}) {
    const CliResult r = run_cli("bench derivatives " + kPanda +
                                " --batch 64 --threads 2 --seconds 0.05 --precision " + precision);
    ASSERT_EQ(r.exit_code, 0) << r.err;
    ASSERT_EQ(std::count(r.out.begin(), r.out.end(), '\n'), 1) << r.out;
    for (const char* key :
         {"\"model\":\"panda\"", "\"nv\":7", "\"batch\":64", "\"threads\":2",
          "\"isa\":", "\"backend\":", "\"states_per_s\":", "\"fd_states_per_s\":",
          "\"finite_difference_states_per_s\":", "\"fd_ratio\":", "\"finite_difference_speedup\":"})
      EXPECT_TRUE(contains(r.out, key)) << key << " in " << r.out;
    EXPECT_TRUE(contains(r.out, std::string("\"precision\":\"") + precision + "\"")) << r.out;
    const auto rate = [&](const std::string& key) {
      const size_t at = r.out.find("\"" + key + "\":");
      return at == std::string::npos ? -1.0 : std::stod(r.out.substr(at + key.size() + 3));
    };
    for (const char* key : {"states_per_s", "fd_states_per_s", "finite_difference_states_per_s"})
      EXPECT_GT(rate(key), 0) << key;
  }
  const CliResult bad = run_cli("bench derivatives " + kPanda + " --seconds 0");
  EXPECT_EQ(bad.exit_code, 2) << bad.err;
}

}  // namespace
}  // namespace soadyn::test
