// InertiaParameters (core/inertia_parameters.hpp) against the dense 6×6 forms
// it replaces: the round trip to a symmetric M(O), M(O) x, and the congruence
// φ M φ* (Eq. 25) against Transform::inertia_to_parent on random bodies and
// rigid transforms.
#include "core/inertia_parameters.hpp"

#include <gtest/gtest.h>

#include <random>

#include "core/inertia.hpp"
#include "tests/support/matchers.hpp"

namespace soadyn::test {
namespace {

struct Random {
  std::mt19937_64 rng;
  double uniform(double lo, double hi) { return std::uniform_real_distribution<>(lo, hi)(rng); }
  Vec3<double> vec(double r) { return {uniform(-r, r), uniform(-r, r), uniform(-r, r)}; }
  // A rigid body: mass, centre of mass and a positive definite 𝔍(C).
  RigidInertia<double> body() {
    const Vec3<double> d(uniform(0.01, 1), uniform(0.01, 1), uniform(0.01, 1));
    const Mat3<double> Q = Eigen::Quaterniond::UnitRandom().toRotationMatrix();
    return {uniform(0.1, 5), vec(0.5), Q * d.asDiagonal() * Q.transpose()};
  }
  Transform<double> transform() {
    return {Eigen::Quaterniond::UnitRandom().toRotationMatrix(), vec(1.0)};
  }
};

// Each entry of the results is a sum of at most ~10 products of numbers of
// size ≤ 5 (masses, offsets ≤ 1.7 m): a few ε of max|M|; 32 ε is wide and a
// wrong term is O(1).
constexpr double kTol = 32 * kEps<double>;

TEST(InertiaParameters, RoundTripsTheSpatialInertia) {
  Random r{std::mt19937_64(1)};
  for (int t = 0; t < 20; ++t) {
    const Mat6<double> M_cached = r.body().spatial_matrix();  // symmetric to rounding
    const Mat6<double> M = (M_cached + M_cached.transpose()) / 2;
    Mat6<double> back;
    InertiaParameters<double>::from_matrix(M).to_matrix(back);
    EXPECT_EQ(back, M);
  }
}

TEST(InertiaParameters, ProductEqualsTheMatrixProduct) {
  Random r{std::mt19937_64(2)};
  for (int t = 0; t < 20; ++t) {
    const Mat6<double> M = r.body().spatial_matrix();
    Vec6<double> x;
    x << r.vec(1), r.vec(1);
    EXPECT_TRUE(is_near(InertiaParameters<double>::from_matrix(M) * x, (M * x).eval(), kTol));
  }
}

// Eq. 25 on a composite of several bodies carried through several transforms.
TEST(InertiaParameters, ToParentEqualsTheDenseCongruence) {
  Random r{std::mt19937_64(3)};
  for (int t = 0; t < 20; ++t) {
    Mat6<double> dense = r.body().spatial_matrix();
    auto params = InertiaParameters<double>::from_matrix(dense);
    for (int k = 0; k < 4; ++k) {
      const Transform<double> X = r.transform();
      const Mat6<double> M = r.body().spatial_matrix();
      dense = X.inertia_to_parent(dense) + M;
      params = params.to_parent(X);
      params += InertiaParameters<double>::from_matrix(M);
    }
    Mat6<double> fast;
    params.to_matrix(fast);
    EXPECT_TRUE(is_near(fast, dense, kTol));
  }
}

}  // namespace
}  // namespace soadyn::test
