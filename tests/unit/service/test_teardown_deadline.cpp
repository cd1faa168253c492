// fivebar::service::run_with_deadline: the DDS teardown of a service, bounded (issue 20).
#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "fivebar/service/runtime.hpp"

namespace fivebar::service {
namespace {

using namespace std::chrono_literals;

TEST(TeardownDeadline, ATeardownThatFinishesInTimeReturnsNormally) {
  const auto logger = make_logger("test", "info");
  bool ran = false;
  run_with_deadline([&] { ran = true; }, 1000ms, *logger, 3);
  EXPECT_TRUE(ran);
}

TEST(TeardownDeadline, AStuckTeardownExitsWithTheServiceStatusAndSaysSo) {
  const auto stuck = [] {
    const auto logger = make_logger("test", "info");
    run_with_deadline([] { std::this_thread::sleep_for(1h); }, 200ms, *logger, 3);
  };
  EXPECT_EXIT(stuck(), ::testing::ExitedWithCode(3),
              "DDS teardown did not finish within 0.2 s: exiting anyway");
}

}  // namespace
}  // namespace fivebar::service
