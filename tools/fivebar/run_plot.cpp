#include "fivebar/run_plot.hpp"

#include <numbers>

#include "fivebar/cli_support.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/plot/figure.hpp"
#include "fivebar/topics.h"

namespace fivebar::cli {
namespace {

using plot::Point;
namespace palette = plot::palette;

std::vector<Point> series(const std::vector<double>& time, const std::vector<double>& values,
                          double scale) {
  std::vector<Point> points(time.size());
  for (std::size_t i = 0; i < time.size(); ++i) points[i] = {time[i], values[i] * scale};
  return points;
}

}  // namespace

RunSeries read_run_series(const recorder::LogReader& log, const std::string& robot_id) {
  const recorder::TopicRecord* topic = log.find_topic(fivebar_topic_names_JOINT_STATE);
  if (topic == nullptr || topic->count == 0)
    topic = log.find_topic(fivebar_topic_names_JOINT_STATE_MONITOR);
  if (topic == nullptr || topic->count == 0) {
    throw UsageError(log.path().string() + ": no joint states (fivebar/joint_state) to plot");
  }
  RunSeries run{topic->info.name, robot_id, {}, {}, {}, {}, {}, {}, {}};
  const std::int64_t ids[] = {topic->id};
  auto cursor = log.messages(ids);
  recorder::MessageView message;
  dds::Sample<fivebar_JointState> state;
  double first_stamp = 0.0;
  while (cursor.next(message)) {
    if (!dds::deserialize(message.data, state)) continue;
    const std::string_view id = dds::view(state->robot_id);
    if (run.robot_id.empty()) run.robot_id = id;
    if (id != run.robot_id) continue;
    if (run.time.empty()) first_stamp = state->stamp;
    run.time.push_back(state->stamp - first_stamp);
    for (int k = 0; k < 2; ++k) {
      run.position[k].push_back(state->position[k]);
      run.desired_position[k].push_back(state->desired_position[k]);
      run.velocity[k].push_back(state->velocity[k]);
      run.desired_velocity[k].push_back(state->desired_velocity[k]);
      run.effort[k].push_back(state->effort[k]);
      run.error[k].push_back(state->position_error[k]);
    }
  }
  if (run.time.empty()) {
    throw UsageError(log.path().string() + ": no decodable joint states of robot '" + run.robot_id +
                     "'");
  }
  return run;
}

void draw_run_figure(const RunSeries& run, const std::string& title, bool degrees,
                     const std::filesystem::path& png) {
  const double angle = degrees ? 180.0 / std::numbers::pi : 1.0;
  const std::string unit = degrees ? "deg" : "rad";
  plot::Figure figure(1600, 1800, 4, 2);
  figure.title(title);
  for (int k = 0; k < 2; ++k) {
    const std::string motor = k == 0 ? "motor 1 (q1)" : "motor 2 (q3)";
    figure.panel(0, k)
        .title(motor + ": position")
        .labels("time [s]", "position [" + unit + "]")
        .polyline(series(run.time, run.desired_position[k], angle), palette::kGrey, 2.5, true,
                  "desired")
        .polyline(series(run.time, run.position[k], angle), palette::kBlue, 1.5, false, "measured");
    figure.panel(1, k)
        .title(motor + ": velocity")
        .labels("time [s]", "velocity [" + unit + "/s]")
        .polyline(series(run.time, run.desired_velocity[k], angle), palette::kGrey, 2.5, true,
                  "desired")
        .polyline(series(run.time, run.velocity[k], angle), palette::kGreen, 1.5, false,
                  "measured");
    figure.panel(2, k)
        .title(motor + ": torque")
        .labels("time [s]", "torque [N m]")
        .polyline(series(run.time, run.effort[k], 1.0), palette::kOrange, 1.5, false, "commanded");
    figure.panel(3, k)
        .title(motor + ": tracking error")
        .labels("time [s]", "desired - measured [" + unit + "]")
        .polyline(series(run.time, run.error[k], angle), palette::kRed, 1.5, false, "error");
  }
  figure.save_png(png);
}

}  // namespace fivebar::cli
