// Whether this test binary is built with a sanitizer (scripts/sanitize), and
// the size of a random sweep there.
//
// A sweep over thousands of random states asserts worst-case errors and flag
// counts; the normal ctest run does that at full size. Under ASan + UBSan or
// TSan a state costs 10-50x more, and what the sanitizer checks (every
// memory access, every overflow, every race) is the same code path on each
// state, so a tenth of the sweep exercises it as well.
#pragma once

namespace soadyn::test {

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

// The number of states of a sweep of n: n, or n / 10 under a sanitizer.
constexpr int sweep_states(int n) {
  return kSanitized ? n / 10 : n;
}

}  // namespace soadyn::test
