#include <gtest/gtest.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>

#include "../../support/run_command.hpp"
#include "fivebar/service/runtime.hpp"
#include "fivebar/service/yaml_config.hpp"

namespace fivebar::service {
namespace {

std::filesystem::path write_temp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / (name + std::to_string(::getpid()));
  std::ofstream(path) << text;
  return path;
}

struct Options {
  int domain = 0;
  std::vector<std::string> robots;
  bool verbose = false;
  CLI::App app{"test"};
  Options() {
    add_config_option(app);
    app.add_option("--domain", domain);
    app.add_option("--robot", robots);
    app.add_flag("--verbose", verbose);
  }
  void parse(std::vector<std::string> arguments) {
    std::reverse(arguments.begin(), arguments.end());
    app.parse(arguments);
  }
};

TEST(YamlConfig, FileSetsOptionsAndCommandLineWins) {
  const auto file = write_temp("fivebar_cfg", "domain: 7\nrobot: [dextar, rp5ah]\nverbose: true\n");
  Options from_file;
  from_file.parse({"--config", file.string()});
  EXPECT_EQ(from_file.domain, 7);
  EXPECT_EQ(from_file.robots, (std::vector<std::string>{"dextar", "rp5ah"}));
  EXPECT_TRUE(from_file.verbose);

  Options overridden;
  overridden.parse({"--config", file.string(), "--domain", "9"});
  EXPECT_EQ(overridden.domain, 9);
  std::filesystem::remove(file);
}

TEST(YamlConfig, RejectsUnknownKeysBadYamlAndNesting) {
  for (const char* text : {"domian: 7\n", "domain: [1, {a: 2}]\n", "domain: {x: 1}\n",
                           "domain: [1\n", "- 1\n- 2\n", "domain: seven\n"}) {
    const auto file = write_temp("fivebar_cfg_bad", text);
    Options options;
    EXPECT_THROW(options.parse({"--config", file.string()}), CLI::ParseError) << text;
    std::filesystem::remove(file);
  }
  Options missing;
  EXPECT_THROW(missing.parse({"--config", "/nonexistent/config.yaml"}), CLI::ParseError);
}

// Issue 18: yaml-cpp kept the first of two entries and the second was silently ignored.
TEST(YamlConfig, ADuplicateKeyInAServiceConfigIsRefused) {
  const auto file = write_temp("fivebar_cfg_twice", "domain: 7\nrobot: [dextar]\ndomain: 9\n");
  Options options;
  try {
    options.parse({"--config", file.string()});
    ADD_FAILURE() << "accepted a key given twice";
  } catch (const CLI::ParseError& error) {
    EXPECT_EQ(std::string(error.what()),
              file.string() + ":3: key 'domain' given twice (first at line 1)");
  }
  std::filesystem::remove(file);
}

TEST(YamlConfig, WritesTheCurrentOptionsBack) {
  Options options;
  options.parse({"--domain", "4", "--robot", "dextar"});
  const std::string text = options.app.config_to_str(false, false);
  EXPECT_NE(text.find("domain: 4"), std::string::npos) << text;
  EXPECT_NE(text.find("robot: dextar"), std::string::npos) << text;
}

TEST(ShutdownSignal, SigtermIsReportedNotFatal) {
  ShutdownSignal shutdown;
  EXPECT_FALSE(shutdown.stop_requested());
  ASSERT_EQ(::kill(::getpid(), SIGTERM), 0);
  EXPECT_TRUE(shutdown.wait(std::chrono::milliseconds(5000)));
  EXPECT_EQ(shutdown.signal_number(), SIGTERM);
  EXPECT_TRUE(shutdown.stop_requested());
}

TEST(Logger, RejectsUnknownLevel) {
  EXPECT_THROW(make_logger("t", "loud"), std::invalid_argument);
  EXPECT_EQ(make_logger("t", "off")->level(), spdlog::level::off);
  EXPECT_EQ(make_logger("t", "debug")->level(), spdlog::level::debug);
}

TEST(Logger, JournalPrefixesUnderSystemd) {
  // Capture stderr in a file while logging with JOURNAL_STREAM set.
  const auto path =
      std::filesystem::temp_directory_path() / ("fivebar_log" + std::to_string(::getpid()));
  const int saved = ::dup(STDERR_FILENO);
  {
    std::FILE* file = std::fopen(path.c_str(), "w");
    ::dup2(::fileno(file), STDERR_FILENO);
    ::setenv("JOURNAL_STREAM", "1:1", 1);
    auto logger = make_logger("envd", "info");
    logger->warn("cache miss");
    logger->error("gone");
    logger->debug("hidden");
    logger->flush();
    ::unsetenv("JOURNAL_STREAM");
    std::fclose(file);
  }
  ::dup2(saved, STDERR_FILENO);
  ::close(saved);
  EXPECT_EQ(fivebar::test::read_all(path), "<4>envd: cache miss\n<3>envd: gone\n");
  std::filesystem::remove(path);
}

TEST(Notify, SendsReadyToTheNotifySocket) {
  const int receiver = ::socket(AF_UNIX, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  ASSERT_GE(receiver, 0);
  sockaddr_un address{};
  address.sun_family = AF_UNIX;
  const std::string socket_path =
      (std::filesystem::temp_directory_path() / ("fivebar_notify" + std::to_string(::getpid())))
          .string();
  std::filesystem::remove(socket_path);
  std::strncpy(address.sun_path, socket_path.c_str(), sizeof address.sun_path - 1);
  ASSERT_EQ(::bind(receiver, reinterpret_cast<sockaddr*>(&address), sizeof address), 0);
  ::setenv("NOTIFY_SOCKET", socket_path.c_str(), 1);
  notify_ready("serving 2 robots");
  ::unsetenv("NOTIFY_SOCKET");
  char buffer[256] = {};
  timeval timeout{5, 0};
  ::setsockopt(receiver, SOL_SOCKET, SO_RCVTIMEO, &timeout, sizeof timeout);
  const ssize_t size = ::recv(receiver, buffer, sizeof buffer - 1, 0);
  ::close(receiver);
  std::filesystem::remove(socket_path);
  ASSERT_GT(size, 0);
  EXPECT_EQ(std::string(buffer, static_cast<std::size_t>(size)),
            "READY=1\nSTATUS=serving 2 robots");
  notify_status("no socket: no-op");  // must not fail without NOTIFY_SOCKET
}

}  // namespace
}  // namespace fivebar::service
