// core/finite.hpp: all_finite against std::isfinite on every length up to 40
// and every position of each kind of non-finite value (the unrolled body and
// the tail loop each see one), in every precision.
#include "core/finite.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <vector>

namespace soadyn {
namespace {

template <typename S>
class AllFinite : public ::testing::Test {};
using Precisions = ::testing::Types<float, double, long double>;
TYPED_TEST_SUITE(AllFinite, Precisions);

TYPED_TEST(AllFinite, AgreesWithIsfiniteAtEveryPositionAndLength) {
  using S = TypeParam;
  using L = std::numeric_limits<S>;
  // finite values whose product with 0 is ±0: the extremes, subnormals, signed zeros
  const S finite[] = {S(1.5), -L::max(), L::max(), L::denorm_min(), -L::min(), S(0), -S(0)};
  const S bad[] = {L::quiet_NaN(), -L::quiet_NaN(), L::infinity(), -L::infinity()};
  for (std::size_t n = 0; n <= 40; ++n) {
    std::vector<S> x(n);
    for (std::size_t i = 0; i < n; ++i) x[i] = finite[i % std::size(finite)];
    EXPECT_TRUE(all_finite(x.data(), n)) << "n = " << n;
    for (std::size_t i = 0; i < n; ++i)
      for (const S b : bad) {
        const S kept = x[i];
        x[i] = b;
        EXPECT_FALSE(all_finite(x.data(), n)) << "n = " << n << ", " << b << " at " << i;
        x[i] = kept;
      }
  }
}

TYPED_TEST(AllFinite, LooksAtTheFirstNEntriesOnly) {
  using S = TypeParam;
  const S x[] = {S(1), S(2), S(3), std::numeric_limits<S>::infinity()};
  EXPECT_TRUE(all_finite(x, 3));
  EXPECT_FALSE(all_finite(x, 4));
}

}  // namespace
}  // namespace soadyn
