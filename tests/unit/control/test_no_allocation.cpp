// The loop calls (Supervisor::step and the commands, ComputedTorque::compute, the plant's
// advance/read/write) must not allocate: a replaced global operator new counts allocations.
#include <gtest/gtest.h>

#include "allocation_counter.hpp"
#include "control_support.hpp"

using namespace fivebar::control;
using namespace fivebar::control::testing;

namespace {

TEST(NoAllocation, LoopCallsDoNotAllocate) {
  fivebar::test::count_allocations_of_this_thread();
  const DynamicModel model(fivebar::model::dextar());
  PlantOptions options;
  options.encoder_noise = 0.5;
  Plant plant(fivebar::model::dextar(), options, kHome);
  Supervisor supervisor(model, ControllerOptions{}, SupervisorConfig{}, encoders_of(options));
  const Joints away = kHome + Joints(0.5, 0.5);
  Trajectory out = straight(kHome, away, 150.0, model);
  append(out, straight(away, kHome, 150.0, model));
  PreparedTrajectory prepared;
  supervisor.step(0.0, plant.read_encoders().counts);
  ASSERT_TRUE(supervisor.prepare(out, supervisor.position(), true, prepared).ok());

  const long before = fivebar::test::counted_allocations();
  ASSERT_GT(before, 0);  // the counter sees the allocations of the set-up
  const auto cycle = [&](int steps) {
    for (int k = 0; k < steps; ++k) {
      const auto reading = plant.read_encoders();
      supervisor.heartbeat(reading.time);
      const StepOutput o = supervisor.step(reading.time, reading.counts);
      o.drives_enabled ? plant.enable() : plant.disable();
      plant.write_torque(o.torque);
      plant.advance(kPeriod);
    }
  };
  plant.advance(kPeriod);
  ASSERT_TRUE(supervisor.execute(prepared, plant.time()).ok());
  cycle(700);  // executing, looping
  supervisor.stop();
  cycle(300);  // stopping, holding
  supervisor.estop();
  cycle(5);
  supervisor.reset();
  supervisor.hold();
  cycle(5);
  EXPECT_EQ(fivebar::test::counted_allocations() - before, 0);
  EXPECT_EQ(supervisor.state(), SupervisorState::Holding);
}

}  // namespace
