// fivebar-fastdds-plan-client: a client written against eProsima Fast DDS 2.x and the types
// fastddsgen makes from idl/fivebar/*.idl, sharing no code with the fivebar DDS layer: the proof
// that any DDS client can use the mesh (issues 6 and 18). It follows the contract of idl/README.md:
// the topics of each request/reply pair, QoS profile "command" (reliable, volatile, keep-last 1 per
// instance, writer liveliness automatic with a 1 s lease) and nothing else, so Fast DDS's default
// resource limits (10 instances per writer and per reader) apply; key (client_id, request_id or
// command_id); it waits until a server reads its requests and writes replies it reads, sends,
// retries with the same id, and unregisters each request once answered (the instance lifecycle).
//
// With --security DIR/identities/NAME it joins a secured lab (DDS Security, Fast DDS's builtin
// plugins, the files of `fivebar security add`).
//
// Modes: `plan` (default) asks for --calls plans, each reply must have --expect-status (PLAN_OK:
// a trajectory whose times and ends check out) and the last one goes to --out as JSON;
// `execution`, `obstacles` and `logger` send --calls commands (EXECUTE points from -1 s and STOP in
// turn, a REPLACE with an obstacle of negative radius, STOP: cheap for the server, refused or not)
// and need every one answered;
// `monitor` reads --calls samples of fivebar/joint_state_monitor (profile telemetry).
//
// Exit status: 0 every call answered as expected, 1 a reply with another status or a trajectory
// that fails the checks, 2 bad arguments, 3 no server matched or a call without reply, 4 a DDS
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
#include <filesystem>
#include <fstream>
#include <iostream>
#include <map>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include "fivebar/environmentPubSubTypes.h"
#include "fivebar/executionPubSubTypes.h"
#include "fivebar/planPubSubTypes.h"
#include "fivebar/statusPubSubTypes.h"

namespace {

namespace fdds = eprosima::fastdds::dds;
using eprosima::fastrtps::Duration_t;
using Clock = std::chrono::steady_clock;

constexpr const char* kProfile = "fivebar_loopback";

enum Exit { kOk = 0, kNotOk = 1, kUsage = 2, kNoServer = 3, kError = 4 };

enum class Mode { Plan, Execution, Obstacles, Logger, Monitor };

struct Options {
  std::string profile_file;
  int domain = 0;
  Mode mode = Mode::Plan;
  int calls = 1;
  std::string client_id = "fastdds-client";
  std::vector<double> start{0.0, 0.0};  // q1, q3 [rad]
  std::vector<double> goal{0.0, 0.0};   // x, y [m]
  unsigned method = fivebar::METHOD_AUTO;
  double sample_period = 0.0;  // s, 0: the planner's default
  unsigned expect_status = fivebar::PLAN_OK;
  double attempt_timeout = 10.0;  // s
  int attempts = 3;
  double match_timeout = 10.0;    // s
  double heartbeat_period = 0.0;  // s, 0: Fast DDS's default (3 s)
  std::string out;
  std::string security;  ///< identity directory of `fivebar security add` (DIR/identities/NAME)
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

/// The contract's "command" profile (idl/README.md), on the defaults of the XML profile: resource
/// limits are Fast DDS's own.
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
/// The "telemetry" profile of a reader.
void telemetry_qos(fdds::DataReaderQos& qos) {
  qos.reliability().kind = fdds::BEST_EFFORT_RELIABILITY_QOS;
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

/// The id half of a request's or reply's key: request_id, or command_id for execution.
template <class T>
std::uint64_t& id_of(T& sample) {
  if constexpr (requires { sample.command_id(); }) {
    return sample.command_id();
  } else {
    return sample.request_id();
  }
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
  if (std::abs(points.back().time_from_start() - response.duration()) > 1e-9)
    return "last time is not the duration";
  for (const auto* end : {&points.front(), &points.back()}) {
    if (std::abs(end->velocity()[0]) > 1e-6 || std::abs(end->velocity()[1]) > 1e-6)
      return "not at rest at an end";
  }
  return {};
}

nlohmann::json to_json(const fivebar::PlanResponse& response, int attempts) {
  nlohmann::json points = nlohmann::json::array();
  for (const auto& p : response.points()) {
    points.push_back({p.time_from_start(), p.position()[0], p.position()[1], p.velocity()[0],
                      p.velocity()[1], p.acceleration()[0], p.acceleration()[1], p.effort()[0],
                      p.effort()[1]});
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

/// DDS Security with Fast DDS's builtin plugins and the files of a lab identity, laid out as
/// `fivebar security add` writes them: DIR/identities/NAME/{cert,key}.pem and permissions.p7s,
/// the lab's CAs and governance in DIR/public.
void add_security(fdds::DomainParticipantQos& qos, const std::filesystem::path& identity) {
  const std::filesystem::path lab_public = identity.parent_path().parent_path() / "public";
  const auto uri = [](const std::filesystem::path& file) {
    if (!std::filesystem::is_regular_file(file)) {
      throw std::invalid_argument("no security file " + file.string());
    }
    return "file://" + std::filesystem::absolute(file).string();
  };
  const std::vector<std::pair<std::string, std::string>> properties{
      {"dds.sec.auth.plugin", "builtin.PKI-DH"},
      {"dds.sec.auth.builtin.PKI-DH.identity_ca", uri(lab_public / "identity_ca.pem")},
      {"dds.sec.auth.builtin.PKI-DH.identity_certificate", uri(identity / "cert.pem")},
      {"dds.sec.auth.builtin.PKI-DH.private_key", uri(identity / "key.pem")},
      {"dds.sec.access.plugin", "builtin.Access-Permissions"},
      {"dds.sec.access.builtin.Access-Permissions.permissions_ca",
       uri(lab_public / "permissions_ca.pem")},
      {"dds.sec.access.builtin.Access-Permissions.governance", uri(lab_public / "governance.p7s")},
      {"dds.sec.access.builtin.Access-Permissions.permissions", uri(identity / "permissions.p7s")},
      {"dds.sec.crypto.plugin", "builtin.AES-GCM-GMAC"},
  };
  for (const auto& [name, value] : properties) {
    qos.properties().properties().emplace_back(name, value);
  }
}

/// The participant, with its types registered once each.
class Domain {
 public:
  explicit Domain(const Options& options) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    if (factory->load_XML_profiles_file(options.profile_file) != ReturnCode_t::RETCODE_OK) {
      throw std::invalid_argument("cannot load the Fast DDS profile file " + options.profile_file);
    }
    fdds::DomainParticipantQos qos;
    if (factory->get_participant_qos_from_profile(kProfile, qos) != ReturnCode_t::RETCODE_OK) {
      throw std::invalid_argument("no participant profile " + std::string(kProfile));
    }
    if (!options.security.empty()) add_security(qos, options.security);
    owner_.participant = require(factory->create_participant(options.domain, qos),
                                 "participant of profile " + std::string(kProfile));
    publisher_ = require(participant().create_publisher(fdds::PUBLISHER_QOS_DEFAULT), "publisher");
    subscriber_ =
        require(participant().create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT), "subscriber");
  }
  fdds::DomainParticipant& participant() const { return *owner_.participant; }
  fdds::Publisher& publisher() const { return *publisher_; }
  fdds::Subscriber& subscriber() const { return *subscriber_; }

  /// The topic of that name and type (PubSubType: a fastddsgen type support).
  template <class PubSubType>
  fdds::Topic& topic(const std::string& name) {
    fdds::TypeSupport type(new PubSubType());
    if (type.register_type(&participant()) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("cannot register type " + type.get_type_name());
    }
    return *require(participant().create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT),
                    name);
  }

 private:
  Participant owner_;
  fdds::Publisher* publisher_ = nullptr;
  fdds::Subscriber* subscriber_ = nullptr;
};

/// One request/reply pair of the contract, for one call at a time.
template <class RequestPubSub, class ReplyPubSub, class Request, class Reply>
class Requester {
 public:
  Requester(Domain& domain, const std::string& request_topic, const std::string& reply_topic,
            const Options& options)
      : options_(options), request_topic_(request_topic), reply_topic_(reply_topic) {
    fdds::DataWriterQos writer_qos = domain.publisher().get_default_datawriter_qos();
    command_qos(writer_qos);
    // A writer frees an unregistered instance once its readers acknowledged it, and they
    // acknowledge when the writer asks (its heartbeat): at Fast DDS's default period (3 s) and
    // instance limit (10), an 11th call within 3 s finds no instance free.
    if (options.heartbeat_period > 0)
      writer_qos.reliable_writer_qos().times.heartbeatPeriod = duration(options.heartbeat_period);
    writer_ = require(domain.publisher().create_datawriter(
                          &domain.topic<RequestPubSub>(request_topic), writer_qos),
                      "writer on " + request_topic);
    fdds::DataReaderQos reader_qos = domain.subscriber().get_default_datareader_qos();
    command_qos(reader_qos);
    reader_ = require(
        domain.subscriber().create_datareader(&domain.topic<ReplyPubSub>(reply_topic), reader_qos),
        "reader on " + reply_topic);
  }

  /// True once our request writer and our reply reader each have a match (a server).
  bool wait_for_server() const {
    const auto started = Clock::now();
    const auto deadline = started + std::chrono::duration<double>(options_.match_timeout);
    for (;;) {
      fdds::PublicationMatchedStatus writer_status;
      fdds::SubscriptionMatchedStatus reader_status;
      writer_->get_publication_matched_status(writer_status);
      reader_->get_subscription_matched_status(reader_status);
      if (writer_status.current_count > 0 && reader_status.current_count > 0) {
        std::cerr << "fastdds client: server matched after "
                  << std::chrono::duration<double>(Clock::now() - started).count() << " s\n";
        return true;
      }
      if (Clock::now() > deadline) {
        std::cerr << "fastdds client: no server matched on " << request_topic_ << " and "
                  << reply_topic_ << " within " << options_.match_timeout << " s\n";
        return false;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(10));
    }
  }

  /// Sends the request (same id on every attempt) until its reply arrives, then unregisters the
  /// request's instance, as the contract asks. Attempts made, 0 when no reply came.
  int call(Request& request, Reply& reply) {
    request.client_id(options_.client_id);
    id_of(request) = clock_seeded_id();
    for (int attempt = 1; attempt <= options_.attempts; ++attempt) {
      if (!write(request)) {
        // A reader that never acknowledges (e.g. one Fast DDS still counts after it was deleted)
        // keeps every instance taken: the count tells.
        fdds::PublicationMatchedStatus matched;
        writer_->get_publication_matched_status(matched);
        throw std::runtime_error("write to " + request_topic_ + " failed (no free instance), " +
                                 std::to_string(matched.current_count) + " reader(s) matched");
      }
      if (await(request, reply)) {
        if (writer_->unregister_instance(&request, fdds::HANDLE_NIL) != ReturnCode_t::RETCODE_OK) {
          throw std::runtime_error("unregister an answered request on " + request_topic_ +
                                   " failed");
        }
        return attempt;
      }
    }
    std::cerr << "fastdds client: no reply on " << reply_topic_ << " to request " << id_of(request)
              << " after " << options_.attempts << " attempt(s) of " << options_.attempt_timeout
              << " s\n";
    return 0;
  }

 private:
  /// Writes; while every instance of the writer is taken (Fast DDS's default limit: 10), waits for
  /// the readers to acknowledge the unregistrations, which frees them (up to the attempt timeout).
  bool write(Request& request) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(options_.attempt_timeout);
    while (!writer_->write(&request)) {
      const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
      if (remaining <= 0) return false;
      static_cast<void>(writer_->wait_for_acknowledgments(duration(remaining)));
      std::this_thread::sleep_for(
          std::chrono::milliseconds(1));  // the instance is freed after the ack
    }
    return true;
  }

  bool await(Request& request, Reply& reply) {
    const auto deadline = Clock::now() + std::chrono::duration<double>(options_.attempt_timeout);
    for (;;) {
      const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
      if (remaining <= 0 || !reader_->wait_for_unread_message(duration(remaining))) return false;
      fdds::SampleInfo info;
      while (reader_->take_next_sample(&reply, &info) == ReturnCode_t::RETCODE_OK) {
        // Replies to other clients share the topic: only ours counts.
        if (info.valid_data && reply.client_id() == request.client_id() &&
            id_of(reply) == id_of(request)) {
          return true;
        }
      }
    }
  }

  const Options& options_;
  std::string request_topic_;
  std::string reply_topic_;
  fdds::DataWriter* writer_ = nullptr;
  fdds::DataReader* reader_ = nullptr;
};

/// Makes options.calls calls of a requester, each request first passed to prepare(request, call);
/// check(reply, attempts) says whether a reply is as expected (printing why not). Exit status.
template <class Requester, class Request, class Reply, class Check,
          class Prepare = void (*)(Request&, int)>
int call_each(
    Requester& requester, const Options& options, Request& request, Reply& reply,
    const Check& check, const char* what, const Prepare& prepare = [](Request&, int) {}) {
  if (!requester.wait_for_server()) return kNoServer;
  for (int call = 1; call <= options.calls; ++call) {
    prepare(request, call);
    const int attempts = requester.call(request, reply);
    if (attempts == 0) {
      std::cerr << "fastdds client: " << what << " " << call << " of " << options.calls
                << " unanswered\n";
      return kNoServer;
    }
    if (!check(reply, attempts)) {
      std::cerr << "fastdds client: " << what << " " << call << " of " << options.calls << "\n";
      return kNotOk;
    }
  }
  std::cerr << "fastdds client: " << options.calls << " of " << options.calls << " " << what
            << "s answered\n";
  return kOk;
}

int plan(Domain& domain, const Options& options) {
  Requester<fivebar::PlanRequestPubSubType, fivebar::PlanResponsePubSubType, fivebar::PlanRequest,
            fivebar::PlanResponse>
      requester(domain, "fivebar/plan_request", "fivebar/plan_response", options);
  fivebar::PlanRequest request;
  request.start_from_current(false);
  request.start_position({options.start[0], options.start[1]});
  fivebar::Point2 goal;
  goal.x(options.goal[0]);
  goal.y(options.goal[1]);
  request.goal(goal);
  request.goal_mode(fivebar::WM_ANY);
  request.method(static_cast<fivebar::PlanMethod>(options.method));
  request.sample_period(options.sample_period);
  fivebar::PlanResponse response;
  const auto check = [&](const fivebar::PlanResponse& reply, int attempts) {
    if (!options.out.empty()) std::ofstream(options.out) << to_json(reply, attempts).dump() << "\n";
    if (reply.status() != options.expect_status) {
      std::cerr << "fastdds client: status " << reply.status() << ": "
                << reply.message().to_string() << "\n";
      return false;
    }
    if (reply.status() != fivebar::PLAN_OK) return true;
    if (const std::string problem = check_trajectory(reply); !problem.empty()) {
      std::cerr << "fastdds client: trajectory of " << reply.points().size()
                << " points: " << problem << "\n";
      return false;
    }
    std::cerr << "fastdds client: PLAN_OK from " << reply.planner_id().to_string() << ", "
              << reply.points().size() << " points, " << reply.duration() << " s, " << attempts
              << " attempt(s)\n";
    return true;
  };
  return call_each(requester, options, request, response, check, "plan call");
}

/// Sends `command` options.calls times (each a new id, prepared by prepare(command, call)) on a
/// request/reply pair; any reply counts: the commands are chosen to be refused or harmless.
template <class RequestPubSub, class ReplyPubSub, class Request,
          class Prepare = void (*)(Request&, int)>
int command_each(
    Domain& domain, const Options& options, const std::string& request_topic,
    const std::string& reply_topic, Request& command, const char* what,
    const Prepare& prepare = [](Request&, int) {}) {
  using Reply = typename ReplyPubSub::type;
  Requester<RequestPubSub, ReplyPubSub, Request, Reply> requester(domain, request_topic,
                                                                  reply_topic, options);
  Reply reply;
  return call_each(
      requester, options, command, reply, [](const Reply&, int) { return true; }, what, prepare);
}

/// EXECUTE and STOP in turn: the EXECUTE's first point is at -1 s (they must start at 0), so execd
/// refuses it before any torque, and STOP is refused while nothing executes; each is acked.
int execution(Domain& domain, const Options& options) {
  fivebar::ExecutionCommand command;
  fivebar::TrajectoryPoint before_start;
  before_start.time_from_start(-1.0);
  fivebar::TrajectoryPoint at_start;
  const std::vector<fivebar::TrajectoryPoint> refused_points{before_start, at_start};
  return command_each<fivebar::ExecutionCommandPubSubType, fivebar::ExecutionAckPubSubType>(
      domain, options, "fivebar/execution_command", "fivebar/execution_ack", command,
      "execution command", [&](fivebar::ExecutionCommand& next, int call) {
        const bool execute = call % 2 == 1;
        next.kind(execute ? fivebar::COMMAND_EXECUTE : fivebar::COMMAND_STOP);
        next.points(execute ? refused_points : std::vector<fivebar::TrajectoryPoint>{});
      });
}

int obstacles(Domain& domain, const Options& options) {
  fivebar::ObstacleCommand command;
  command.action(fivebar::OBSTACLES_REPLACE);
  fivebar::Obstacle invalid;  // refused before any map is built
  invalid.name("negative");
  invalid.shape(fivebar::SHAPE_CIRCLE);
  invalid.radius(-1.0);
  command.obstacles({invalid});
  return command_each<fivebar::ObstacleCommandPubSubType, fivebar::ObstacleReplyPubSubType>(
      domain, options, "fivebar/obstacle_command", "fivebar/obstacle_reply", command,
      "obstacle command");
}

int logger(Domain& domain, const Options& options) {
  fivebar::LoggerCommand command;
  command.action(fivebar::LOGGER_STOP);
  return command_each<fivebar::LoggerCommandPubSubType, fivebar::LoggerReplyPubSubType>(
      domain, options, "fivebar/logger_command", "fivebar/logger_reply", command, "logger command");
}

/// Reads options.calls samples of the joint state monitor, each call's attempts in time.
int monitor(Domain& domain, const Options& options) {
  fdds::DataReaderQos qos = domain.subscriber().get_default_datareader_qos();
  telemetry_qos(qos);
  fdds::DataReader* reader =
      require(domain.subscriber().create_datareader(
                  &domain.topic<fivebar::JointStatePubSubType>("fivebar/joint_state_monitor"), qos),
              "reader on fivebar/joint_state_monitor");
  const auto deadline =
      Clock::now() + std::chrono::duration<double>(options.match_timeout +
                                                   options.attempt_timeout * options.attempts);
  const auto started = Clock::now();
  int samples = 0;
  fivebar::JointState state;
  fdds::SampleInfo info;
  while (samples < options.calls) {
    const double remaining = std::chrono::duration<double>(deadline - Clock::now()).count();
    if (remaining <= 0 || !reader->wait_for_unread_message(duration(remaining))) {
      std::cerr << "fastdds client: " << samples << " of " << options.calls
                << " joint states read\n";
      return kNoServer;
    }
    const bool first = samples == 0;
    while (reader->take_next_sample(&state, &info) == ReturnCode_t::RETCODE_OK)
      samples += info.valid_data ? 1 : 0;
    if (first && samples > 0) {
      std::cerr << "fastdds client: first joint state after "
                << std::chrono::duration<double>(Clock::now() - started).count() << " s\n";
    }
  }
  std::cerr << "fastdds client: " << samples << " joint states read\n";
  return kOk;
}

int run(const Options& options) {
  Domain domain(options);
  switch (options.mode) {
    case Mode::Plan:
      return plan(domain, options);
    case Mode::Execution:
      return execution(domain, options);
    case Mode::Obstacles:
      return obstacles(domain, options);
    case Mode::Logger:
      return logger(domain, options);
    case Mode::Monitor:
      return monitor(domain, options);
  }
  return kUsage;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app{
      "fivebar-fastdds-plan-client: calls the mesh through Fast DDS at its default resource "
      "limits"};
  Options options;
  app.add_option("--profile", options.profile_file,
                 "Fast DDS XML profile file (profile fivebar_loopback)")
      ->required()
      ->check(CLI::ExistingFile);
  app.add_option("--domain", options.domain, "DDS domain id")->check(CLI::Range(0, 232));
  const std::map<std::string, Mode> modes{{"plan", Mode::Plan},
                                          {"execution", Mode::Execution},
                                          {"obstacles", Mode::Obstacles},
                                          {"logger", Mode::Logger},
                                          {"monitor", Mode::Monitor}};
  app.add_option("--mode", options.mode, "plan, execution, obstacles, logger or monitor")
      ->transform(CLI::CheckedTransformer(modes, CLI::ignore_case));
  app.add_option("--calls", options.calls, "sequential calls (monitor: samples to read)")
      ->check(CLI::PositiveNumber);
  app.add_option("--client-id", options.client_id,
                 "client_id of the requests (at most 64 characters)")
      ->check([](const std::string& id) {
        return id.empty() || id.size() > 64 ? "1 to 64 characters" : "";
      });
  app.add_option("--start", options.start, "plan: start joints q1,q3 [rad]")
      ->delimiter(',')
      ->expected(2);
  app.add_option("--goal", options.goal, "plan: Cartesian goal x,y [m]")
      ->delimiter(',')
      ->expected(2);
  app.add_option("--method", options.method, "plan: PlanMethod value of plan.idl (0: auto)")
      ->check(CLI::Range(0u, unsigned{fivebar::METHOD_CARTESIAN_PATH}));
  app.add_option("--sample-period", options.sample_period,
                 "plan: sample period [s] (0: the planner's)");
  app.add_option("--expect-status", options.expect_status,
                 "plan: PlanStatus value every reply must have")
      ->check(CLI::Range(0u, unsigned{fivebar::PLAN_BUSY}));
  app.add_option("--attempt-timeout", options.attempt_timeout,
                 "wait for the reply of one attempt [s]")
      ->check(CLI::PositiveNumber);
  app.add_option("--attempts", options.attempts, "sends of the same request id")
      ->check(CLI::Range(1, 100));
  app.add_option("--match-timeout", options.match_timeout, "wait for a server to be matched [s]")
      ->check(CLI::PositiveNumber);
  app.add_option("--heartbeat-period", options.heartbeat_period,
                 "request writer's heartbeat period [s] (0: Fast DDS's default, 3 s)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--out", options.out, "plan: JSON file for the last response");
  app.add_option("--security", options.security,
                 "DDS Security with a lab identity: DIR/identities/NAME of `fivebar security add`")
      ->check(CLI::ExistingDirectory);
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
