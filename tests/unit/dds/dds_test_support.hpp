#pragma once

#include <cstdlib>

#include <dds/dds.h>

namespace fivebar::dds::test {

/// Every test process talks on loopback only (DESIGN.md §7), set before Cyclone reads it.
inline const bool kLoopbackConfigured = [] {
  return setenv("CYCLONEDDS_URI", "file://" FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml",
                1) == 0;
}();

/// Domain ids of the DDS unit tests: each test its own, so ctest -j runs them side by side.
constexpr dds_domainid_t domain(int test_index) {
  return static_cast<dds_domainid_t>(150 + test_index);
}

}  // namespace fivebar::dds::test
