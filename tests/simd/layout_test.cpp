// The SoA layout (simd/layout.hpp): stride and alignment of owned batches,
// pack / unpack round trips from batch-first row-major arrays, padding lanes
// that replicate the last state, views of sub-ranges, and the blocked
// transposes against the element-by-element definition for every shape up to
// 17 rows × 67 states, strides beyond the batch and each float/double pair.
#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

#include <gtest/gtest.h>

#include "simd/layout.hpp"

namespace soadyn::simd {
namespace {

template <typename S>
std::vector<S> row_major_ramp(std::ptrdiff_t B, std::ptrdiff_t n) {
  std::vector<S> x(static_cast<std::size_t>(B * n));
  for (std::ptrdiff_t b = 0; b < B; ++b)
    for (std::ptrdiff_t j = 0; j < n; ++j)
      x[static_cast<std::size_t>(b * n + j)] = static_cast<S>(1000 * b + j);
  return x;
}

template <typename S>
void check_round_trip() {
  for (std::ptrdiff_t B : {1, 7, 8, 9, 15, 16, 17, 1000}) {
    SCOPED_TRACE("batch " + std::to_string(B));
    const std::ptrdiff_t n = 5;
    const std::vector<S> in = row_major_ramp<S>(B, n);
    SoaBatch<S> x(n, B);
    EXPECT_EQ(x.stride() % kPadLanes<S>, 0);
    EXPECT_GE(x.stride(), B);
    EXPECT_LT(x.stride(), B + kPadLanes<S>);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(x.data()) % 64, 0u);
    x.pack_from(in.data());
    // coordinate j of state b at data[j · stride + b]
    for (std::ptrdiff_t b = 0; b < B; ++b)
      for (std::ptrdiff_t j = 0; j < n; ++j)
        ASSERT_EQ(x.data()[j * x.stride() + b], static_cast<S>(1000 * b + j));
    // padding lanes hold the last state
    for (std::ptrdiff_t b = B; b < x.stride(); ++b)
      for (std::ptrdiff_t j = 0; j < n; ++j) ASSERT_EQ(x(j, b), x(j, B - 1));
    std::vector<S> out(in.size(), S(-1));
    x.unpack_to(out.data());
    EXPECT_EQ(out, in);
  }
}

TEST(SimdLayout, PackUnpackRoundTripDouble) {
  check_round_trip<double>();
}
TEST(SimdLayout, PackUnpackRoundTripFloat) {
  check_round_trip<float>();
}

TEST(SimdLayout, PadLanesAreOneCacheLine) {
  EXPECT_EQ(kPadLanes<double>, 8);
  EXPECT_EQ(kPadLanes<float>, 16);
}

TEST(SimdLayout, ViewsOfCallerMemoryPackWithoutTouchingOtherLanes) {
  // a caller's (3, 10) SoA array; pack states 2 … 5 into lanes 2 … 5
  std::vector<double> mem(30, -1.0);
  const SoaView<double> all{mem.data(), 3, 10, 10};
  const std::vector<double> in = row_major_ramp<double>(4, 3);
  pack(in.data(), all.lanes(2, 4));
  for (std::ptrdiff_t j = 0; j < 3; ++j)
    for (std::ptrdiff_t b = 0; b < 10; ++b)
      EXPECT_EQ(all(j, b), b >= 2 && b < 6 ? static_cast<double>(1000 * (b - 2) + j) : -1.0);
  std::vector<double> out(12);
  unpack<double>(all.lanes(2, 4), out.data());
  EXPECT_EQ(out, in);
}

TEST(SimdLayout, EmptyBatch) {
  SoaBatch<double> x(4, 0);
  EXPECT_EQ(x.batch(), 0);
  EXPECT_EQ(x.stride(), 0);
  x.pack_from(nullptr);
}

// A value for (state b, coordinate j) that no float holds exactly (so the
// double → float cases test the rounding) and that differs for every pair.
double value(std::ptrdiff_t b, std::ptrdiff_t j) {
  return static_cast<double>(100 * b + j) + 1.0 / 3.0 +
         std::ldexp(1.0, -40) * static_cast<double>(j);
}

constexpr float kSentinelF = -7.0f;
template <typename T>
T sentinel() {
  return static_cast<T>(kSentinelF);
}

// pack and unpack of every rows × batch up to 17 × 67, at stride = batch and
// stride = batch + 5, against the definitions: out(j, b) = static_cast<S>(x[b ·
// rows + j]) and y[b · rows + j] = static_cast<R>(in(j, b)), bit for bit; the
// lanes ≥ batch and the memory after the row-major array stay untouched.
template <typename R, typename S>
void check_against_definition() {
  for (std::ptrdiff_t rows = 1; rows <= 17; ++rows)
    for (std::ptrdiff_t batch = 1; batch <= 67; ++batch)
      for (std::ptrdiff_t stride : {batch, batch + 5}) {
        SCOPED_TRACE("rows " + std::to_string(rows) + ", batch " + std::to_string(batch) +
                     ", stride " + std::to_string(stride));
        std::vector<R> x(static_cast<std::size_t>(batch * rows));
        for (std::ptrdiff_t b = 0; b < batch; ++b)
          for (std::ptrdiff_t j = 0; j < rows; ++j)
            x[static_cast<std::size_t>(b * rows + j)] = static_cast<R>(value(b, j));

        std::vector<S> soa(static_cast<std::size_t>(rows * stride), sentinel<S>());
        pack(x.data(), SoaView<S>{soa.data(), rows, batch, stride});
        for (std::ptrdiff_t j = 0; j < rows; ++j)
          for (std::ptrdiff_t b = 0; b < stride; ++b)
            ASSERT_EQ(soa[static_cast<std::size_t>(j * stride + b)],
                      b < batch ? static_cast<S>(x[static_cast<std::size_t>(b * rows + j)])
                                : sentinel<S>())
                << "pack: row " << j << ", lane " << b;

        // unpack from an SoA array of S filled independently of pack
        std::vector<S> in(static_cast<std::size_t>(rows * stride), sentinel<S>());
        for (std::ptrdiff_t j = 0; j < rows; ++j)
          for (std::ptrdiff_t b = 0; b < batch; ++b)
            in[static_cast<std::size_t>(j * stride + b)] = static_cast<S>(value(b, j) + 0.25);
        std::vector<R> y(static_cast<std::size_t>(batch * rows + 3), sentinel<R>());
        unpack<S>(SoaConstView<S>{in.data(), rows, batch, stride}, y.data());
        for (std::ptrdiff_t b = 0; b < batch; ++b)
          for (std::ptrdiff_t j = 0; j < rows; ++j)
            ASSERT_EQ(y[static_cast<std::size_t>(b * rows + j)],
                      static_cast<R>(in[static_cast<std::size_t>(j * stride + b)]))
                << "unpack: state " << b << ", row " << j;
        for (std::size_t k = static_cast<std::size_t>(batch * rows); k < y.size(); ++k)
          ASSERT_EQ(y[k], sentinel<R>()) << "unpack wrote past the array";

        // round trip through S: exact unless S is narrower than R
        std::vector<R> back(x.size());
        unpack<S>(SoaConstView<S>{soa.data(), rows, batch, stride}, back.data());
        for (std::size_t k = 0; k < x.size(); ++k)
          ASSERT_EQ(back[k], static_cast<R>(static_cast<S>(x[k]))) << "round trip, value " << k;
      }
}

TEST(SimdLayout, PackUnpackDoubleDoubleMatchDefinition) {
  check_against_definition<double, double>();
}
TEST(SimdLayout, PackUnpackFloatFloatMatchDefinition) {
  check_against_definition<float, float>();
}
TEST(SimdLayout, PackUnpackDoubleFloatMatchDefinition) {
  check_against_definition<double, float>();
}
TEST(SimdLayout, PackUnpackFloatDoubleMatchDefinition) {
  check_against_definition<float, double>();
}

}  // namespace
}  // namespace soadyn::simd
