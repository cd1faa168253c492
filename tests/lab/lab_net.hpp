#pragma once

// The virtual lab's network for a test (issue 20, docs/lab.md): tests/lab/lab_net.sh makes four
// PCs (network namespaces PREFIX-pc1 .. pc4, 10.231.0.1-4 on lab0) and a bridge in PREFIX-sw,
// PREFIX = fblab-<pid>. Faults: a cut (link down), an unplugged interface (its veth peer deleted),
// UDP loss with nftables inside a PC. Everything is removed in the destructor and, should the test
// process die without it (crash, SIGKILL, Ctrl-C), by a watcher process that waits for the end of
// a pipe only this process holds.

#include <fcntl.h>
#include <sched.h>
#include <sys/wait.h>
#include <unistd.h>

#include <array>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "run_command.hpp"
#include "service_process.hpp"

namespace fivebar::test::lab {

inline const std::string kLabScript = FIVEBAR_SOURCE_DIR "/tests/lab/lab_net.sh";
inline constexpr const char* kInterface = "lab0";  ///< a PC's interface (FIVEBAR_DDS_INTERFACE)
inline constexpr std::array<const char*, 4> kPcs{"pc1", "pc2", "pc3", "pc4"};

/// The `ip` binary, run directly (ServiceProcess does not search PATH); empty when missing.
inline std::string ip_binary() {
  for (const char* path : {"/usr/sbin/ip", "/sbin/ip", "/usr/bin/ip", "/bin/ip"}) {
    if (::access(path, X_OK) == 0) return path;
  }
  return {};
}

/// Why the lab cannot run here (not root, no `ip netns`), or nothing.
inline std::optional<std::string> lab_unavailable() {
  if (::geteuid() != 0) return "the virtual lab needs root (network namespaces); CI runs as root";
  if (ip_binary().empty())
    return "the virtual lab needs iproute2's `ip` (apt-get install iproute2)";
  const std::string probe = "fblab-" + std::to_string(::getpid()) + "-probe";
  const CommandResult made = run_command(ip_binary() + " netns add " + probe, 30);
  run_command(ip_binary() + " netns del " + probe, 30);
  if (made.exit_code != 0) return "`ip netns add` fails here: " + made.err;
  return std::nullopt;
}

/// Moves the calling thread into a network namespace and back at the end of the scope. Threads
/// and processes it creates meanwhile start in that namespace, sockets are made there.
class NetnsScope {
 public:
  explicit NetnsScope(const std::string& ns)
      : original_(::open("/proc/thread-self/ns/net", O_RDONLY | O_CLOEXEC)) {
    const int target = ::open(("/run/netns/" + ns).c_str(), O_RDONLY | O_CLOEXEC);
    const bool entered = original_ >= 0 && target >= 0 && ::setns(target, CLONE_NEWNET) == 0;
    if (target >= 0) ::close(target);
    if (!entered) {
      if (original_ >= 0) ::close(original_);
      throw std::runtime_error("cannot enter network namespace " + ns);
    }
  }
  NetnsScope(const NetnsScope&) = delete;
  NetnsScope& operator=(const NetnsScope&) = delete;
  ~NetnsScope() {
    static_cast<void>(::setns(original_, CLONE_NEWNET));
    ::close(original_);
  }

 private:
  int original_;
};

/// The lab's network: made by the constructor (throws with lab_net.sh's output when it cannot),
/// removed with every process left in it by the destructor.
class LabNet {
 public:
  LabNet() : prefix_("fblab-" + std::to_string(::getpid())), ip_(ip_binary()) {
    start_watcher();
    const CommandResult up = run_command("bash " + kLabScript + " up " + prefix_, 120);
    if (up.exit_code != 0) {
      stop_watcher();
      throw std::runtime_error("lab_net.sh up " + prefix_ + " failed: " + up.out + up.err);
    }
  }
  LabNet(const LabNet&) = delete;
  LabNet& operator=(const LabNet&) = delete;
  ~LabNet() {
    run_command("bash " + kLabScript + " down " + prefix_, 120);
    stop_watcher();
  }

  /// Namespace of a PC ("pc1" .. "pc4") or of the switch ("sw").
  std::string ns(const std::string& pc) const { return prefix_ + "-" + pc; }
  /// Address of PC "pcN": 10.231.0.N.
  static std::string address(const std::string& pc) { return "10.231.0." + pc.substr(2); }
  const std::string& prefix() const { return prefix_; }

  /// binary with args, run in a PC by `ip netns exec` (which execs it: same pid).
  std::unique_ptr<ServiceProcess> start(const std::string& pc, const std::string& binary,
                                        std::vector<std::string> args,
                                        const std::filesystem::path& log) const {
    args.insert(args.begin(), {"netns", "exec", ns(pc), binary});
    return std::make_unique<ServiceProcess>(ip_, std::move(args), log);
  }
  /// A shell command line run in a PC, with a time limit [s].
  CommandResult run(const std::string& pc, const std::string& command, int time_limit = 60) const {
    return run_command(ip_ + " netns exec " + ns(pc) + " " + command, time_limit);
  }

  /// The PC's link down (the cable pulled), then up again.
  void cut(const std::string& pc) const {
    ip("-n " + ns(pc) + " link set " + kInterface + " down");
  }
  void reconnect(const std::string& pc) const {
    ip("-n " + ns(pc) + " link set " + kInterface + " up");
  }
  /// The PC's interface disappears (a USB adapter unplugged): its veth peer deleted in the switch.
  void unplug(const std::string& pc) const { ip("-n " + ns("sw") + " link del " + pc); }
  /// Drops `percent` of the UDP packets leaving and entering a PC (nftables in its namespace).
  void drop_udp(const std::string& pc, int percent) const {
    const std::string rule =
        "meta l4proto udp numgen random mod 100 < " + std::to_string(percent) + " drop";
    const std::string ruleset =
        "table inet lab {\n chain in { type filter hook input priority 0; " + rule +
        "; }\n chain out { type filter hook output priority 0; " + rule + "; }\n}\n";
    const auto file = std::filesystem::temp_directory_path() / (prefix_ + "-loss.nft");
    std::ofstream(file) << ruleset;
    const CommandResult loaded = run(pc, "nft -f " + file.string(), 30);
    std::filesystem::remove(file);
    if (loaded.exit_code != 0) throw std::runtime_error("nft in " + ns(pc) + ": " + loaded.err);
  }
  /// Ends drop_udp's loss in a PC.
  void stop_dropping(const std::string& pc) const {
    const CommandResult deleted = run(pc, "nft delete table inet lab", 30);
    if (deleted.exit_code != 0) throw std::runtime_error("nft in " + ns(pc) + ": " + deleted.err);
  }

 private:
  void ip(const std::string& args) const {
    const CommandResult result = run_command(ip_ + " " + args, 30);
    if (result.exit_code != 0) throw std::runtime_error("ip " + args + ": " + result.err);
  }

  /// lab_net.sh watch: in a session of its own (no signal of our process group reaches it), it
  /// removes the lab once the pipe's write end, held here only, closes.
  void start_watcher() {
    int ends[2];
    if (::pipe2(ends, O_CLOEXEC) != 0) throw std::runtime_error("pipe for the lab watcher");
    watcher_ = ::fork();
    if (watcher_ < 0) throw std::runtime_error("fork of the lab watcher");
    if (watcher_ == 0) {
      ::setsid();
      ::dup2(ends[0], STDIN_FILENO);
      const int null = ::open("/dev/null", O_WRONLY);
      ::dup2(null, STDOUT_FILENO);
      ::execl("/bin/bash", "bash", kLabScript.c_str(), "watch", prefix_.c_str(), nullptr);
      ::_exit(127);
    }
    ::close(ends[0]);
    pipe_ = ends[1];
  }
  void stop_watcher() noexcept {
    if (pipe_ >= 0) ::close(pipe_);
    pipe_ = -1;
    if (watcher_ > 0) ::waitpid(watcher_, nullptr, 0);
    watcher_ = -1;
  }

  std::string prefix_;
  std::string ip_;
  pid_t watcher_ = -1;
  int pipe_ = -1;
};

}  // namespace fivebar::test::lab
