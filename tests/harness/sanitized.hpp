// tests/harness/sanitized.hpp - whether this test executable is the sanitized build's.
//
// AddressSanitizer makes rave 3-20x slower (tests/configure_sanitized.sh). A test whose workload
// only has to be long enough for what it checks (a run slow enough to be killed halfway, an
// estimator slower than a burst of messages) sizes it with kSanitized, so that the sanitized run
// checks the same thing without waiting ten times as long. What a test asserts never depends on
// it.
#pragma once

namespace rave::test {

#if defined(__SANITIZE_ADDRESS__)  // GCC
inline constexpr bool kSanitized = true;
#elif defined(__has_feature)  // clang
#if __has_feature(address_sanitizer)
inline constexpr bool kSanitized = true;
#else
inline constexpr bool kSanitized = false;
#endif
#else
inline constexpr bool kSanitized = false;
#endif

}  // namespace rave::test
