#pragma once
// RELIEF_TEST_ASAN is defined when the tests are built with AddressSanitizer (GCC's macro or
// Clang's feature test): tests that cap the address space (RLIMIT_AS) skip then, since the
// sanitizer reserves terabytes of it.
#if defined(__SANITIZE_ADDRESS__)
#define RELIEF_TEST_ASAN 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer)
#define RELIEF_TEST_ASAN 1
#endif
#endif
