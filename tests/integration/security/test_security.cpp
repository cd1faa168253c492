// DDS Security on a real mesh (issue 19): a lab made by `fivebar security`, fivebar-envd,
// fivebar-plannerd and fivebar-execd secured with nothing but CYCLONEDDS_URI, the CLI as the
// client of each identity; loopback only. Domains 104, 110-119 and 135, one per test.
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "fivebar/contract/catalog.hpp"
#include "fivebar/contract/types.hpp"
#include "fivebar/dds/error.hpp"
#include "fivebar/dds/serialized.hpp"
#include "fivebar/recorder/log_writer.hpp"
#include "fivebar/topics.h"
#include "service_process.hpp"

namespace fivebar::test {
namespace {

namespace fs = std::filesystem;

const std::string kCli = FIVEBAR_CLI;
const std::string kBin = FIVEBAR_BIN_DIR;
const std::string kLoopback = FIVEBAR_SOURCE_DIR "/deploy/cyclonedds/loopback.xml";

/// `fivebar ARGS` as it ran, and its exit code.
CommandResult run_cli(const std::string& config, const std::string& args, int limit = 60) {
  return run_command("env CYCLONEDDS_URI=file://" + config + " " + kCli + " " + args, limit);
}

std::string text_of(const CommandResult& result) {
  return "exit " + std::to_string(result.exit_code) + "\nstdout: " + result.out +
         "\nstderr: " + result.err;
}

/// One test's lab and secured mesh: a lab (CAs, governance for the test's domain) in a scratch
/// directory, identities added with `fivebar security add --base loopback.xml`, the services each
/// run with its own identity's config, and the CLI run as any identity.
class SecureMesh {
 public:
  /// Which domains the lab's governance covers: the test's alone, or `security init`'s default.
  enum class Governance { TestDomain, DefaultDomains };

  explicit SecureMesh(long domain, Governance governance = Governance::TestDomain)
      : domain_(domain), governance_(governance) {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("fivebar_security_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    init(lab_dir(), "fivebar-test");
    for (const char* role : {"envd", "plannerd", "execd", "operator", "viewer", "replay"})
      add(role, role);
  }
  ~SecureMesh() {
    services_.clear();
    if (!::testing::Test::HasFailure()) fs::remove_all(dir_);
  }

  fs::path lab_dir() const { return dir_ / "lab"; }
  const fs::path& dir() const { return dir_; }

  /// `fivebar security init DIR` of a lab named `name`.
  void init(const fs::path& lab, const std::string& name) const {
    const std::string domains = governance_ == Governance::TestDomain
                                    ? " --domains " + std::to_string(domain_)
                                    : std::string{};
    const CommandResult made =
        security("init " + lab.string() + " --lab " + name + " --days 30" + domains);
    ASSERT_EQ(made.exit_code, 0) << text_of(made);
  }
  /// `fivebar security add` of an identity on loopback; extra: more options.
  void add(const std::string& name, const std::string& role, const std::string& extra = "",
           const fs::path& lab = {}) const {
    const CommandResult added =
        security("add " + (lab.empty() ? lab_dir() : lab).string() + " " + name + " --role " +
                 role + " --base " + kLoopback + " " + extra);
    ASSERT_EQ(added.exit_code, 0) << text_of(added);
  }
  CommandResult security(const std::string& args) const {
    return run_command(kCli + " security " + args, 60);
  }

  /// The Cyclone config of an identity of the lab.
  std::string config(const std::string& name, const fs::path& lab = {}) const {
    return ((lab.empty() ? lab_dir() : lab) / "identities" / name / "cyclonedds.xml").string();
  }

  /// A service run as the identity of its role, waited for until it serves.
  ServiceProcess& start(const std::string& service, const std::string& identity,
                        std::vector<std::string> args = {}) {
    ServiceProcess& process =
        launch(kBin + "/" + service, config(identity), std::move(args), identity);
    EXPECT_TRUE(process.wait_for_log("ready: instance")) << process.log_text();
    return process;
  }
  /// A program (path) run with any config (maybe refused), not waited for.
  ServiceProcess& launch(const std::string& program, const std::string& config,
                         std::vector<std::string> args, const std::string& log_name) {
    return spawn({"CYCLONEDDS_URI=file://" + config, program}, std::move(args), log_name);
  }
  /// A program (path) run without CYCLONEDDS_URI, given its identity by `--security DIR` alone.
  ServiceProcess& launch_by_option(const std::string& program, const std::string& identity_dir,
                                   std::vector<std::string> args, const std::string& log_name) {
    args.insert(args.end(), {"--security", identity_dir});
    return spawn({"-u", "CYCLONEDDS_URI", program}, std::move(args), log_name);
  }
  /// envd, plannerd and execd, each secured with its own identity.
  void start_services(bool with_execd = true) {
    start("fivebar-envd", "envd");
    start("fivebar-plannerd", "plannerd", {"--settle", "0.2"});
    if (with_execd) start("fivebar-execd", "execd", {"--robot", "dextar"});
  }

  /// `fivebar ARGS --domain N` with a config (an identity's, or any file).
  CommandResult cli_as(const std::string& config, const std::string& args, int limit = 60) const {
    return run_cli(config, args + " --domain " + std::to_string(domain_), limit);
  }
  CommandResult cli(const std::string& identity, const std::string& args, int limit = 60) const {
    return cli_as(config(identity), args, limit);
  }
  long domain() const { return domain_; }
  /// The index-th process started (start_services: envd, plannerd, execd).
  ServiceProcess& service(std::size_t index) { return *services_.at(index); }

 private:
  /// `env ENV... --domain N ARGS...`, logged to log_name.log; envd keeps its state in the test's
  /// directory (not in the machine's /var/lib/fivebar), unless told.
  ServiceProcess& spawn(std::vector<std::string> env, const std::vector<std::string>& args,
                        const std::string& log_name) {
    env.insert(env.end(), {"--domain", std::to_string(domain_)});
    env.insert(env.end(), args.begin(), args.end());
    const bool envd =
        std::ranges::any_of(env, [](const std::string& a) { return a.ends_with("/fivebar-envd"); });
    if (envd) give_envd_state_dir(env, dir_ / "envd-state");
    services_.push_back(
        std::make_unique<ServiceProcess>("/usr/bin/env", env, dir_ / (log_name + ".log")));
    return *services_.back();
  }

  long domain_;
  Governance governance_;
  fs::path dir_;
  std::vector<std::unique_ptr<ServiceProcess>> services_;
};

/// Start (-150, 225) mm in `--`; a plan to (150, 225) mm, straight line.
const std::string kPlan =
    "plan --start 2.6851336860202,3.131564468392616 --goal 0.15,0.225 --method straight "
    "--json";

/// The names `fivebar status --json` lists.
std::vector<std::string> live_services(const CommandResult& status) {
  std::vector<std::string> names;
  if (status.exit_code != 0) return names;
  const auto document = nlohmann::json::parse(status.out);
  for (const auto& service : document.at("services")) names.push_back(service.at("name"));
  return names;
}

bool contains(const std::string& text, const std::string& what) {
  return text.find(what) != std::string::npos;
}

void replace_all(std::string& text, const std::string& from, const std::string& to) {
  for (auto at = text.find(from); at != std::string::npos; at = text.find(from, at + to.size())) {
    text.replace(at, from.size(), to);
  }
}

TEST(Security, InitMakesSignedGovernanceAndAddMakesACompleteConfigPerRole) {
  SecureMesh mesh(110);
  const fs::path lab = mesh.lab_dir();
  for (const char* file : {"identity_ca.pem", "permissions_ca.pem", "governance.p7s", "crl.pem"}) {
    EXPECT_TRUE(fs::is_regular_file(lab / "public" / file)) << file;
  }
  // The governance is signed by the permissions CA and says what issue 19 asks.
  const CommandResult verified =
      run_command("openssl smime -verify -in " + (lab / "public/governance.p7s").string() +
                  " -CAfile " + (lab / "public/permissions_ca.pem").string());
  ASSERT_EQ(verified.exit_code, 0) << text_of(verified);
  for (const char* rule :
       {"<allow_unauthenticated_participants>false", "<enable_join_access_control>true",
        "<discovery_protection_kind>ENCRYPT", "<liveliness_protection_kind>ENCRYPT"}) {
    EXPECT_TRUE(contains(verified.out, rule)) << rule;
  }
  EXPECT_TRUE(std::regex_search(
      verified.out, std::regex("fivebar/execution_command</topic_expression>"
                               "(?:(?!topic_rule)[\\s\\S])*<data_protection_kind>ENCRYPT")));
  // A viewer's permissions grant no publication, default DENY; its config keeps loopback's
  // transport.
  const std::string permissions = read_all(lab / "identities/viewer/permissions.xml");
  EXPECT_FALSE(contains(permissions, "<publish>"));
  EXPECT_TRUE(contains(permissions, "<default>DENY</default>"));
  const std::string config = read_all(mesh.config("viewer"));
  EXPECT_TRUE(contains(config, "<NetworkInterface name=\"lo\" multicast=\"false\" />"));
  EXPECT_TRUE(contains(
      config, "<Permissions>file:" + (lab / "identities/viewer/permissions.p7s").string()));
  const CommandResult shown = mesh.security("show " + lab.string() + " --json");
  ASSERT_EQ(shown.exit_code, 0) << text_of(shown);
  const auto document = nlohmann::json::parse(shown.out);
  ASSERT_EQ(document.at("identities").size(), 6u);
  for (const auto& identity : document.at("identities")) {
    EXPECT_EQ(identity.at("state"), "valid") << identity.dump();
    EXPECT_EQ(identity.at("name"), identity.at("role"));
  }
  EXPECT_EQ(mesh.security("add " + lab.string() + " someone --role admin").exit_code, 2);
  EXPECT_EQ(mesh.security("add " + lab.string() + " viewer --role viewer").exit_code, 2);
}

TEST(Security, AnOperatorPlansAndExecutesOnASecuredMesh) {
  SecureMesh mesh(111);
  mesh.start_services();
  const CommandResult status = mesh.cli("operator", "status --json");
  const auto names = live_services(status);
  for (const char* service : {"fivebar-envd", "fivebar-plannerd", "fivebar-execd"}) {
    EXPECT_NE(std::find(names.begin(), names.end(), service), names.end()) << service << "\n"
                                                                           << text_of(status);
  }
  const CommandResult plan = mesh.cli("operator", kPlan);
  ASSERT_EQ(plan.exit_code, 0) << text_of(plan);
  EXPECT_EQ(nlohmann::json::parse(plan.out).at("status"), "ok");
  const CommandResult executed = mesh.cli("operator", "execute --goal -100,250 --mm --json", 90);
  ASSERT_EQ(executed.exit_code, 0) << text_of(executed);
  EXPECT_EQ(nlohmann::json::parse(executed.out).at("result"), "succeeded");
}

// Every protection of `init --protection` keeps issue 19's floor: commands and replies encrypted
// (as a payload or as the whole submessage), every other topic at least signed, discovery and
// liveliness encrypted; another name is bad usage.
TEST(Security, EveryGovernanceProtectionEncryptsCommandsAndRepliesAndSignsTheRest) {
  const fs::path dir =
      fs::temp_directory_path() / ("fivebar_protections_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  const auto rule_of = [](const std::string& topic, const std::string& kinds) {
    return std::regex("<topic_expression>" + topic +
                      "</topic_expression>(?:(?!topic_rule)[\\s\\S])*_protection_kind>(?:" + kinds +
                      ")<");
  };
  for (const std::string protection : {"payload", "submessage", "strict"}) {
    const fs::path lab = dir / protection;
    const CommandResult made = run_command(kCli + " security init " + lab.string() +
                                           " --protection " + protection + " --domains 104");
    ASSERT_EQ(made.exit_code, 0) << text_of(made);
    const std::string governance = read_all(lab / "public/governance.xml");
    for (const char* rule :
         {"<discovery_protection_kind>ENCRYPT", "<liveliness_protection_kind>ENCRYPT",
          "<enable_join_access_control>true", "<allow_unauthenticated_participants>false"}) {
      EXPECT_TRUE(contains(governance, rule)) << protection << ": " << rule;
    }
    for (const char* topic :
         {"plan_request", "plan_response", "execution_command", "execution_ack", "obstacle_command",
          "obstacle_reply", "logger_command", "logger_reply"}) {
      EXPECT_TRUE(
          std::regex_search(governance, rule_of("fivebar/" + std::string(topic), "ENCRYPT")))
          << protection << ": " << topic;
    }
    EXPECT_TRUE(std::regex_search(governance, rule_of("\\*", "SIGN|ENCRYPT"))) << protection;
  }
  const CommandResult refused =
      run_command(kCli + " security init " + (dir / "none").string() + " --protection none");
  EXPECT_EQ(refused.exit_code, 2) << text_of(refused);
  EXPECT_TRUE(contains(refused.err, "--protection must be one of ")) << refused.err;
  if (!::testing::Test::HasFailure()) fs::remove_all(dir);
}

// `fivebar bench security`'s joint state CPU per sample counted only the samples a keep-last 1
// reader kept between takes 10 ms apart (about 1 in 10), so its figures were 10 times too high:
// every sample execd wrote in the timed seconds must be counted, however many a loaded machine's
// loop wrote (bench domain 226).
TEST(Security, TheJointStateBenchCountsEverySampleOfTheOneKilohertzStream) {
  const CommandResult bench = run_command(
      kCli + " bench security -- --benchmark_filter=joint_state/plain --benchmark_format=json",
      300);
  ASSERT_EQ(bench.exit_code, 0) << text_of(bench);
  const auto document = nlohmann::json::parse(bench.out);
  ASSERT_EQ(document.at("benchmarks").size(), 1u) << bench.out;
  const auto& row = document.at("benchmarks").at(0);
  ASSERT_FALSE(row.contains("error_message")) << row.dump();
  EXPECT_GT(row.at("samples").get<double>(), 0.0) << row.dump();
  EXPECT_EQ(row.at("samples").get<double>(), row.at("samples_written").get<double>()) << row.dump();
}

// `--security LAB/identities/NAME` instead of CYCLONEDDS_URI: a service and the CLI, started
// without the variable, take their identity's config and plan; a directory without a
// cyclonedds.xml (the lab's own, or none) is bad usage, exit 2, with what to give instead.
TEST(Security, AServiceAndTheCliRunSecuredWithTheSecurityOptionAlone) {
  SecureMesh mesh(104);
  const fs::path identities = mesh.lab_dir() / "identities";
  mesh.launch_by_option(kBin + "/fivebar-envd", identities / "envd", {}, "envd");
  ServiceProcess& plannerd = mesh.launch_by_option(
      kBin + "/fivebar-plannerd", identities / "plannerd", {"--settle", "0.2"}, "plannerd");
  ASSERT_TRUE(plannerd.wait_for_log("ready: instance")) << plannerd.log_text();
  EXPECT_TRUE(contains(plannerd.log_text(), "CYCLONEDDS_URI=file://" + mesh.config("plannerd")))
      << plannerd.log_text();
  const std::string cli = "env -u CYCLONEDDS_URI " + kCli + " ";
  const std::string domain = " --domain " + std::to_string(mesh.domain());
  const CommandResult plan =
      run_command(cli + kPlan + domain + " --security " + (identities / "operator").string(), 60);
  ASSERT_EQ(plan.exit_code, 0) << text_of(plan);
  EXPECT_EQ(nlohmann::json::parse(plan.out).at("status"), "ok");

  for (const fs::path& bad : {mesh.lab_dir(), mesh.dir() / "no-such-identity"}) {
    const CommandResult refused =
        run_command(cli + kPlan + domain + " --security " + bad.string(), 60);
    EXPECT_EQ(refused.exit_code, 2) << text_of(refused);
    EXPECT_TRUE(contains(refused.err, "--security " + bad.string() + ": no cyclonedds.xml there"))
        << refused.err;
    for (const std::string service : {"envd", "plannerd", "execd", "logd"}) {
      const std::string logd_dir = service == "logd" ? " --dir " + mesh.dir().string() : "";
      const CommandResult exited =
          run_command("env -u CYCLONEDDS_URI " + kBin + "/fivebar-" + service + domain + logd_dir +
                          " --security " + bad.string(),
                      30);
      EXPECT_EQ(exited.exit_code, 2) << service << ": " << text_of(exited);
      EXPECT_TRUE(contains(exited.err, "fivebar-" + service + ": --security " + bad.string() +
                                           ": no cyclonedds.xml there"))
          << exited.err;
    }
  }
}

// `security init` without --domains wrote 0-232, beyond the 230 of DDS Security's governance
// schema: Cyclone refused the whole governance file and no secured service started.
TEST(Security, TheDefaultDomainsOfInitMakeAGovernanceTheServicesAccept) {
  SecureMesh mesh(135, SecureMesh::Governance::DefaultDomains);
  mesh.start_services(false);
  EXPECT_EQ(mesh.cli("operator", kPlan).exit_code, 0);

  const CommandResult refused =
      mesh.security("init " + (mesh.dir() / "wide").string() + " --domains 0-232");
  EXPECT_EQ(refused.exit_code, 2) << text_of(refused);
  EXPECT_TRUE(contains(refused.err, "0 <= A <= B <= 230 (DDS Security's governance schema)"))
      << refused.err;
  EXPECT_FALSE(fs::exists(mesh.dir() / "wide" / "public" / "governance.p7s"));
}

TEST(Security, AnUnauthenticatedParticipantSeesNoService) {
  SecureMesh mesh(112);
  mesh.start_services(false);
  ASSERT_FALSE(live_services(mesh.cli("viewer", "status --json")).empty());
  const CommandResult status = mesh.cli_as(kLoopback, "status --json");
  ASSERT_EQ(status.exit_code, 0) << text_of(status);
  EXPECT_TRUE(live_services(status).empty()) << status.out;
  const CommandResult plan = mesh.cli_as(kLoopback, kPlan + " --wait 2");
  EXPECT_EQ(plan.exit_code, 1) << text_of(plan);
  EXPECT_TRUE(contains(plan.err, "no server reads 'fivebar/plan_request'")) << plan.err;
}

TEST(Security, AnIdentityOfAnotherCaIsRefused) {
  SecureMesh mesh(113);
  mesh.start_services(false);
  const fs::path other = mesh.dir() / "other-lab";
  mesh.init(other, "other");
  mesh.add("intruder", "operator", "", other);
  const CommandResult status = mesh.cli_as(mesh.config("intruder", other), "status --json");
  ASSERT_EQ(status.exit_code, 0) << text_of(status);
  EXPECT_TRUE(live_services(status).empty()) << status.out;
  const CommandResult plan = mesh.cli_as(mesh.config("intruder", other), kPlan + " --wait 2");
  EXPECT_EQ(plan.exit_code, 1) << text_of(plan);
  EXPECT_TRUE(contains(plan.err, "no server reads 'fivebar/plan_request'")) << plan.err;
}

/// A copy of an identity whose file `file` (permissions.p7s, or the lab's governance.p7s) has
/// `from` replaced by `to` in its signed text; returns the copy's config.
std::string tampered_copy(const SecureMesh& mesh, const std::string& identity,
                          const std::string& file, const std::string& from, const std::string& to) {
  const fs::path copy = mesh.dir() / ("tampered-" + identity);
  fs::create_directories(copy);
  const fs::path source = mesh.lab_dir() / "identities" / identity;
  std::string config = read_all(source / "cyclonedds.xml");
  const fs::path original =
      file == "governance.p7s" ? mesh.lab_dir() / "public" / file : source / file;
  std::string text = read_all(original);
  const std::size_t at = text.find(from);
  EXPECT_NE(at, std::string::npos) << from;
  if (at != std::string::npos) text.replace(at, from.size(), to);
  std::ofstream(copy / file) << text;
  const std::string uri = "file:" + original.string();
  config.replace(config.find(uri), uri.size(), "file:" + (copy / file).string());
  std::ofstream(copy / "cyclonedds.xml") << config;
  return (copy / "cyclonedds.xml").string();
}

TEST(Security, ATamperedPermissionsFileIsRefused) {
  SecureMesh mesh(114);
  // The viewer grants itself the right to command the robot.
  const std::string config =
      tampered_copy(mesh, "viewer", "permissions.p7s", "<subscribe>",
                    "<publish><topics><topic>*</topic></topics></publish><subscribe>");
  const CommandResult plan = mesh.cli_as(config, kPlan + " --wait 2");
  EXPECT_EQ(plan.exit_code, 1) << text_of(plan);
  EXPECT_TRUE(contains(plan.err, "not allowed by DDS Security")) << plan.err;
  EXPECT_TRUE(contains(plan.err, "Failed to parse PKCS7 SMIME document")) << plan.err;
  ServiceProcess& envd =
      mesh.launch(kBin + "/fivebar-envd",
                  tampered_copy(mesh, "envd", "permissions.p7s", "<publish>",
                                "<publish><topics><topic>*</topic></topics></publish><publish>"),
                  {}, "tampered-envd");
  EXPECT_FALSE(envd.wait_for_log("ready: instance", std::chrono::seconds(20)));
  EXPECT_FALSE(envd.running());
  EXPECT_TRUE(contains(envd.log_text(), "Failed to parse PKCS7 SMIME document")) << envd.log_text();
}

TEST(Security, ATamperedGovernanceFileIsRefused) {
  SecureMesh mesh(115);
  // Telemetry in the clear instead of signed.
  const std::string config = tampered_copy(
      mesh, "viewer", "governance.p7s", "<data_protection_kind>SIGN", "<data_protection_kind>NONE");
  const CommandResult status = mesh.cli_as(config, "status --json");
  EXPECT_EQ(status.exit_code, 1) << text_of(status);
  EXPECT_TRUE(contains(status.err, "not allowed by DDS Security")) << status.err;
  // Cyclone 0.10 names both documents "local permissions" in its message.
  EXPECT_TRUE(contains(status.err, "Failed to parse PKCS7 SMIME document")) << status.err;
}

TEST(Security, AnExpiredCertificateIsRefused) {
  SecureMesh mesh(116);
  mesh.start_services(false);
  mesh.add("expired", "operator", "--valid-from 2020-01-01 --valid-until 2021-01-01");
  const CommandResult shown = mesh.security("show " + mesh.lab_dir().string());
  EXPECT_TRUE(std::regex_search(shown.out, std::regex("expired +operator +expired"))) << shown.out;
  const CommandResult plan = mesh.cli("expired", kPlan + " --wait 2");
  EXPECT_EQ(plan.exit_code, 1) << text_of(plan);
  EXPECT_TRUE(contains(plan.err, "not allowed by DDS Security")) << plan.err;
  EXPECT_TRUE(contains(plan.err, "expired")) << plan.err;
}

TEST(Security, ARevokedIdentityIsRefusedEvenWithItsOldFiles) {
  SecureMesh mesh(117);
  mesh.add("mallory", "operator");
  // Mallory keeps a copy of everything she had: her key, certificate, permissions and the old CRL.
  const fs::path kept = mesh.dir() / "kept";
  fs::create_directories(kept);
  fs::copy(mesh.lab_dir() / "public", kept / "public");
  fs::copy(mesh.lab_dir() / "identities/mallory", kept / "mallory");
  std::string config = read_all(kept / "mallory/cyclonedds.xml");
  replace_all(config, (mesh.lab_dir() / "public").string(), (kept / "public").string());
  replace_all(config, (mesh.lab_dir() / "identities/mallory").string(),
              (kept / "mallory").string());
  std::ofstream(kept / "mallory/cyclonedds.xml") << config;
  const CommandResult revoked = mesh.security("revoke " + mesh.lab_dir().string() + " mallory");
  ASSERT_EQ(revoked.exit_code, 0) << text_of(revoked);
  const CommandResult shown = mesh.security("show " + mesh.lab_dir().string() + " --json");
  const auto lab = nlohmann::json::parse(shown.out);
  for (const auto& identity : lab.at("identities")) {
    EXPECT_EQ(identity.at("state"), identity.at("name") == "mallory" ? "revoked" : "valid");
  }
  // The services start after the revocation: they load the new CRL.
  mesh.start_services(false);
  ServiceProcess& plannerd = mesh.service(1);
  ASSERT_FALSE(live_services(mesh.cli("operator", "status --json")).empty());
  const CommandResult status =
      mesh.cli_as((kept / "mallory/cyclonedds.xml").string(), "status --json");
  ASSERT_EQ(status.exit_code, 0) << text_of(status);
  EXPECT_TRUE(live_services(status).empty()) << status.out;
  const CommandResult plan =
      mesh.cli_as((kept / "mallory/cyclonedds.xml").string(), kPlan + " --wait 2");
  EXPECT_EQ(plan.exit_code, 1) << text_of(plan);
  EXPECT_TRUE(contains(plan.err, "no server reads 'fivebar/plan_request'")) << plan.err;
  // The reason is in the services' logs.
  EXPECT_TRUE(contains(plannerd.log_text(),
                       "certificate revoked; subject: /O=fivebar-test/OU=operator/CN=mallory"))
      << plannerd.log_text();
}

TEST(Security, AViewerMonitorsButCannotPlanOrExecute) {
  SecureMesh mesh(118);
  mesh.start_services();
  const CommandResult before = mesh.cli("viewer", "monitor --once --json");
  ASSERT_EQ(before.exit_code, 0) << text_of(before);
  const auto robot = nlohmann::json::parse(before.out).at("robots").at(0);
  EXPECT_EQ(robot.at("state"), "IDLE") << robot.dump();
  for (const std::string& command : std::vector<std::string>{"execute --goal -100,250 --mm", kPlan,
                                                             "stop", "estop", "obstacles clear"}) {
    const CommandResult refused = mesh.cli("viewer", command, 20);
    EXPECT_EQ(refused.exit_code, 1) << command << "\n" << text_of(refused);
    EXPECT_TRUE(contains(refused.err, "not allowed by DDS Security")) << command << "\n"
                                                                      << refused.err;
  }
  // Nothing moved: the robot rests where it was, no command was ever accepted.
  const CommandResult after = mesh.cli("operator", "monitor --once --json");
  ASSERT_EQ(after.exit_code, 0) << text_of(after);
  const auto now = nlohmann::json::parse(after.out).at("robots").at(0);
  EXPECT_EQ(now.at("state"), "IDLE") << now.dump();
  EXPECT_EQ(now.at("last_command_id"), 0) << now.dump();
  EXPECT_EQ(now.at("q"), robot.at("q"));
}

/// A log of 200 joint states at 1 kHz.
fs::path write_joint_states(const fs::path& dir) {
  const auto file = dir / "run.db3";
  recorder::LogWriter writer(file, {});
  const dds::TopicEntry& entry = *contract::find_topic(fivebar_topic_names_JOINT_STATE);
  writer.add_topic(1, {std::string(entry.name), std::string(entry.type_name), "cdr", ""});
  recorder::Batch batch;
  const std::int64_t t0 = recorder::wall_clock_ns();
  fivebar_JointState state{};
  std::snprintf(state.robot_id, sizeof state.robot_id, "sim");
  for (std::uint64_t i = 0; i < 200; ++i) {
    state.sequence_number = i + 1;
    batch.add(1, t0 + static_cast<std::int64_t>(i) * 1'000'000, dds::serialize(state));
  }
  writer.commit(batch, {});
  writer.close();
  return file;
}

TEST(Security, AReplayIdentityReplaysIntoReplayButCannotWriteTheLivePartition) {
  SecureMesh mesh(119);
  const fs::path run = write_joint_states(mesh.dir());
  // A viewer (this process) reads the replay partition.
  ::setenv("CYCLONEDDS_URI", ("file://" + mesh.config("viewer")).c_str(), 1);
  const dds::Participant viewer(static_cast<dds_domainid_t>(mesh.domain()));
  const dds::Subscriber subscriber(viewer, {"replay"});
  const dds::TopicEntry& entry = *contract::find_topic(fivebar_topic_names_JOINT_STATE);
  const dds::UntypedTopic topic(viewer, entry);
  dds::SerializedReader reader(subscriber, topic, dds::reader_qos(entry.profile).keep_all());
  const CommandResult replayed =
      mesh.cli("replay", "replay " + run.string() +
                             " --rate max --wait-readers 1 --wait 10 --delay 0.5 --json");
  ASSERT_EQ(replayed.exit_code, 0) << text_of(replayed);
  std::size_t received = 0;
  auto count = [](dds::SerializedView, const dds_sample_info_t&) {};
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(10);
  while (received < 200 && std::chrono::steady_clock::now() < deadline) {
    received += reader.take(count).count;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
  EXPECT_EQ(received, 200u);
  // Into another replay partition (the CLI's rule allows it, the replay role does not), and into
  // the live one (a publisher of its own), it is refused.
  const CommandResult elsewhere =
      mesh.cli("replay", "replay " + run.string() + " --partition replay-lab --delay 0");
  EXPECT_EQ(elsewhere.exit_code, 1) << text_of(elsewhere);
  EXPECT_TRUE(contains(elsewhere.err, "not allowed by DDS Security")) << elsewhere.err;
  ServiceProcess& live = mesh.launch(FIVEBAR_TEST_PUBLISHER, mesh.config("replay"),
                                     {"--rate", "1000", "--duration", "1"}, "live-publisher");
  EXPECT_FALSE(live.wait_for_log("\"joint_state\":", std::chrono::seconds(20)));
  EXPECT_FALSE(live.running());
  EXPECT_TRUE(contains(live.log_text(), "DDS_RETCODE_NOT_ALLOWED_BY_SECURITY")) << live.log_text();
}

}  // namespace
}  // namespace fivebar::test
