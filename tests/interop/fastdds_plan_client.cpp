// fivebar-fastdds-plan-client: a plan client written against eProsima Fast DDS 2.x and the types
// fastddsgen makes from idl/fivebar/plan.idl, sharing no code with the fivebar DDS layer: the proof
// that any DDS client can use the mesh (issue 6). It follows the contract of idl/README.md: topics
// fivebar/plan_request and fivebar/plan_response, QoS profile "command" (reliable, volatile,
// keep-last 1 per instance, writer liveliness automatic with a 1 s lease), key (client_id,
// request_id); it waits until a planner reads its requests and writes replies it reads, sends, and
// retries with the same request_id. The response goes to --out as JSON for the test to check.
//
// Exit status: 0 PLAN_OK and the trajectory's times and ends check out, 1 another status or a
// trajectory that fails those checks, 2 bad arguments, 3 no planner matched or no reply, 4 a DDS
// error.
#include <CLI/CLI.hpp>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/SampleInfo.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <nlohmann/json.hpp>

#include <chrono>
#include <cmath>
#include <fstream>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fivebar/planPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using Clock = std::chrono::steady_clock;

constexpr const char* kRequestTopic = "fivebar/plan_request";
constexpr const char* kResponseTopic = "fivebar/plan_response";
constexpr const char* kProfile = "fivebar_loopback";

enum Exit { kOk = 0, kNotOk = 1, kUsage = 2, kNoPlanner = 3, kError = 4 };

struct Options {
  std::string profile_file;
  int domain = 0;
  std::string client_id = "fastdds-client";
  std::vector<double> start;  // q1, q3 [rad]
  std::vector<double> goal;   // x, y [m]
  unsigned method = fivebar::METHOD_AUTO;
  double attempt_timeout = 10.0;  // s
  int attempts = 3;
  double match_timeout = 10.0;  // s
  std::string out;
};

/// Owner of the participant and everything in it (delete_contained_entities on destruction).
struct Participant {
  fdds::DomainParticipant* participant = nullptr;
  ~Participant() {
    if (participant == nullptr) return;
    participant->delete_contained_entities();
    fdds::DomainParticipantFactory::get_instance()->delete_participant(participant);
  }
};

template <class T>
T* require(T* entity, const std::string& what) {
  if (entity == nullptr) throw std::runtime_error("cannot create " + what);
  return entity;
}

/// The contract's "command" profile (idl/README.md), on the defaults of the XML profile.
void command_qos(fdds::DataWriterQos& qos) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.reliability().max_blocking_time = Duration_t(1, 0);
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_ALL_HISTORY_QOS;  // writers keep all, readers keep the last
  qos.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
  qos.liveliness().lease_duration = Duration_t(1, 0);
  qos.liveliness().announcement_period = Duration_t(0, 500'000'000);
}
void command_qos(fdds::DataReaderQos& qos) {
  qos.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
  qos.durability().kind = fdds::VOLATILE_DURABILITY_QOS;
  qos.history().kind = fdds::KEEP_LAST_HISTORY_QOS;
  qos.history().depth = 1;
}

Duration_t duration(double seconds) {
  const double whole = std::floor(seconds);
  return Duration_t(static_cast<int32_t>(whole), static_cast<uint32_t>((seconds - whole) * 1e9));
}

std::uint64_t clock_seeded_id() {
  return static_cast<std::uint64_t>(std::chrono::duration_cast<std::chrono::nanoseconds>(
                                        std::chrono::system_clock::now().time_since_epoch())
                                        .count());
}

/// What is wrong with an OK response's trajectory on its own terms, empty when nothing is.
std::string check_trajectory(const fivebar::PlanResponse& response) {
  const auto& points = response.points();
  if (points.size() < 2) return "fewer than 2 points";
  if (points.front().time_from_start() != 0.0) return "does not start at t = 0";
  for (std::size_t i = 1; i < points.size(); ++i) {
    if (!(points[i].time_from_start() > points[i - 1].time_from_start())) {
      return "time does not rise at point " + std::to_string(i);
    }
  }
  if (std::abs(points.back().time_from_start() - response.duration()) > 1e-9) return "last time is not the duration";
  for (const auto* end : {&points.front(), &points.back()}) {
    if (std::abs(end->velocity()[0]) > 1e-6 || std::abs(end->velocity()[1]) > 1e-6) return "not at rest at an end";
  }
  return {};
}

nlohmann::json to_json(const fivebar::PlanResponse& response, int attempts) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : response.points()) {
    points.push_back({p.time_from_start(), p.position()[0], p.position()[1], p.velocity()[0], p.velocity()[1],
                      p.acceleration()[0], p.acceleration()[1], p.effort()[0], p.effort()[1]});
  }
  return {{"client_id", response.client_id().to_string()},
          {"request_id", response.request_id()},
          {"status", static_cast<unsigned>(response.status())},
          {"message", response.message().to_string()},
          {"planner_id", response.planner_id().to_string()},
          {"method", static_cast<unsigned>(response.method())},
          {"duration", response.duration()},
          {"planning_time", response.planning_time()},
          {"environment_version", response.environment_version()},
          {"attempts", attempts},
          {"points", std::move(points)}};
}

class PlanClient {
 public:
  explicit PlanClient(const Options& options) : options_(options) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(options.profile_file) != ReturnCode_t::RETCODE_OK) {
      throw std::invalid_argument("cannot load the Fast DDS profile file " + options.profile_file);
    }
    owner_.participant = require(factory->create_participant_with_profile(options.domain, kProfile),
                                 "participant of profile " + std::string(kProfile));
    fdds::DomainParticipant& participant = *owner_.participant;
    if (request_type_.register_type(&participant) != ReturnCode_t::RETCODE_OK ||
        response_type_.register_type(&participant) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot register the plan types");
    }
    auto* request_topic = require(participant.create_topic(kRequestTopic, request_type_.get_type_name(),
                                                           fdds::TOPIC_QOS_DEFAULT), kRequestTopic);
    auto* response_topic = require(participant.create_topic(kResponseTopic, response_type_.get_type_name(),
                                                            fdds::TOPIC_QOS_DEFAULT), kResponseTopic);
    auto* publisher = require(participant.create_publisher(fdds::PUBLISHER_QOS_DEFAULT), "publisher");
    auto* subscriber = require(participant.create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), "subscriber");
    fdds::DataWriterQos writer_qos = publisher->get_default_datawriter_qos();
    command_qos(writer_qos);
    writer_ = require(publisher->create_datawriter(request_topic, writer_qos), "writer on fivebar/plan_request");
    fdds::DataReaderQos reader_qos = subscriber->get_default_datareader_qos();
    command_qos(reader_qos);
    reader_ = require(subscriber->create_datareader(response_topic, reader_qos), "reader on fivebar/plan_response");
  }

  /// True once our request writer and our response reader each have a match (a planner).
  bool wait_for_planner() const {
    const auto deadline = Clock::now() + std::chrono::duration<double>(options_.match_timeout);
    for (;;) {
      fdds::PublicationMatchedStatus writer_status;
      fdds::SubscriptionMatchedStatus reader_status;
      writer_->get_publication_matched_status(writer_status);
      reader_->get_subscription_matched_status(reader_status);
      if (writer_status.current_count > 0 && reader_status.current_count > 0) return true;
      if (Clock::now() > deadline) return false;
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  /// Sends the request (same id on every attempt) until its response arrives; attempts made, 0 when none came.
  int call(fivebar::PlanRequest& request, fivebar::PlanResponse& response) {
    for (int attempt = 1; attempt <= options_.attempts; ++attempt) {
      if (!writer_->write(&request)) throw std::runtime_error("write to fivebar/plan_request failed");
      if (await(request, response)) return attempt;
    }
    return 0;
  }

 private:
  bool await(const fivebar::PlanRequest& request, fivebar::PlanResponse& response) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(options_.attempt_timeout);
    for (;;) {
      const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
      if (remaining <= 0 || !reader_->wait_for_unread_message(duration(remaining))) return false;
      fdds::SampleInfo info;
      while (reader_->take_next_sample(&response, &info) == ReturnCode_t::RETCODE_OK) {
        // Replies to other clients share the topic: only ours counts.
        if (info.valid_data && response.client_id() == request.client_id() &&
            response.request_id() == request.request_id()) {
          return true;
        }
      }
    }
  }

  const Options& options_;
  Participant owner_;
  fdds::TypeSupport request_type_{new fivebar::PlanRequestPubSubType()};
  fdds::TypeSupport response_type_{new fivebar::PlanResponsePubSubType()};
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

int run(const Options& options) {
  PlanClient client(options);
  if (!client.wait_for_planner()) {
    std::cerr << "fastdds client: no planner matched on " << kRequestTopic << " and " << kResponseTopic
              << " within " << options.match_timeout << " s\n";
    return kNoPlanner;
  }
  fivebar::PlanRequest request;
  request.client_id(options.client_id);
  request.request_id(clock_seeded_id());
  request.start_from_current(false);
  request.start_position({options.start[0], options.start[1]});
  fivebar::Point2 goal;
  goal.x(options.goal[0]);
  goal.y(options.goal[1]);
  request.goal(goal);
  request.goal_mode(fivebar::WM_ANY);
  request.method(static_cast<fivebar::PlanMethod>(options.method));

  fivebar::PlanResponse response;
  const int attempts = client.call(request, response);
  if (attempts == 0) {
    std::cerr << "fastdds client: no reply to request " << request.request_id() << " after " << options.attempts
              << " attempt(s) of " << options.attempt_timeout << " s\n";
    return kNoPlanner;
  }
  std::ofstream(options.out) << to_json(response, attempts).dump() << "\n";
  if (response.status() != fivebar::PLAN_OK) {
    std::cerr << "fastdds client: status " << response.status() << ": " << response.message().to_string() << "\n";
    return kNotOk;
  }
  if (const std::string problem = check_trajectory(response); !problem.empty()) {
    std::cerr << "fastdds client: trajectory of " << response.points().size() << " points: " << problem << "\n";
    return kNotOk;
  }
  std::cerr << "fastdds client: PLAN_OK from " << response.planner_id().to_string() << ", "
            << response.points().size() << " points, " << response.duration() << " s, " << attempts
            << " attempt(s)\n";
  return kOk;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{"fivebar-fastdds-plan-client: requests one plan from the mesh through Fast DDS"};
  Options options;
  app.add_option("--profile", options.profile_file, "Fast DDS XML profile file (profile fivebar_loopback)")
      ->required()->check(CLI::ExistingFile);
  app.add_option("--domain", options.domain, "DDS domain id")->check(CLI::Range(0, 232));
  app.add_option("--client-id", options.client_id, "client_id of the request (at most 64 characters)")
      ->check([](const std::string& id) { return id.empty() || id.size() > 64 ? "1 to 64 characters" : ""; });
  app.add_option("--start", options.start, "start joints q1,q3 [rad]")->required()->delimiter(',')->expected(2);
  app.add_option("--goal", options.goal, "Cartesian goal x,y [m]")->required()->delimiter(',')->expected(2);
  app.add_option("--method", options.method, "PlanMethod value of plan.idl (0: auto)")
      ->check(CLI::Range(0u, unsigned{fivebar::METHOD_CARTESIAN_PATH}));
  app.add_option("--attempt-timeout", options.attempt_timeout, "wait for the reply of one attempt [s]")
      ->check(CLI::PositiveNumber);
  app.add_option("--attempts", options.attempts, "sends of the same request id")->check(CLI::Range(1, 100));
  app.add_option("--match-timeout", options.match_timeout, "wait for a planner to be matched [s]")
      ->check(CLI::PositiveNumber);
  app.add_option("--out", options.out, "JSON file for the response")->required();
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& error) {
    return app.exit(error) == 0 ? kOk : kUsage;
  }
  try {
    return run(options);
  } catch (const std::invalid_argument& error) {
    std::cerr << "fastdds client: " << error.what() << "\n";
    return kUsage;
  } catch (const std::exception& error) {
    std::cerr << "fastdds client: " << error.what() << "\n";
    return kError;
  }
}
