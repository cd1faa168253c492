// An ExecutionCommand as it comes off the wire: Cyclone's sertype decodes the bytes, then
// execd's part before the loop: the command kind, and for EXECUTE the points and the
// executor's check of the trajectory against the robot at its home position.
#include "cyclone_sertype.hpp"
#include "fivebar/drives/simulated_drive.hpp"
#include "fivebar/execution/executor.hpp"
#include "fivebar/model/robot_model.hpp"
#include "fivebar/wire/execution.hpp"
#include "fuzz_support.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  namespace execution = fivebar::execution;
  static const ddsi_sertype* const type =
      fivebar::fuzz::cyclone_sertype<fivebar_ExecutionCommand>("fuzz/execution_command");
  static const fivebar::model::RobotModel robot = fivebar::model::dextar();
  static const fivebar::kinematics::Joints home = execution::default_home(robot);
  static fivebar::drives::SimulatedDrive drive(robot, {}, home);
  static const execution::Executor executor(robot, {}, drive);
  fivebar::dds::Sample<fivebar_ExecutionCommand> command;
  if (!fivebar::fuzz::decode_like_a_reader(type, fivebar::fuzz::bytes_of(data, size), command))
    return 0;
  const auto kind = fivebar::wire::command_kind_from_wire(command->kind);
  if (!kind || *kind != execution::CommandKind::Execute) return 0;
  fivebar::trajectory::Trajectory candidate;
  candidate.points = fivebar::wire::points_from_wire(command->points);
  fivebar::control::PreparedTrajectory prepared;
  static_cast<void>(executor.prepare(std::move(candidate), home, command->repeat, prepared));
  return 0;
}
