#pragma once

#include "fivebar/dds/thread_sanitizer.hpp"  // FIVEBAR_THREAD_SANITIZER

namespace fivebar::test {

/// Built with ThreadSanitizer (test.sh's tsan stages): its code runs 5-15 times slower and its
/// shadow memory adds to every process's resident size.
#ifdef FIVEBAR_THREAD_SANITIZER
inline constexpr bool kThreadSanitizer = true;
#else
inline constexpr bool kThreadSanitizer = false;
#endif

/// How many times longer a process runs here than in a plain build: for the durations a test
/// gives a process so that it is still running at a later step, never for a figure it asserts.
inline constexpr int kSlowdown = kThreadSanitizer ? 8 : 1;

/// Resident memory a process has here beyond a plain build's [KiB]: ThreadSanitizer's runtime
/// and shadow memory (about 120 MB for the CLI doing nothing).
inline constexpr long kExtraResidentKiB = kThreadSanitizer ? 256 * 1024 : 0;

}  // namespace fivebar::test
