#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include "fivebar/environment.h"
#include "fivebar/model/robot_model.hpp"
#include "fivebar/workspace/joint_map.hpp"

namespace fivebar::envd {

/// A joint-space map and box graph as published on fivebar/joint_space_map (wire layout).
struct MapData {
  std::string content_hash;
  int cells = 0;                         ///< cells per turn and axis
  std::vector<std::uint8_t> states;      ///< fivebar_CellState, index i3 * cells + i1
  std::vector<fivebar_MapBox> boxes;     ///< paving of the free and restricted cells
  std::vector<std::uint32_t> adjacency;  ///< pairs (a, b), a < b
  double compute_time = 0.0;             ///< of the first computation [s]
};

/// Builds the map (with obstacles), paves it (restricted band included) and labels the regions.
MapData compute_map(const model::RobotModel& robot, const workspace::ObstacleSet& obstacles,
                    const workspace::GridSpec& grid, const std::string& content_hash,
                    unsigned threads);

/// A cache file that cannot be used: wrong magic, hash, sizes, values or checksum.
class CacheError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Writes a map file (to a temporary name, then renamed). Throws CacheError.
void write_map_file(const MapData& map, const std::filesystem::path& path);
/// Reads and checks a map file written by write_map_file. Throws CacheError saying what is wrong.
MapData read_map_file(const std::filesystem::path& path, const std::string& expected_hash);

/// Maps by content hash, in memory and (when a directory is given) in files <hash>.fbmap.
class MapCache {
 public:
  explicit MapCache(std::filesystem::path directory);

  struct Found {
    std::shared_ptr<const MapData> map;  ///< null when neither memory nor disk has it
    bool from_disk = false;
    std::string warning;  ///< a cache file was unusable (and is ignored)
  };
  Found find(const std::string& content_hash);
  /// Keeps the map in memory and writes its file; returns a warning when the file cannot be
  /// written.
  std::string store(std::shared_ptr<const MapData> map);
  std::filesystem::path file_of(const std::string& content_hash) const;

 private:
  std::filesystem::path directory_;
  std::map<std::string, std::shared_ptr<const MapData>> memory_;
};

}  // namespace fivebar::envd
