// Internal to the project: whether this translation unit is built with a sanitizer, which brings
// its own allocator and its own handlers of fatal signals (cli::tune_allocator and
// cli::Hdf5Deadline step aside for them). GCC says so with __SANITIZE_*__, clang with
// __has_feature.
#pragma once

#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define CDMP_SANITIZED 1
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define CDMP_SANITIZED 1
#endif
#endif
