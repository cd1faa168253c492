#include "fivebar/drives/recorded_run.hpp"

#include "fivebar/contract/types.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/topics.h"

namespace fivebar::drives {

RecordedRun read_recorded_run(const recorder::LogReader& log, const std::string& robot_id) {
  RecordedRun run{robot_id, log.path().string(), {}};
  const recorder::TopicRecord* topic = log.find_topic(fivebar_topic_names_JOINT_STATE);
  if (topic != nullptr) {
    const std::int64_t ids[] = {topic->id};
    auto cursor = log.messages(ids);
    recorder::MessageView message;
    dds::Sample<fivebar_JointState> state;
    double first_stamp = 0.0;
    std::uint64_t last_sequence = 0;
    while (cursor.next(message)) {
      if (!dds::deserialize(message.data, state) || dds::view(state->robot_id) != robot_id) {
        continue;
      }
      if (run.samples.empty()) {
        first_stamp = state->stamp;
      } else if (state->sequence_number <= last_sequence) {
        continue;
      }
      last_sequence = state->sequence_number;
      run.samples.push_back(
          {state->stamp - first_stamp, kinematics::Joints(state->position[0], state->position[1])});
    }
  }
  if (run.samples.empty()) {
    throw recorder::RecorderError(run.source + ": no joint states of robot '" + robot_id + "' on " +
                                  fivebar_topic_names_JOINT_STATE);
  }
  return run;
}

}  // namespace fivebar::drives
