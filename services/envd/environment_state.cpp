#include "envd/environment_state.hpp"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <fstream>
#include <iterator>
#include <nlohmann/json.hpp>

namespace fivebar::envd {

namespace {

using nlohmann::json;

constexpr int kFormat = 1;
constexpr std::size_t kMaxStateFileBytes = 64 << 20;

json point(const workspace::Vec2& p) {
  return json::array({p.x(), p.y()});
}

workspace::Vec2 point_of(const json& value) {
  if (!value.is_array() || value.size() != 2) throw StateError("a point is not [x, y]");
  return {value.at(0).get<double>(), value.at(1).get<double>()};
}

json to_json(const workspace::Obstacle& obstacle) {
  json entry{{"name", obstacle.name}};
  if (const auto* circle = std::get_if<workspace::Circle>(&obstacle.shape)) {
    entry["circle"] = {{"centre", point(circle->centre)}, {"radius", circle->radius}};
  } else if (const auto* box = std::get_if<workspace::Box>(&obstacle.shape)) {
    entry["box"] = {
        {"centre", point(box->centre)}, {"size", point(box->size)}, {"angle", box->angle}};
  } else {
    json vertices = json::array();
    for (const auto& vertex : std::get<workspace::ConvexPolygon>(obstacle.shape).vertices)
      vertices.push_back(point(vertex));
    entry["polygon"] = std::move(vertices);
  }
  return entry;
}

workspace::Obstacle obstacle_of(const json& entry) {
  workspace::Obstacle obstacle;
  obstacle.name = entry.at("name").get<std::string>();
  if (entry.contains("circle")) {
    const json& circle = entry.at("circle");
    obstacle.shape =
        workspace::Circle{point_of(circle.at("centre")), circle.at("radius").get<double>()};
  } else if (entry.contains("box")) {
    const json& box = entry.at("box");
    obstacle.shape = workspace::Box{point_of(box.at("centre")), point_of(box.at("size")),
                                    box.at("angle").get<double>()};
  } else {
    workspace::ConvexPolygon polygon;
    for (const json& vertex : entry.at("polygon")) polygon.vertices.push_back(point_of(vertex));
    obstacle.shape = std::move(polygon);
  }
  return obstacle;
}

std::string system_error(const std::string& what, const std::filesystem::path& path) {
  return what + " " + path.string() + ": " + std::strerror(errno);
}

/// Writes all of text to fd; false on an error (errno set).
bool write_all(int fd, const std::string& text) {
  for (std::size_t done = 0; done < text.size();) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) return false;
    done += static_cast<std::size_t>(n);
  }
  return true;
}

void sync_directory(const std::filesystem::path& directory) {
  const int fd = ::open(directory.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (fd < 0) throw StateError(system_error("cannot open", directory));
  const int rc = ::fsync(fd);
  ::close(fd);
  if (rc != 0) throw StateError(system_error("cannot sync", directory));
}

}  // namespace

StateStore::StateStore(std::filesystem::path directory) : directory_(std::move(directory)) {
  std::error_code error;
  std::filesystem::create_directories(directory_, error);
  if (error)
    throw StateError("cannot create state directory " + directory_.string() + ": " +
                     error.message());
  const std::filesystem::path lock = directory_ / "envd.lock";
  lock_fd_ = ::open(lock.c_str(), O_RDWR | O_CREAT | O_CLOEXEC, 0644);
  if (lock_fd_ < 0) throw StateError(system_error("cannot open", lock));
  if (::flock(lock_fd_, LOCK_EX | LOCK_NB) != 0) {
    ::close(lock_fd_);
    throw StateError(
        "state directory " + directory_.string() +
        " is in use by another fivebar-envd (give each envd a --state-dir of its own)");
  }
}

StateStore::~StateStore() {
  ::close(lock_fd_);
}

std::filesystem::path StateStore::file_of(const std::string& robot_id) const {
  return directory_ / (robot_id + ".json");
}

std::optional<RobotState> StateStore::load(const std::string& robot_id) const {
  const std::filesystem::path path = file_of(robot_id);
  std::error_code error;
  if (!std::filesystem::exists(path, error)) return std::nullopt;
  const auto size = std::filesystem::file_size(path, error);
  if (error || size > kMaxStateFileBytes) {
    throw StateError(
        "state file " + path.string() + " unusable: " +
        (error ? error.message() : std::to_string(size) + " bytes, more than a state file holds"));
  }
  std::ifstream file(path, std::ios::binary);
  const std::string text{std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
  try {
    const json document = json::parse(text);
    if (document.at("format").get<int>() != kFormat) throw StateError("unknown format");
    RobotState state;
    state.robot_id = document.at("robot_id").get<std::string>();
    if (state.robot_id != robot_id) throw StateError("holds robot '" + state.robot_id + "'");
    state.environment_version = document.at("environment_version").get<std::uint64_t>();
    if (state.environment_version == 0) throw StateError("environment_version 0");
    state.content_hash = document.at("content_hash").get<std::string>();
    state.obstacles.tool_radius = document.at("tool_radius").get<double>();
    state.obstacles.links_must_clear = document.at("links_must_clear").get<bool>();
    for (const json& entry : document.at("obstacles"))
      state.obstacles.obstacles.push_back(obstacle_of(entry));
    state.obstacles.validate();
    return state;
  } catch (const std::exception& failure) {
    throw StateError("state file " + path.string() + " unusable: " + failure.what() +
                     " (envd will not start without the obstacles it applied; repair the file, or "
                     "move it away to start from an empty set)");
  }
}

void StateStore::save(const RobotState& state) const {
  json obstacles = json::array();
  for (const workspace::Obstacle& obstacle : state.obstacles.obstacles)
    obstacles.push_back(to_json(obstacle));
  const json document{{"format", kFormat},
                      {"robot_id", state.robot_id},
                      {"environment_version", state.environment_version},
                      {"content_hash", state.content_hash},
                      {"tool_radius", state.obstacles.tool_radius},
                      {"links_must_clear", state.obstacles.links_must_clear},
                      {"obstacles", std::move(obstacles)}};
  const std::filesystem::path path = file_of(state.robot_id);
  const std::filesystem::path temporary = path.string() + ".tmp";
  const int fd = ::open(temporary.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) throw StateError(system_error("cannot write", temporary));
  const bool written = write_all(fd, document.dump(2) + "\n") && ::fsync(fd) == 0;
  const int saved_errno = errno;
  ::close(fd);
  if (!written) {
    errno = saved_errno;
    throw StateError(system_error("cannot write", temporary));
  }
  if (::rename(temporary.c_str(), path.c_str()) != 0)
    throw StateError(system_error("cannot rename to", path));
  sync_directory(directory_);
}

std::filesystem::path default_state_directory(unsigned domain_id) {
  const auto from = [](const char* name) -> std::filesystem::path {
    const char* value = std::getenv(name);
    return value != nullptr && *value != '\0' ? std::filesystem::path(value)
                                              : std::filesystem::path();
  };
  std::filesystem::path base;
  if (const auto systemd = from("STATE_DIRECTORY"); !systemd.empty()) {
    base = systemd.string().substr(0, systemd.string().find(':'));  // the first of several
  } else if (::geteuid() == 0) {
    base = "/var/lib/fivebar";
  } else if (const auto xdg = from("XDG_STATE_HOME"); !xdg.empty()) {
    base = xdg / "fivebar";
  } else if (const auto home = from("HOME"); !home.empty()) {
    base = home / ".local/state/fivebar";
  } else {
    throw StateError(
        "no state directory: give --state-dir (neither STATE_DIRECTORY nor HOME is set)");
  }
  return base / "envd" / ("domain-" + std::to_string(domain_id));
}

}  // namespace fivebar::envd
