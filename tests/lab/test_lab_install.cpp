// The deployment a lab does (issue 20, deploy/systemd/README.md): `cmake --install` into a
// temporary prefix, then the installed services run in the lab's PCs with their installed units'
// own command lines and environment, and the installed CLI plans and moves the robot from pc4.
// The installed configs' domain 0 is used: the lab's own namespaces keep it apart from any other.

#include <gtest/gtest.h>

#include <fstream>
#include <memory>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "lab_net.hpp"
#include "run_command.hpp"

namespace fivebar::test::lab {
namespace {

namespace fs = std::filesystem;

/// What systemd would run for a unit: ExecStart split at spaces, and the variables of its
/// Environment lines and of its EnvironmentFile (when that file exists).
struct UnitCommand {
  std::vector<std::string> exec;
  std::vector<std::string> environment;  ///< NAME=VALUE

  /// `env NAME=VALUE ... EXEC`: the arguments of /usr/bin/env that run it.
  std::vector<std::string> env_arguments() const {
    std::vector<std::string> arguments = environment;
    arguments.insert(arguments.end(), exec.begin(), exec.end());
    return arguments;
  }
  /// The same as one shell command line (no value here holds a space).
  std::string shell_line(const std::string& program_and_arguments) const {
    std::string line = "env";
    for (const auto& variable : environment) line += " " + variable;
    return line + " " + program_and_arguments;
  }
};

std::vector<std::string> split_words(const std::string& text) {
  std::istringstream stream(text);
  std::vector<std::string> words;
  for (std::string word; stream >> word;) words.push_back(word);
  return words;
}

UnitCommand read_unit(const fs::path& unit_file) {
  UnitCommand command;
  std::ifstream unit(unit_file);
  for (std::string line; std::getline(unit, line);) {
    const auto value_of = [&](const std::string& key) -> std::optional<std::string> {
      if (line.rfind(key + "=", 0) != 0) return std::nullopt;
      return line.substr(key.size() + 1);
    };
    if (const auto exec = value_of("ExecStart")) command.exec = split_words(*exec);
    if (const auto variable = value_of("Environment")) command.environment.push_back(*variable);
    if (auto file = value_of("EnvironmentFile")) {
      if (file->starts_with("-")) file->erase(0, 1);  // "-": optional file
      std::ifstream variables(*file);
      for (std::string variable; std::getline(variables, variable);)
        if (!variable.empty() && variable[0] != '#') command.environment.push_back(variable);
    }
  }
  return command;
}

void replace_line_starting(const fs::path& file, const std::string& start,
                           const std::string& line) {
  std::ifstream in(file);
  std::string text, current;
  while (std::getline(in, current)) text += (current.rfind(start, 0) == 0 ? line : current) + "\n";
  in.close();
  std::ofstream(file) << text;
}

class LabInstall : public ::testing::Test {
 protected:
  void SetUp() override {
    if (const auto reason = lab_unavailable()) GTEST_SKIP() << *reason;
    prefix_ = fs::temp_directory_path() / ("fivebar_LabInstall_" + std::to_string(::getpid()));
    fs::remove_all(prefix_);
  }
  void TearDown() override {
    if (!HasFailure()) fs::remove_all(prefix_);
  }

  CommandResult install() const {
    return run_command("cmake --install " FIVEBAR_BUILD_DIR " --prefix " + prefix_.string(), 120);
  }
  fs::path unit(const std::string& service) const {
    return prefix_ / "lib/systemd/system" / ("fivebar-" + service + ".service");
  }
  fs::path config(const std::string& name) const { return prefix_ / "etc/fivebar" / name; }

  fs::path prefix_;
};

TEST_F(LabInstall, PutsEveryFileWhereTheUnitsExpectItAndKeepsEditedConfigs) {
  const CommandResult installed = install();
  ASSERT_EQ(installed.exit_code, 0) << installed.out << installed.err;
  for (const char* service : {"envd", "plannerd", "execd", "logd", "bridge"}) {
    const UnitCommand command = read_unit(unit(service));
    ASSERT_GE(command.exec.size(), 3u) << unit(service);
    EXPECT_EQ(command.exec[0], (prefix_ / "bin" / (std::string("fivebar-") + service)).string());
    EXPECT_TRUE(fs::exists(command.exec[0]));
    EXPECT_EQ(command.exec[1], "--config");
    EXPECT_TRUE(fs::exists(command.exec[2])) << command.exec[2];
    ASSERT_FALSE(command.environment.empty());
    EXPECT_EQ(command.environment[0], "CYCLONEDDS_URI=file://" + config("cyclonedds.xml").string());
  }
  EXPECT_TRUE(fs::exists(prefix_ / "bin/fivebar"));
  EXPECT_TRUE(fs::exists(unit("execd@")));
  EXPECT_TRUE(fs::exists(config("cyclonedds.xml")));
  EXPECT_TRUE(fs::exists(prefix_ / "share/fivebar/cyclonedds/lab-unicast.xml"));
  EXPECT_TRUE(fs::exists(prefix_ / "share/fivebar/robots/rp5ah.yaml"));
  EXPECT_TRUE(fs::exists(prefix_ / "share/doc/fivebar/README.md"));

  if (run_command("sh -c 'command -v systemd-analyze'").exit_code == 0) {
    std::string units;
    for (const char* service : {"envd", "plannerd", "execd", "logd", "bridge"})
      units += " " + unit(service).string();
    const CommandResult verified = run_command("systemd-analyze verify" + units, 60);
    EXPECT_EQ(verified.exit_code, 0) << verified.out << verified.err;
  }

  const std::string edited = "workers: 1  # edited by the lab";
  replace_line_starting(config("plannerd.yaml"), "workers:", edited);
  const CommandResult again = install();
  ASSERT_EQ(again.exit_code, 0) << again.out << again.err;
  EXPECT_NE(again.out.find("Kept: " + config("plannerd.yaml").string()), std::string::npos)
      << again.out;
  EXPECT_NE(read_all(config("plannerd.yaml")).find(edited), std::string::npos);
}

TEST_F(LabInstall, TheInstalledServicesRunInTheLabWithTheirUnitsCommandLines) {
  const CommandResult installed = install();
  ASSERT_EQ(installed.exit_code, 0) << installed.out << installed.err;
  // What a lab's admin does after installing (deploy/systemd/README.md): the interface in the
  // defaults file, logd's directory; systemd's StateDirectory is given as it would be.
  fs::create_directories(prefix_ / "etc/default");
  std::ofstream(prefix_ / "etc/default/fivebar") << "FIVEBAR_DDS_INTERFACE=" << kInterface << "\n";
  const fs::path state = prefix_ / "var/lib/fivebar";
  fs::create_directories(state / "logs");
  replace_line_starting(config("logd.yaml"), "dir:", "dir: " + (state / "logs").string());
  // Locking all memory is for a real robot PC: a sanitizer build reserves terabytes of shadow.
  replace_line_starting(config("execd.yaml"), "lock-memory:", "lock-memory: false");

  LabNet net;
  std::vector<std::unique_ptr<ServiceProcess>> services;
  const std::vector<std::pair<std::string, std::string>> placement{
      {"pc1", "envd"}, {"pc1", "plannerd"}, {"pc2", "execd"}, {"pc2", "logd"}, {"pc2", "bridge"}};
  for (const auto& [pc, service] : placement) {
    UnitCommand command = read_unit(unit(service));
    command.environment.push_back("STATE_DIRECTORY=" + state.string());
    services.push_back(
        net.start(pc, "/usr/bin/env", command.env_arguments(), prefix_ / (service + ".log")));
  }
  for (const auto& service : services)
    ASSERT_TRUE(service->wait_for_log("ready: instance")) << service->log_text();

  const UnitCommand client =
      read_unit(unit("plannerd"));  // the CLI takes the services' environment
  const std::string fivebar = (prefix_ / "bin/fivebar").string();
  const CommandResult status = net.run("pc4", client.shell_line(fivebar + " status --json"), 30);
  ASSERT_EQ(status.exit_code, 0) << status.out << status.err;
  for (const char* service :
       {"fivebar-envd", "fivebar-plannerd", "fivebar-execd", "fivebar-logd", "fivebar-bridge"})
    EXPECT_NE(status.out.find(service), std::string::npos) << status.out;

  const CommandResult moved = net.run(
      "pc4", client.shell_line(fivebar + " execute --robot dextar --to 0.1,0.3 --json"), 60);
  ASSERT_EQ(moved.exit_code, 0) << moved.out << moved.err;
  EXPECT_EQ(nlohmann::json::parse(moved.out)["result"], "succeeded") << moved.out;

  services.clear();  // SIGTERM, by pid
  bool recorded = false;
  for (const auto& entry : fs::directory_iterator(state / "logs"))
    recorded |= entry.is_regular_file();
  EXPECT_TRUE(recorded) << "no run file in " << state / "logs";
  EXPECT_TRUE(fs::exists(state / "envd")) << "envd's state is not in its StateDirectory";
}

}  // namespace
}  // namespace fivebar::test::lab
