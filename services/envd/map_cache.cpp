#include "envd/map_cache.hpp"

#include <chrono>
#include <cstring>
#include <fstream>
#include <iterator>
#include <numeric>
#include <set>
#include <utility>

#include "fivebar/wire/environment.hpp"
#include "fivebar/wire/hash.hpp"
#include "fivebar/workspace/paving.hpp"

namespace fivebar::envd {

namespace {

constexpr char kMagic[8] = {'F', 'B', 'M', 'A', 'P', 'v', '1', '\n'};

class Writer {
 public:
  template <class T>
  void put(const T& value) {
    const auto* bytes = reinterpret_cast<const char*>(&value);
    data_.append(bytes, sizeof value);
  }
  void put_bytes(const void* bytes, std::size_t size) {
    data_.append(static_cast<const char*>(bytes), size);
  }
  std::string& data() { return data_; }

 private:
  std::string data_;
};

class ReaderOf {
 public:
  explicit ReaderOf(const std::string& data) : data_(data) {}
  template <class T>
  T get(const char* what) {
    T value;
    get_bytes(&value, sizeof value, what);
    return value;
  }
  void get_bytes(void* out, std::size_t size, const char* what) {
    if (data_.size() - offset_ < size) throw CacheError(std::string("truncated at ") + what);
    std::memcpy(out, data_.data() + offset_, size);
    offset_ += size;
  }
  std::size_t offset() const { return offset_; }

 private:
  const std::string& data_;
  std::size_t offset_ = 0;
};

/// Connected region of every box (union-find over the graph's edges).
std::vector<std::uint32_t> regions(const workspace::Paving& paving) {
  std::vector<std::uint32_t> parent(paving.boxes().size());
  std::iota(parent.begin(), parent.end(), 0U);
  const auto root = [&](std::uint32_t b) {
    while (parent[b] != b) b = parent[b] = parent[parent[b]];
    return b;
  };
  for (std::uint32_t b = 0; b < parent.size(); ++b) {
    for (const workspace::BoxEdge& edge : paving.edges(b)) parent[root(b)] = root(edge.target);
  }
  std::vector<std::uint32_t> label(parent.size());
  std::vector<std::int64_t> numbering(parent.size(), -1);
  std::uint32_t next = 0;
  for (std::uint32_t b = 0; b < parent.size(); ++b) {
    std::int64_t& n = numbering[root(b)];
    if (n < 0) n = next++;
    label[b] = static_cast<std::uint32_t>(n);
  }
  return label;
}

}  // namespace

MapData compute_map(const model::RobotModel& robot, const workspace::ObstacleSet& obstacles,
                    const workspace::GridSpec& grid, const std::string& content_hash,
                    unsigned threads) {
  const auto started = std::chrono::steady_clock::now();
  workspace::MapOptions options;
  options.grid = grid;
  options.obstacles = obstacles;
  options.threads = threads;
  const kinematics::FiveBar five_bar(robot);
  const workspace::JointMap map = workspace::JointMap::build(five_bar, options);
  const workspace::Paving paving = workspace::Paving::build(map, true);

  MapData data;
  data.content_hash = content_hash;
  data.cells = map.size();
  const int n = data.cells;
  data.states.resize(std::size_t(n) * n);
  for (int i1 = 0; i1 < n; ++i1) {
    for (int i3 = 0; i3 < n; ++i3) {
      data.states[std::size_t(i3) * n + i1] = static_cast<std::uint8_t>(
          wire::cell_state_to_wire(map.state(i1, i3), map.reason(i1, i3)));
    }
  }
  const std::vector<std::uint32_t> region = regions(paving);
  std::set<std::pair<std::uint32_t, std::uint32_t>> pairs;
  for (std::uint32_t b = 0; b < paving.boxes().size(); ++b) {
    const workspace::CellBox& box = paving.boxes()[b];
    bool restricted = false;  // a box of the restricted paving may mix both passable states
    for (int i1 = box.lo[0]; i1 < box.hi[0] && !restricted; ++i1) {
      for (int i3 = box.lo[1]; i3 < box.hi[1] && !restricted; ++i3) {
        restricted = map.state(i1, i3) == kinematics::CellState::Restricted;
      }
    }
    data.boxes.push_back(fivebar_MapBox{{std::uint32_t(box.lo[0]), std::uint32_t(box.lo[1])},
                                        {std::uint32_t(box.hi[0]), std::uint32_t(box.hi[1])},
                                        restricted ? fivebar_CELL_RESTRICTED : fivebar_CELL_FREE,
                                        region[b]});
    for (const workspace::BoxEdge& edge : paving.edges(b)) {
      if (edge.target != b) pairs.emplace(std::min(b, edge.target), std::max(b, edge.target));
    }
  }
  for (const auto& [a, b] : pairs) {
    data.adjacency.push_back(a);
    data.adjacency.push_back(b);
  }
  data.compute_time =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - started).count();
  return data;
}

void write_map_file(const MapData& map, const std::filesystem::path& path) {
  Writer out;
  out.put_bytes(kMagic, sizeof kMagic);
  out.put(std::uint32_t(map.content_hash.size()));
  out.put_bytes(map.content_hash.data(), map.content_hash.size());
  out.put(std::uint32_t(map.cells));
  out.put(map.compute_time);
  out.put_bytes(map.states.data(), map.states.size());
  out.put(std::uint32_t(map.boxes.size()));
  for (const fivebar_MapBox& box : map.boxes) {
    for (int k = 0; k < 2; ++k) out.put(box.lower[k]);
    for (int k = 0; k < 2; ++k) out.put(box.upper[k]);
    out.put(std::uint32_t(box.cell_state));
    out.put(box.region);
  }
  out.put(std::uint32_t(map.adjacency.size()));
  out.put_bytes(map.adjacency.data(), map.adjacency.size() * sizeof(std::uint32_t));
  out.put(wire::fnv1a64(out.data()));

  const std::filesystem::path temporary = path.string() + ".tmp";
  {
    std::ofstream file(temporary, std::ios::binary | std::ios::trunc);
    file.write(out.data().data(), static_cast<std::streamsize>(out.data().size()));
    if (!file) throw CacheError("cannot write " + temporary.string());
  }
  std::error_code error;
  std::filesystem::rename(temporary, path, error);
  if (error) throw CacheError("cannot rename " + temporary.string() + ": " + error.message());
}

MapData read_map_file(const std::filesystem::path& path, const std::string& expected_hash) {
  std::ifstream file(path, std::ios::binary);
  if (!file) throw CacheError("cannot open " + path.string());
  const std::string data{std::istreambuf_iterator<char>(file), std::istreambuf_iterator<char>()};
  if (data.size() < sizeof kMagic + sizeof(std::uint64_t)) throw CacheError("file too short");
  std::uint64_t checksum;
  std::memcpy(&checksum, data.data() + data.size() - sizeof checksum, sizeof checksum);
  if (checksum != wire::fnv1a64(std::string_view(data).substr(0, data.size() - sizeof checksum))) {
    throw CacheError("checksum mismatch");
  }
  ReaderOf in(data);
  char magic[sizeof kMagic];
  in.get_bytes(magic, sizeof magic, "magic");
  if (std::memcmp(magic, kMagic, sizeof kMagic) != 0) throw CacheError("not a fivebar map file");
  MapData map;
  map.content_hash.resize(in.get<std::uint32_t>("hash length"));
  if (map.content_hash.size() > 64) throw CacheError("hash too long");
  in.get_bytes(map.content_hash.data(), map.content_hash.size(), "hash");
  if (map.content_hash != expected_hash) throw CacheError("holds hash " + map.content_hash);
  map.cells = static_cast<int>(in.get<std::uint32_t>("cells"));
  if (map.cells < 4 || map.cells > 36000) throw CacheError("bad cell count");
  map.compute_time = in.get<double>("compute time");
  map.states.resize(std::size_t(map.cells) * map.cells);
  in.get_bytes(map.states.data(), map.states.size(), "states");
  for (const std::uint8_t state : map.states) {
    if (state > fivebar_CELL_UNASSEMBLABLE) throw CacheError("bad cell state");
  }
  const std::uint32_t boxes = in.get<std::uint32_t>("box count");
  if (boxes > map.states.size()) throw CacheError("more boxes than cells");
  const auto n = std::uint32_t(map.cells);
  for (std::uint32_t b = 0; b < boxes; ++b) {
    fivebar_MapBox box{};
    for (int k = 0; k < 2; ++k) box.lower[k] = in.get<std::uint32_t>("box");
    for (int k = 0; k < 2; ++k) box.upper[k] = in.get<std::uint32_t>("box");
    const auto state = in.get<std::uint32_t>("box state");
    box.region = in.get<std::uint32_t>("box region");
    for (int k = 0; k < 2; ++k) {
      if (box.lower[k] >= box.upper[k] || box.upper[k] > n) throw CacheError("box outside the map");
    }
    if (state > fivebar_CELL_RESTRICTED) throw CacheError("bad box state");
    box.cell_state = static_cast<fivebar_CellState>(state);
    map.boxes.push_back(box);
  }
  map.adjacency.resize(in.get<std::uint32_t>("adjacency count"));
  if (map.adjacency.size() % 2 != 0 || map.adjacency.size() > 64 * std::size_t(boxes) + 2) {
    throw CacheError("bad adjacency count");
  }
  in.get_bytes(map.adjacency.data(), map.adjacency.size() * sizeof(std::uint32_t), "adjacency");
  for (const std::uint32_t b : map.adjacency) {
    if (b >= boxes) throw CacheError("adjacency names a box that does not exist");
  }
  if (in.offset() + sizeof checksum != data.size()) throw CacheError("trailing bytes");
  return map;
}

MapCache::MapCache(std::filesystem::path directory) : directory_(std::move(directory)) {}

std::filesystem::path MapCache::file_of(const std::string& content_hash) const {
  return directory_ / (content_hash + ".fbmap");
}

MapCache::Found MapCache::find(const std::string& content_hash) {
  if (const auto it = memory_.find(content_hash); it != memory_.end())
    return {it->second, false, {}};
  if (directory_.empty() || !std::filesystem::exists(file_of(content_hash))) return {};
  try {
    auto map = std::make_shared<const MapData>(read_map_file(file_of(content_hash), content_hash));
    memory_[content_hash] = map;
    return {map, true, {}};
  } catch (const CacheError& error) {
    return {nullptr, false,
            "cache file " + file_of(content_hash).string() + " ignored: " + error.what()};
  }
}

std::string MapCache::store(std::shared_ptr<const MapData> map) {
  memory_[map->content_hash] = map;
  if (directory_.empty()) return {};
  try {
    std::filesystem::create_directories(directory_);
    write_map_file(*map, file_of(map->content_hash));
  } catch (const std::exception& error) {
    return std::string("map not cached on disk: ") + error.what();
  }
  return {};
}

}  // namespace fivebar::envd
