// `fivebar security init|add|show|revoke`: a lab's material for DDS Security with Cyclone's
// builtin plugins (authentication, access control, cryptography): the identity and permissions
// CAs, the signed governance document, the certificate revocation list, and per identity a key, a
// certificate, signed permissions of its role and a complete Cyclone config. Every key,
// certificate and signature is made by the `openssl` tool (deploy/security/README.md).
//
// A lab directory:
//   lab.json                 name, domains, CA validity
//   ca/                      the CAs' private keys and openssl's CA database: never leaves this PC
//   public/                  identity_ca.pem, permissions_ca.pem, governance.xml/.p7s, crl.pem
//   identities/NAME/         key.pem, cert.pem, permissions.xml/.p7s, cyclonedds.xml, identity.json
#include <fcntl.h>
#include <openssl/pem.h>
#include <openssl/x509.h>
#include <spawn.h>
#include <sys/wait.h>
#include <time.h>
#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <iterator>
#include <memory>
#include <nlohmann/json.hpp>
#include <regex>
#include <sstream>
#include <string>
#include <string_view>
#include <vector>

#include "fivebar/cli_support.hpp"
#include "fivebar/commands.hpp"
#include "fivebar/security_commands.hpp"

extern char** environ;

namespace fivebar::cli {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

// ---------------------------------------------------------------- roles

/// Topics of the contract (idl/README.md) by what they carry.
constexpr std::string_view kPlanRequest = "fivebar/plan_request";
constexpr std::string_view kPlanResponse = "fivebar/plan_response";
constexpr std::string_view kRobotDescription = "fivebar/robot_description";
constexpr std::string_view kObstacleCommand = "fivebar/obstacle_command";
constexpr std::string_view kObstacleReply = "fivebar/obstacle_reply";
constexpr std::string_view kObstacleSet = "fivebar/obstacle_set";
constexpr std::string_view kJointSpaceMap = "fivebar/joint_space_map";
constexpr std::string_view kExecutionCommand = "fivebar/execution_command";
constexpr std::string_view kExecutionAck = "fivebar/execution_ack";
constexpr std::string_view kExecutionStatus = "fivebar/execution_status";
constexpr std::string_view kJointState = "fivebar/joint_state";
constexpr std::string_view kJointStateMonitor = "fivebar/joint_state_monitor";
constexpr std::string_view kServiceStatus = "fivebar/service_status";
constexpr std::string_view kLoggerCommand = "fivebar/logger_command";
constexpr std::string_view kLoggerReply = "fivebar/logger_reply";
constexpr std::string_view kLoggerStatus = "fivebar/logger_status";
constexpr std::string_view kAnyTopic = "*";

/// Commands (a client asks) and replies (a service answers): encrypted on the wire.
constexpr std::array<std::string_view, 8> kCommandAndReplyTopics{
    kPlanRequest,     kPlanResponse,  kExecutionCommand, kExecutionAck,
    kObstacleCommand, kObstacleReply, kLoggerCommand,    kLoggerReply};
/// Everything else of the contract: what a replay may republish.
constexpr std::array<std::string_view, 12> kReplayableTopics{
    kPlanResponse,      kRobotDescription, kObstacleReply,   kObstacleSet,
    kJointSpaceMap,     kExecutionAck,     kExecutionStatus, kJointState,
    kJointStateMonitor, kServiceStatus,    kLoggerReply,     kLoggerStatus};

/// Where a rule applies: the live (default) partition only, any partition, or `replay` only.
enum class Partitions { Live, Any, Replay };

/// A publish or subscribe rule of a permissions grant.
struct Rule {
  std::vector<std::string_view> topics;
  Partitions partitions = Partitions::Live;
};

/// What an identity of a role may do: the least it needs (issue 19).
struct Role {
  std::string_view name;
  std::string_view description;
  std::vector<Rule> publish;
  std::vector<Rule> subscribe;
};

const std::vector<Role>& roles() {
  static const std::vector<Role> table{
      {"envd",
       "fivebar-envd: robots, obstacle sets and maps; answers obstacle commands",
       {{{kRobotDescription, kObstacleSet, kJointSpaceMap, kObstacleReply, kServiceStatus}}},
       {{{kObstacleCommand}}}},
      {"plannerd",
       "fivebar-plannerd: answers plan requests",
       {{{kPlanResponse, kServiceStatus}}},
       {{{kPlanRequest, kRobotDescription, kObstacleSet, kJointSpaceMap, kJointStateMonitor,
          kServiceStatus}}}},
      {"execd",
       "fivebar-execd: runs one robot, answers execution commands",
       {{{kExecutionAck, kExecutionStatus, kJointState, kJointStateMonitor, kServiceStatus}}},
       {{{kExecutionCommand, kServiceStatus}}}},  // service_status: another execd of its robot
      {"logd",
       "fivebar-logd: records every topic of every partition, answers logger commands",
       {{{kLoggerReply, kLoggerStatus, kServiceStatus}}},
       {{{kAnyTopic}, Partitions::Any}}},
      {"operator",
       "a person or script that plans, executes, sets obstacles and records",
       {{{kPlanRequest, kExecutionCommand, kObstacleCommand, kLoggerCommand}}},
       {{{kAnyTopic}, Partitions::Any}}},
      {"viewer", "reads everything, writes nothing", {}, {{{kAnyTopic}, Partitions::Any}}},
      {"replay",
       "fivebar replay: republishes logs into the 'replay' partition only",
       {{{kReplayableTopics.begin(), kReplayableTopics.end()}, Partitions::Replay}},
       {{{kAnyTopic}, Partitions::Replay}}},
  };
  return table;
}

const Role& find_role(const std::string& name) {
  for (const Role& role : roles()) {
    if (role.name == name) return role;
  }
  std::string names;
  for (const Role& role : roles()) names += (names.empty() ? "" : ", ") + std::string(role.name);
  throw UsageError("--role must be one of " + names + ", got '" + name + "'");
}

// ---------------------------------------------------------------- openssl and files

/// Runs `openssl ARGS...` (no shell); CommandFailed with what it printed unless it exits 0.
std::string openssl(std::vector<std::string> args) {
  args.insert(args.begin(), "openssl");
  std::vector<char*> argv;
  for (std::string& arg : args) argv.push_back(arg.data());
  argv.push_back(nullptr);
  int pipe_fds[2];
  if (::pipe(pipe_fds) != 0) throw CommandFailed("security: cannot create a pipe for openssl");
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  posix_spawn_file_actions_addopen(&actions, STDIN_FILENO, "/dev/null", O_RDONLY, 0);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDOUT_FILENO);
  posix_spawn_file_actions_adddup2(&actions, pipe_fds[1], STDERR_FILENO);
  posix_spawn_file_actions_addclose(&actions, pipe_fds[0]);
  pid_t pid = -1;
  const int error = ::posix_spawnp(&pid, "openssl", &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  ::close(pipe_fds[1]);
  std::string output;
  char buffer[4096];
  for (ssize_t n; (n = ::read(pipe_fds[0], buffer, sizeof buffer)) > 0;)
    output.append(buffer, static_cast<std::size_t>(n));
  ::close(pipe_fds[0]);
  if (error != 0)
    throw CommandFailed("security: cannot run openssl (install the Debian package openssl)");
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    throw CommandFailed("security: openssl " + args[1] + " failed:\n" + output);
  }
  return output;
}

void write_file(const fs::path& path, const std::string& text,
                fs::perms perms = fs::perms::owner_read | fs::perms::owner_write |
                                  fs::perms::group_read | fs::perms::others_read) {
  std::ofstream file(path, std::ios::trunc);
  file << text;
  if (!file.flush()) throw CommandFailed("security: cannot write " + path.string());
  fs::permissions(path, perms);
}

std::string read_text(const fs::path& path) {
  std::ifstream file(path);
  if (!file) throw CommandFailed("security: cannot read " + path.string());
  std::stringstream text;
  text << file.rdbuf();
  return text.str();
}

json read_json(const fs::path& path) {
  return json::parse(read_text(path));
}

std::string xml_escape(std::string_view text) {
  std::string out;
  for (char c : text) {
    switch (c) {
      case '&':
        out += "&amp;";
        break;
      case '<':
        out += "&lt;";
        break;
      case '>':
        out += "&gt;";
        break;
      default:
        out += c;
    }
  }
  return out;
}

/// Cyclone's form of a file URI (a bare path fails with "wrong format").
std::string file_uri(const fs::path& path) {
  return "file:" + path.string();
}

/// Names that go into certificate subjects: Cyclone splits subjects at ',', '/', '|' and '='.
void check_name(const std::string& name, const char* what) {
  static const std::regex allowed("[A-Za-z0-9][A-Za-z0-9_.-]{0,63}");
  if (!std::regex_match(name, allowed)) {
    throw UsageError(std::string(what) + " must be 1-64 characters of A-Z a-z 0-9 _ . - (got '" +
                     name + "')");
  }
}

// ---------------------------------------------------------------- times

using SystemClock = std::chrono::system_clock;

std::string format_utc(SystemClock::time_point when, const char* format) {
  const std::time_t seconds = SystemClock::to_time_t(when);
  std::tm utc{};
  ::gmtime_r(&seconds, &utc);
  char text[32];
  std::strftime(text, sizeof text, format, &utc);
  return text;
}
/// openssl ca -startdate/-enddate.
std::string openssl_time(SystemClock::time_point when) {
  return format_utc(when, "%Y%m%d%H%M%SZ");
}
/// Permissions validity and what `show` prints: ISO 8601 in UTC.
std::string iso_time(SystemClock::time_point when) {
  return format_utc(when, "%Y-%m-%dT%H:%M:%SZ");
}

/// "YYYY-MM-DD" or "YYYY-MM-DDTHH:MM:SSZ" (UTC); UsageError naming the option otherwise.
SystemClock::time_point parse_utc(const std::string& text, const char* option) {
  std::tm utc{};
  const char* end = ::strptime(text.c_str(), "%Y-%m-%dT%H:%M:%S", &utc);
  if (end == nullptr) {
    utc = {};
    end = ::strptime(text.c_str(), "%Y-%m-%d", &utc);
  }
  if (end == nullptr || (*end != '\0' && std::string_view(end) != "Z")) {
    throw UsageError(std::string(option) +
                     " must be YYYY-MM-DD or YYYY-MM-DDTHH:MM:SSZ (UTC), got '" + text + "'");
  }
  return SystemClock::from_time_t(::timegm(&utc));
}

SystemClock::time_point after_days(SystemClock::time_point from, int days) {
  return from + std::chrono::hours(24) * days;
}

// ---------------------------------------------------------------- the lab's layout

struct Lab {
  fs::path dir;

  fs::path ca(const char* file) const { return dir / "ca" / file; }
  fs::path pub(const char* file) const { return dir / "public" / file; }
  fs::path identity(const std::string& name) const { return dir / "identities" / name; }
  fs::path openssl_config() const { return ca("openssl.cnf"); }

  /// The lab of an existing directory; UsageError when `security init` did not make it.
  static Lab open(const std::string& dir) {
    Lab lab{fs::absolute(dir).lexically_normal()};
    if (!fs::is_regular_file(lab.dir / "lab.json")) {
      throw UsageError(lab.dir.string() +
                       " is not a lab directory (make one with `fivebar security init`)");
    }
    return lab;
  }
};

/// openssl's configuration for the identity CA (its database drives revocation and the CRL).
std::string openssl_config_text(const Lab& lab, int crl_days) {
  std::ostringstream text;
  text << "# Made by `fivebar security init`: the identity CA of this lab.\n"
       << "[ ca ]\ndefault_ca = identity_ca\n\n"
       << "[ identity_ca ]\n"
       << "database = " << lab.ca("index.txt").string() << "\n"
       << "serial = " << lab.ca("serial").string() << "\n"
       << "crlnumber = " << lab.ca("crlnumber").string() << "\n"
       << "new_certs_dir = " << lab.ca("issued").string() << "\n"
       << "certificate = " << lab.pub("identity_ca.pem").string() << "\n"
       << "private_key = " << lab.ca("identity_ca_key.pem").string() << "\n"
       << "default_md = sha256\ndefault_days = 365\n"
       // A CRL past its next update fails every peer's check: it lasts as long as the CAs.
       << "default_crl_days = " << crl_days << "\n"
       << "policy = any_subject\nunique_subject = no\ncopy_extensions = none\n"
       << "x509_extensions = identity_certificate\n\n"
       << "[ any_subject ]\norganizationName = supplied\norganizationalUnitName = supplied\n"
       << "commonName = supplied\n\n"
       << "[ identity_certificate ]\nbasicConstraints = CA:FALSE\n"
       << "keyUsage = critical, digitalSignature, keyAgreement\n"
       << "subjectKeyIdentifier = hash\nauthorityKeyIdentifier = keyid\n\n"
       << "[ ca_certificate ]\nbasicConstraints = critical, CA:TRUE\n"
       << "keyUsage = critical, keyCertSign, cRLSign, digitalSignature\nsubjectKeyIdentifier = "
          "hash\n\n"
       << "[ req ]\ndistinguished_name = subject\n[ subject ]\n";
  return text.str();
}

/// An EC P-256 key (Cyclone's builtin authentication takes RSA-2048 or P-256), unencrypted: the
/// config's Password is not a passphrase in Cyclone 0.10.
void make_key(const fs::path& path) {
  openssl({"genpkey", "-algorithm", "EC", "-pkeyopt", "ec_paramgen_curve:prime256v1", "-out",
           path.string()});
  fs::permissions(path, fs::perms::owner_read | fs::perms::owner_write);
}

/// A self-signed CA certificate.
void make_ca(const Lab& lab, const fs::path& key, const fs::path& certificate,
             const std::string& subject, int days) {
  make_key(key);
  openssl({"req", "-config", lab.openssl_config().string(), "-x509", "-new", "-key", key.string(),
           "-out", certificate.string(), "-days", std::to_string(days), "-subj", subject,
           "-extensions", "ca_certificate"});
}

/// S/MIME signature by the permissions CA, as Cyclone's examples make them.
void sign_document(const Lab& lab, const fs::path& xml, const fs::path& signed_document) {
  openssl({"smime", "-sign", "-text", "-in", xml.string(), "-out", signed_document.string(),
           "-signer", lab.pub("permissions_ca.pem").string(), "-inkey",
           lab.ca("permissions_ca_key.pem").string()});
}

void generate_crl(const Lab& lab) {
  openssl({"ca", "-config", lab.openssl_config().string(), "-gencrl", "-out",
           lab.pub("crl.pem").string()});
}

// ---------------------------------------------------------------- documents

/// The highest domain id a governance document may name: DDS Security's schema (and Cyclone's
/// parser, which refuses the whole file otherwise) stops at 230, below RTPS's 232.
constexpr long kMaxSecuredDomain = 230;

struct DomainRange {
  long min = 0;
  long max = kMaxSecuredDomain;
};

DomainRange parse_domains(const std::string& text) {
  static const std::regex range(R"((\d{1,3})(?:-(\d{1,3}))?)");
  std::smatch match;
  if (!std::regex_match(text, match, range))
    throw UsageError("--domains must be A-B or A, got '" + text + "'");
  DomainRange domains{std::stol(match[1]),
                      match[2].matched ? std::stol(match[2]) : std::stol(match[1])};
  if (domains.min > domains.max || domains.max > kMaxSecuredDomain) {
    throw UsageError(
        "--domains must be A-B with 0 <= A <= B <= " + std::to_string(kMaxSecuredDomain) +
        " (DDS Security's governance schema), got '" + text + "'");
  }
  return domains;
}

std::string domains_xml(const DomainRange& domains, const char* indent) {
  return std::string(indent) + "<domains><id_range><min>" + std::to_string(domains.min) +
         "</min><max>" + std::to_string(domains.max) + "</max></id_range></domains>\n";
}

std::string topic_rule(std::string_view expression, const char* metadata, const char* data) {
  std::ostringstream rule;
  rule << "        <topic_rule>\n"
       << "          <topic_expression>" << expression << "</topic_expression>\n"
       << "          <enable_discovery_protection>true</enable_discovery_protection>\n"
       << "          <enable_liveliness_protection>true</enable_liveliness_protection>\n"
       << "          <enable_read_access_control>true</enable_read_access_control>\n"
       << "          <enable_write_access_control>true</enable_write_access_control>\n"
       << "          <metadata_protection_kind>" << metadata << "</metadata_protection_kind>\n"
       << "          <data_protection_kind>" << data << "</data_protection_kind>\n"
       << "        </topic_rule>\n";
  return rule.str();
}

/// How a governance protects the wire. Every profile keeps issue 19's floor: join access control
/// on, no unauthenticated participant, discovery and liveliness encrypted, commands and replies
/// encrypted, every other topic at least signed. Cyclone's kinds: a submessage (metadata) kind
/// covers a writer's DATA, DATA_FRAG and HEARTBEAT and its readers' ACKNACK, one per submessage;
/// a payload (data) kind the serialized sample, once per sample.
struct Protection {
  std::string_view name;
  const char* command_metadata;  ///< commands and replies
  const char* command_data;
  const char* other_metadata;  ///< every other topic
  const char* other_data;
};
constexpr std::array<Protection, 3> kProtections{{
    {"payload", "NONE", "ENCRYPT", "NONE", "SIGN"},
    {"submessage", "ENCRYPT", "NONE", "SIGN", "NONE"},
    {"strict", "SIGN", "ENCRYPT", "NONE", "SIGN"},
}};
constexpr std::string_view kDefaultProtection = "strict";

std::string protection_names() {
  std::string names;
  for (const Protection& protection : kProtections)
    names += (names.empty() ? "" : ", ") + std::string(protection.name);
  return names;
}

const Protection& find_protection(const std::string& name) {
  for (const Protection& protection : kProtections) {
    if (protection.name == name) return protection;
  }
  throw UsageError("--protection must be one of " + protection_names() + ", got '" + name + "'");
}

/// The governance of a lab (deploy/security/README.md): the first rule that matches a topic
/// applies, commands and replies first.
std::string governance_xml(const std::string& lab_name, const DomainRange& domains,
                           const Protection& protection) {
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      << "<!-- Governance of lab " << lab_name << " (protection " << protection.name
      << "), made by `fivebar security init`. -->\n"
      << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_governance.xsd\">\n"
      << "  <domain_access_rules>\n    <domain_rule>\n"
      << domains_xml(domains, "      ")
      << "      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>\n"
      << "      <enable_join_access_control>true</enable_join_access_control>\n"
      << "      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>\n"
      << "      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>\n"
      << "      <rtps_protection_kind>NONE</rtps_protection_kind>\n"
      << "      <topic_access_rules>\n";
  for (std::string_view topic : kCommandAndReplyTopics)
    xml << topic_rule(topic, protection.command_metadata, protection.command_data);
  xml << topic_rule(kAnyTopic, protection.other_metadata, protection.other_data)
      << "      </topic_access_rules>\n    </domain_rule>\n  </domain_access_rules>\n</dds>\n";
  return xml.str();
}

std::string criteria_xml(const char* kind, const Rule& rule) {
  std::ostringstream xml;
  xml << "        <" << kind << ">\n          <topics>\n";
  for (std::string_view topic : rule.topics) xml << "            <topic>" << topic << "</topic>\n";
  xml << "          </topics>\n";
  // Without <partitions> a rule allows only the default partition: the live one.
  if (rule.partitions != Partitions::Live) {
    xml << "          <partitions><partition>"
        << (rule.partitions == Partitions::Any ? "*" : "replay") << "</partition></partitions>\n";
  }
  xml << "        </" << kind << ">\n";
  return xml.str();
}

/// Subject of an identity's certificate (openssl -subj) and as the permissions name it (RFC 2253).
struct Subject {
  std::string lab;
  std::string role;
  std::string name;
  std::string openssl() const { return "/O=" + lab + "/OU=" + role + "/CN=" + name; }
  std::string rfc2253() const { return "CN=" + name + ",OU=" + role + ",O=" + lab; }
};

std::string permissions_xml(const Subject& subject, const Role& role, const DomainRange& domains,
                            SystemClock::time_point not_before, SystemClock::time_point not_after) {
  std::ostringstream xml;
  xml << "<?xml version=\"1.0\" encoding=\"utf-8\"?>\n"
      << "<!-- Permissions of " << subject.name << " (role " << role.name << ": "
      << xml_escape(role.description) << "), made by `fivebar security add`. -->\n"
      << "<dds xmlns:xsi=\"http://www.w3.org/2001/XMLSchema-instance\" "
         "xsi:noNamespaceSchemaLocation=\"http://www.omg.org/spec/DDS-SECURITY/20170901/"
         "omg_shared_ca_permissions.xsd\">\n"
      << "  <permissions>\n    <grant name=\"" << subject.name << "\">\n"
      << "      <subject_name>" << subject.rfc2253() << "</subject_name>\n"
      << "      <validity><not_before>" << format_utc(not_before, "%Y-%m-%dT%H:%M:%S")
      << "</not_before><not_after>" << format_utc(not_after, "%Y-%m-%dT%H:%M:%S")
      << "</not_after></validity>\n"
      << "      <allow_rule>\n"
      << domains_xml(domains, "        ");
  for (const Rule& rule : role.publish) xml << criteria_xml("publish", rule);
  for (const Rule& rule : role.subscribe) xml << criteria_xml("subscribe", rule);
  xml << "      </allow_rule>\n      <default>DENY</default>\n    </grant>\n  "
         "</permissions>\n</dds>\n";
  return xml.str();
}

/// The `<Security>` section of an identity's Cyclone config.
std::string security_section(const Lab& lab, const fs::path& identity) {
  std::ostringstream xml;
  xml << "    <!-- DDS Security (fivebar security add): Cyclone's builtin plugins. -->\n"
      << "    <Security>\n      <Authentication>\n"
      << "        <IdentityCA>" << xml_escape(file_uri(lab.pub("identity_ca.pem")))
      << "</IdentityCA>\n"
      << "        <IdentityCertificate>" << xml_escape(file_uri(identity / "cert.pem"))
      << "</IdentityCertificate>\n"
      << "        <PrivateKey>" << xml_escape(file_uri(identity / "key.pem")) << "</PrivateKey>\n"
      << "        <CRL>" << xml_escape(file_uri(lab.pub("crl.pem"))) << "</CRL>\n"
      << "      </Authentication>\n      <AccessControl>\n"
      << "        <PermissionsCA>" << xml_escape(file_uri(lab.pub("permissions_ca.pem")))
      << "</PermissionsCA>\n"
      << "        <Governance>" << xml_escape(file_uri(lab.pub("governance.p7s")))
      << "</Governance>\n"
      << "        <Permissions>" << xml_escape(file_uri(identity / "permissions.p7s"))
      << "</Permissions>\n"
      << "      </AccessControl>\n    </Security>\n";
  return xml.str();
}

/// The transport settings of `base` with the security section added at the end of its Domain.
std::string secured_config(const fs::path& base, const std::string& security) {
  std::string text = read_text(base);
  if (text.find("<Security>") != std::string::npos) {
    throw UsageError("--base " + base.string() + " already has a <Security> section");
  }
  const std::size_t end = text.rfind("</Domain>");
  if (end == std::string::npos)
    throw UsageError("--base " + base.string() + " has no <Domain> element");
  const std::size_t line = text.rfind('\n', end);
  text.insert(line == std::string::npos ? end : line + 1, security);
  return text;
}

// ---------------------------------------------------------------- commands

struct InitOptions {
  std::string dir;
  std::string lab = "lab";
  int days = 3650;
  std::string domains = "0-" + std::to_string(kMaxSecuredDomain);
  std::string protection{kDefaultProtection};
};

void run_init(const InitOptions& options) {
  check_name(options.lab, "--lab");
  const Protection& protection = find_protection(options.protection);
  const DomainRange domains = parse_domains(options.domains);
  if (options.days < 1) throw UsageError("--days must be at least 1");
  const Lab lab{fs::absolute(options.dir).lexically_normal()};
  if (fs::exists(lab.dir / "lab.json")) throw UsageError(lab.dir.string() + " already holds a lab");
  for (const char* sub : {"ca/issued", "public", "identities"})
    fs::create_directories(lab.dir / sub);
  fs::permissions(lab.dir / "ca", fs::perms::owner_all);
  write_file(lab.ca("index.txt"), "");
  write_file(lab.ca("serial"), "1000\n");
  write_file(lab.ca("crlnumber"), "1000\n");
  write_file(lab.openssl_config(), openssl_config_text(lab, options.days));
  make_ca(lab, lab.ca("identity_ca_key.pem"), lab.pub("identity_ca.pem"),
          "/O=" + options.lab + "/CN=" + options.lab + " identity CA", options.days);
  make_ca(lab, lab.ca("permissions_ca_key.pem"), lab.pub("permissions_ca.pem"),
          "/O=" + options.lab + "/CN=" + options.lab + " permissions CA", options.days);
  write_file(lab.pub("governance.xml"), governance_xml(options.lab, domains, protection));
  sign_document(lab, lab.pub("governance.xml"), lab.pub("governance.p7s"));
  generate_crl(lab);
  const auto now = SystemClock::now();
  write_file(lab.dir / "lab.json", json{{"lab", options.lab},
                                        {"domains", {domains.min, domains.max}},
                                        {"protection", protection.name},
                                        {"created", iso_time(now)},
                                        {"ca_not_after", iso_time(after_days(now, options.days))}}
                                           .dump(2) +
                                       "\n");
  std::printf(
      "lab %s in %s: identity and permissions CAs, governance (domains %ld-%ld, protection %s), "
      "CRL; add identities with `fivebar security add %s NAME --role ROLE`\n",
      options.lab.c_str(), lab.dir.c_str(), domains.min, domains.max,
      std::string(protection.name).c_str(), options.dir.c_str());
}

struct AddOptions {
  std::string dir;
  std::string name;
  std::string role;
  std::string base = std::string(FIVEBAR_DEPLOY_DIR) + "/cyclonedds/lab.xml";
  int days = 365;
  std::string valid_from;
  std::string valid_until;
};

void run_add(const AddOptions& options) {
  const Lab lab = Lab::open(options.dir);
  check_name(options.name, "NAME");
  const Role& role = find_role(options.role);
  if (!fs::is_regular_file(options.base))
    throw UsageError("--base " + options.base + " is not a file");
  const json lab_info = read_json(lab.dir / "lab.json");
  const fs::path dir = lab.identity(options.name);
  if (fs::exists(dir / "identity.json") &&
      !read_json(dir / "identity.json").value("revoked", false)) {
    throw UsageError("identity " + options.name + " exists: revoke it first to issue it again");
  }
  if (options.days < 1) throw UsageError("--days must be at least 1");
  const auto not_before = options.valid_from.empty()
                              ? SystemClock::now()
                              : parse_utc(options.valid_from, "--valid-from");
  auto not_after = options.valid_until.empty() ? after_days(not_before, options.days)
                                               : parse_utc(options.valid_until, "--valid-until");
  // Nothing verifies after the CAs expire: an identity ends with them at the latest.
  const auto ca_not_after =
      parse_utc(lab_info.at("ca_not_after").get<std::string>(), "ca_not_after of lab.json");
  if (not_after > ca_not_after) {
    std::fprintf(stderr, "fivebar security: %s ends with the lab's CAs at %s\n",
                 options.name.c_str(), iso_time(ca_not_after).c_str());
    not_after = ca_not_after;
  }
  if (not_after <= not_before) throw UsageError("--valid-until must come after --valid-from");
  const Subject subject{lab_info.at("lab").get<std::string>(), options.role, options.name};
  const DomainRange domains{lab_info.at("domains").at(0).get<long>(),
                            lab_info.at("domains").at(1).get<long>()};

  fs::create_directories(dir);
  make_key(dir / "key.pem");
  openssl({"req", "-config", lab.openssl_config().string(), "-new", "-key",
           (dir / "key.pem").string(), "-out", (dir / "cert.csr").string(), "-subj",
           subject.openssl()});
  openssl({"ca", "-config", lab.openssl_config().string(), "-batch", "-notext", "-in",
           (dir / "cert.csr").string(), "-out", (dir / "cert.pem").string(), "-startdate",
           openssl_time(not_before), "-enddate", openssl_time(not_after)});
  fs::remove(dir / "cert.csr");
  write_file(dir / "permissions.xml",
             permissions_xml(subject, role, domains, not_before, not_after));
  sign_document(lab, dir / "permissions.xml", dir / "permissions.p7s");
  write_file(dir / "cyclonedds.xml", secured_config(options.base, security_section(lab, dir)));
  // "serial=1000\n"
  std::string serial = openssl({"x509", "-in", (dir / "cert.pem").string(), "-noout", "-serial"});
  serial = serial.substr(serial.find('=') + 1);
  serial.erase(serial.find_last_not_of("\r\n") + 1);
  write_file(dir / "identity.json", json{{"name", options.name},
                                         {"role", options.role},
                                         {"subject", subject.rfc2253()},
                                         {"serial", serial},
                                         {"not_before", iso_time(not_before)},
                                         {"not_after", iso_time(not_after)},
                                         {"revoked", false}}
                                            .dump(2) +
                                        "\n");
  std::printf("identity %s (role %s) valid %s to %s; run with CYCLONEDDS_URI=file://%s\n",
              options.name.c_str(), options.role.c_str(), iso_time(not_before).c_str(),
              iso_time(not_after).c_str(), (dir / "cyclonedds.xml").c_str());
}

/// The first 6 bytes of the GUID prefix a participant of this certificate has on the wire, as
/// hex: DDS Security derives them from the SHA-256 of the certificate's subject (first bit set,
/// then 47 bits of the hash). Vendors begin the handshake from the lower GUID; empty if the
/// certificate cannot be read.
std::string participant_guid_prefix(const fs::path& certificate) {
  const std::unique_ptr<FILE, int (*)(FILE*)> file(std::fopen(certificate.c_str(), "r"),
                                                   std::fclose);
  if (!file) return {};
  const std::unique_ptr<X509, void (*)(X509*)> cert(
      PEM_read_X509(file.get(), nullptr, nullptr, nullptr), X509_free);
  unsigned char hash[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (!cert ||
      X509_NAME_digest(X509_get_subject_name(cert.get()), EVP_sha256(), hash, &length) != 1 ||
      length < 6) {
    return {};
  }
  std::string prefix;
  for (int i = 0; i < 6; ++i) {
    const unsigned byte =
        i == 0 ? 0x80u | (hash[0] >> 1) : ((hash[i - 1] << 7) | (hash[i] >> 1)) & 0xffu;
    char text[4];
    std::snprintf(text, sizeof text, "%02x", byte);
    prefix += text;
  }
  return prefix;
}

struct ShowOptions {
  std::string dir;
  bool json = false;
};

void run_show(const ShowOptions& options) {
  const Lab lab = Lab::open(options.dir);
  json document = read_json(lab.dir / "lab.json");
  std::vector<json> identities;
  if (fs::is_directory(lab.dir / "identities")) {
    for (const auto& entry : fs::directory_iterator(lab.dir / "identities")) {
      if (!fs::is_regular_file(entry.path() / "identity.json")) continue;
      identities.push_back(read_json(entry.path() / "identity.json"));
      identities.back()["guid_prefix"] = participant_guid_prefix(entry.path() / "cert.pem");
    }
  }
  std::sort(identities.begin(), identities.end(), [](const json& a, const json& b) {
    return a.at("name").get<std::string>() < b.at("name").get<std::string>();
  });
  const std::string now = iso_time(SystemClock::now());
  for (json& identity : identities) {
    const bool expired = identity.at("not_after").get<std::string>() < now;
    identity["state"] = identity.value("revoked", false) ? "revoked"
                        : expired                        ? "expired"
                                                         : "valid";
  }
  document["identities"] = identities;
  if (options.json) {
    print_json(document);
    return;
  }
  std::printf("lab %s, domains %ld-%ld, CAs valid until %s\n",
              document.at("lab").get<std::string>().c_str(),
              document.at("domains").at(0).get<long>(), document.at("domains").at(1).get<long>(),
              document.at("ca_not_after").get<std::string>().c_str());
  std::printf("%-20s %-9s %-8s %-21s %-7s %s\n", "identity", "role", "state", "expires", "serial",
              "guid prefix");
  for (const json& identity : identities) {
    std::printf("%-20s %-9s %-8s %-21s %-7s %s\n", identity.at("name").get<std::string>().c_str(),
                identity.at("role").get<std::string>().c_str(),
                identity.at("state").get<std::string>().c_str(),
                identity.at("not_after").get<std::string>().c_str(),
                identity.at("serial").get<std::string>().c_str(),
                identity.at("guid_prefix").get<std::string>().c_str());
  }
}

struct RevokeOptions {
  std::string dir;
  std::string name;
};

/// The certificate goes on the CRL (every peer that loads the new CRL refuses it in the
/// handshake, whatever copy of its files the identity kept) and its grant leaves the lab.
void run_revoke(const RevokeOptions& options) {
  const Lab lab = Lab::open(options.dir);
  const fs::path dir = lab.identity(options.name);
  if (!fs::is_regular_file(dir / "identity.json"))
    throw UsageError("no identity " + options.name + " in " + lab.dir.string());
  json identity = read_json(dir / "identity.json");
  if (identity.value("revoked", false))
    throw UsageError("identity " + options.name + " is already revoked");
  openssl({"ca", "-config", lab.openssl_config().string(), "-revoke", (dir / "cert.pem").string()});
  generate_crl(lab);
  for (const char* file : {"permissions.xml", "permissions.p7s", "cyclonedds.xml", "key.pem"})
    fs::remove(dir / file);
  identity["revoked"] = true;
  identity["revoked_at"] = iso_time(SystemClock::now());
  write_file(dir / "identity.json", identity.dump(2) + "\n");
  std::printf(
      "revoked %s (serial %s): copy %s to every PC and restart every participant (Cyclone reads "
      "the "
      "CRL only when a participant starts)\n",
      options.name.c_str(), identity.at("serial").get<std::string>().c_str(),
      lab.pub("crl.pem").c_str());
}

/// True when one of the files CYCLONEDDS_URI names (file://, comma separated) has a <Security>.
bool security_configured() {
  const char* uri = std::getenv("CYCLONEDDS_URI");
  if (uri == nullptr) return false;
  std::stringstream list(uri);
  for (std::string item; std::getline(list, item, ',');) {
    item.erase(0, item.find_first_not_of(' '));
    if (item.rfind("file://", 0) != 0) continue;
    std::ifstream file(item.substr(7));
    const std::string text{std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
    if (text.find("<Security>") != std::string::npos) return true;
  }
  return false;
}

}  // namespace

bool refused_by_security(const dds::Error& error) {
  if (error.code() == dds::Retcode::NotAllowedBySecurity) return true;
  return error.code() == dds::Retcode::Error &&
         std::string_view(error.what()).starts_with("create participant") && security_configured();
}

std::vector<std::string> governance_protections() {
  std::vector<std::string> names{std::string(kDefaultProtection)};
  for (const Protection& protection : kProtections) {
    if (protection.name != kDefaultProtection) names.emplace_back(protection.name);
  }
  return names;
}

void register_security_commands(CLI::App& app) {
  CLI::App* security =
      app.add_subcommand("security",
                         "DDS Security for a lab: CAs, governance, identities of roles, revocation "
                         "(deploy/security/README.md)");
  security->require_subcommand(1);

  auto init = std::make_shared<InitOptions>();
  CLI::App* init_command = security->add_subcommand(
      "init", "a lab's identity and permissions CAs, signed governance and CRL");
  init_command->add_option("DIR", init->dir, "the lab directory (made)")->required();
  init_command->add_option("--lab", init->lab, "the lab's name, in every certificate")
      ->capture_default_str();
  init_command->add_option("--days", init->days, "validity of the CAs and the CRL [days]")
      ->capture_default_str();
  init_command->add_option("--domains", init->domains, "DDS domain ids the governance covers, A-B")
      ->capture_default_str();
  init_command
      ->add_option("--protection", init->protection,
                   "how the governance protects the wire: " + protection_names() +
                       " (deploy/security/README.md)")
      ->capture_default_str();
  init_command->callback([init] { run_init(*init); });

  auto add = std::make_shared<AddOptions>();
  CLI::App* add_command = security->add_subcommand(
      "add",
      "a key, certificate, signed permissions and Cyclone config for one identity of a role");
  add_command->add_option("DIR", add->dir, "the lab directory")->required();
  add_command->add_option("NAME", add->name, "the identity (a service on a PC, a person)")
      ->required();
  std::string role_names;
  for (const Role& role : roles())
    role_names += (role_names.empty() ? "" : ", ") + std::string(role.name);
  add_command->add_option("--role", add->role, "one of " + role_names)->required();
  add_command->add_option("--base", add->base, "Cyclone config whose transport settings are kept")
      ->capture_default_str();
  add_command->add_option("--days", add->days, "validity of the certificate and permissions [days]")
      ->capture_default_str();
  add_command->add_option("--valid-from", add->valid_from,
                          "start of validity, YYYY-MM-DD[THH:MM:SSZ] UTC (default now)");
  add_command->add_option("--valid-until", add->valid_until,
                          "end of validity (default: start + --days)");
  add_command->callback([add] { run_add(*add); });

  auto show = std::make_shared<ShowOptions>();
  CLI::App* show_command = security->add_subcommand(
      "show", "the lab's identities, roles, expiry dates and GUID prefixes");
  show_command->add_option("DIR", show->dir, "the lab directory")->required();
  show_command->add_flag("--json", show->json, "one JSON object on stdout");
  show_command->callback([show] { run_show(*show); });

  auto revoke = std::make_shared<RevokeOptions>();
  CLI::App* revoke_command = security->add_subcommand(
      "revoke", "put an identity's certificate on the lab's CRL and remove its grant");
  revoke_command->add_option("DIR", revoke->dir, "the lab directory")->required();
  revoke_command->add_option("NAME", revoke->name, "the identity")->required();
  revoke_command->callback([revoke] { run_revoke(*revoke); });
}

}  // namespace fivebar::cli
