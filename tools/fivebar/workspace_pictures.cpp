#include "fivebar/workspace_pictures.hpp"

#include <unistd.h>

#include <cmath>
#include <cstdio>
#include <limits>
#include <numbers>
#include <string>
#include <system_error>
#include <variant>
#include <vector>

namespace fivebar::cli {
namespace {

using kinematics::CellState;
using kinematics::Reason;
using kinematics::Vec2;
using model::WorkingMode;
using plot::Color;
using plot::Point;
namespace palette = plot::palette;

constexpr double kDegPerRad = 180.0 / std::numbers::pi;
constexpr double kMmPerM = 1000.0;
constexpr double kMm2PerM2 = 1e6;
constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

std::string mode_name(WorkingMode mode) {
  return std::string(model::to_string(mode));
}

/// An area [m^2] as "292,110 mm²".
std::string area_text(double area) {
  std::string digits = std::to_string(std::llround(area * kMm2PerM2));
  for (int i = static_cast<int>(digits.size()) - 3; i > 0; i -= 3)
    digits.insert(std::size_t(i), ",");
  return digits + " mm²";
}

/// Joint-space polylines [rad] as one broken line in degrees, plus the isolated points.
void add_loci(plot::Axes& axes, const std::vector<workspace::Polyline>& lines, Color color,
              bool dashed, const std::string& label) {
  std::vector<Point> joined;
  std::vector<Point> isolated;
  for (const auto& line : lines) {
    if (line.size() == 1) {
      isolated.push_back({line[0].x() * kDegPerRad, line[0].y() * kDegPerRad});
      continue;
    }
    for (const auto& q : line) joined.push_back({q.x() * kDegPerRad, q.y() * kDegPerRad});
    joined.push_back({kNaN, kNaN});
  }
  if (joined.empty() && isolated.empty()) return;
  axes.polyline(std::move(joined), color, 1.6, dashed, label);
  if (!isolated.empty()) axes.markers(std::move(isolated), color, 4.0);
}

std::vector<Point> shape_outline_mm(const workspace::Shape& shape) {
  std::vector<Vec2> corners;
  if (const auto* circle = std::get_if<workspace::Circle>(&shape)) {
    constexpr int kSides = 96;
    for (int i = 0; i < kSides; ++i) {
      const double angle = 2.0 * std::numbers::pi * i / kSides;
      corners.push_back(circle->centre + circle->radius * Vec2(std::cos(angle), std::sin(angle)));
    }
  } else if (const auto* box = std::get_if<workspace::Box>(&shape)) {
    corners = box->corners();
  } else {
    corners = std::get<workspace::ConvexPolygon>(shape).vertices;
  }
  std::vector<Point> points;
  for (const Vec2& p : corners) points.push_back({p.x() * kMmPerM, p.y() * kMmPerM});
  return points;
}

/// Obstacles, base and motors over a Cartesian panel, with legend entries when `legend`.
void draw_obstacles_and_base(plot::Axes& axes, const WorkspaceScene& scene, bool legend) {
  for (const auto& obstacle : scene.obstacles.obstacles) {
    const auto outline = shape_outline_mm(obstacle.shape);
    axes.polygon(outline, palette::kObstacle, palette::kBlack);
  }
  if (legend && !scene.obstacles.empty()) axes.legend_entry("obstacle", palette::kObstacle);
  const Vec2 o1 = scene.five_bar.base(0) * kMmPerM;
  const Vec2 o2 = scene.five_bar.base(1) * kMmPerM;
  axes.polyline({{o1.x(), o1.y()}, {o2.x(), o2.y()}}, palette::kBlack, 3.0);
  axes.markers({{o1.x(), o1.y()}, {o2.x(), o2.y()}}, palette::kBlack, 4.5,
               legend ? "motors O₁, O₂" : "");
  axes.text({o1.x(), o1.y()}, "O₁");
  axes.text({o2.x(), o2.y()}, "O₂");
}

/// What every Cartesian panel shows [mm]: the points any mode reaches, the base and the
/// obstacles, with a margin; the same for all panels so that they compare at a glance.
std::array<plot::Range, 2> cartesian_extent(const WorkspaceScene& scene) {
  const workspace::Coverage& coverage = scene.coverage;
  Vec2 low = scene.five_bar.base(0).cwiseMin(scene.five_bar.base(1));
  Vec2 high = scene.five_bar.base(0).cwiseMax(scene.five_bar.base(1));
  for (int iy = 0; iy < coverage.ny; ++iy) {
    for (int ix = 0; ix < coverage.nx; ++ix) {
      if (coverage.restricted_modes[coverage.index(ix, iy)] == 0) continue;
      low = low.cwiseMin(coverage.point(ix, iy));
      high = high.cwiseMax(coverage.point(ix, iy));
    }
  }
  low *= kMmPerM;
  high *= kMmPerM;
  for (const auto& obstacle : scene.obstacles.obstacles) {
    for (const Point& p : shape_outline_mm(obstacle.shape)) {
      low = low.cwiseMin(Vec2(p.x, p.y));
      high = high.cwiseMax(Vec2(p.x, p.y));
    }
  }
  const Vec2 margin = 0.06 * (high - low);
  return {plot::Range{low.x() - margin.x(), high.x() + margin.x()},
          plot::Range{low.y() - margin.y(), high.y() + margin.y()}};
}

/// Multiples of `step` inside `range`.
std::vector<double> ticks_every(plot::Range range, double step) {
  std::vector<double> ticks;
  for (double tick = std::ceil(range.min / step) * step; tick <= range.max; tick += step) {
    ticks.push_back(tick);
  }
  return ticks;
}

/// Which cells of the map are in each colour, for a legend that lists only what is drawn.
struct MapCensus {
  std::array<bool, 4> free{};
  std::array<bool, 4> restricted{};
  bool interference = false;
  bool disassembled = false;
  bool mode_not_allowed = false;
  bool obstacle = false;
};

MapCensus census(const workspace::JointMap& map) {
  MapCensus seen;
  for (int i1 = 0; i1 < map.size(); ++i1) {
    for (int i3 = 0; i3 < map.size(); ++i3) {
      const workspace::Cell cell = map.cell(i1, i3);
      const auto mode = cell.mode ? static_cast<std::size_t>(*cell.mode) : 0;
      if (cell.state == CellState::Free && cell.mode) seen.free[mode] = true;
      if (cell.state == CellState::Restricted && cell.mode) seen.restricted[mode] = true;
      if (cell.state != CellState::Blocked) continue;
      if (cell.reason == Reason::Disassembled)
        seen.disassembled = true;
      else if (cell.reason == Reason::Obstacle)
        seen.obstacle = true;
      else if (cell.reason == Reason::ModeNotAllowed)
        seen.mode_not_allowed = true;
      else
        seen.interference = true;
    }
  }
  return seen;
}

}  // namespace

Color mode_color(WorkingMode mode) {
  return palette::kWorkingModes[static_cast<std::size_t>(mode)];
}

Color cell_color(const workspace::Cell& cell) {
  if (cell.state != CellState::Blocked && cell.mode) {
    const Color free = mode_color(*cell.mode);
    return cell.state == CellState::Free ? free : palette::lighten(free, palette::kRestrictedTint);
  }
  switch (cell.reason) {
    case Reason::Disassembled:
      return palette::kDisassembled;
    case Reason::Obstacle:
      return palette::kObstacle;
    case Reason::ModeNotAllowed:
      return palette::kModeNotAllowed;
    default:
      return palette::kInterference;
  }
}

void draw_joint_map(plot::Axes& axes, const WorkspaceScene& scene) {
  const workspace::JointMap& map = scene.map;
  const auto n = static_cast<std::size_t>(map.size());
  plot::Raster raster{n, n, {-180.0, 180.0}, {-180.0, 180.0}, std::vector<Color>(n * n)};
  for (int i1 = 0; i1 < map.size(); ++i1) {
    for (int i3 = 0; i3 < map.size(); ++i3)
      raster.at(std::size_t(i1), std::size_t(i3)) = cell_color(map.cell(i1, i3));
  }
  std::vector<double> ticks;
  for (int degrees = -180; degrees <= 180; degrees += 30) ticks.push_back(degrees);
  axes.raster(std::move(raster))
      .limits({-180.0, 180.0}, {-180.0, 180.0})
      .equal_aspect()
      .ticks(ticks, ticks)
      .legend_outside()
      .labels("q₁ [°]", "q₃ [°]")
      .title("Joint space: working modes, interferences, singularities");

  const MapCensus seen = census(map);
  for (const WorkingMode mode : model::kAllWorkingModes) {
    const auto m = static_cast<std::size_t>(mode);
    if (seen.free[m]) axes.legend_entry(mode_name(mode) + " free", mode_color(mode));
    if (seen.restricted[m]) {
      axes.legend_entry(mode_name(mode) + " restricted",
                        palette::lighten(mode_color(mode), palette::kRestrictedTint));
    }
  }
  if (seen.interference) axes.legend_entry("interference", palette::kInterference);
  if (seen.obstacle) axes.legend_entry("obstacle", palette::kObstacle);
  if (seen.mode_not_allowed) axes.legend_entry("mode not allowed", palette::kModeNotAllowed);
  if (seen.disassembled) axes.legend_entry("chain cannot close", palette::kDisassembled);
  add_loci(axes, scene.loci.type1.joint, {0.25, 0.25, 0.25}, true, "type-1 singularity");
  add_loci(axes, scene.loci.type2.joint, palette::kRed, false, "type-2 singularity");
}

void draw_cartesian_workspace(plot::Axes& axes, const WorkspaceScene& scene,
                              std::optional<WorkingMode> mode) {
  const workspace::Coverage& coverage = scene.coverage;
  const Color free = mode ? mode_color(*mode) : palette::kTotalWorkspace;
  const Color restricted = palette::lighten(free, palette::kRestrictedTint);
  const Color outside{1.0, 1.0, 1.0, 0.0};
  const std::uint8_t bits =
      mode ? std::uint8_t(1u << static_cast<unsigned>(*mode)) : std::uint8_t{0x0f};
  const auto nx = static_cast<std::size_t>(coverage.nx);
  const auto ny = static_cast<std::size_t>(coverage.ny);
  const double half = coverage.step / 2.0;
  const Vec2 low = (coverage.origin - Vec2(half, half)) * kMmPerM;
  const Vec2 high = (coverage.point(coverage.nx - 1, coverage.ny - 1) + Vec2(half, half)) * kMmPerM;
  plot::Raster raster{
      nx, ny, {low.x(), high.x()}, {low.y(), high.y()}, std::vector<Color>(nx * ny)};
  for (std::size_t i = 0; i < raster.cells.size(); ++i) {
    raster.cells[i] = (coverage.free_modes[i] & bits) != 0         ? free
                      : (coverage.restricted_modes[i] & bits) != 0 ? restricted
                                                                   : outside;
  }
  const auto [x_range, y_range] = cartesian_extent(scene);
  axes.raster(std::move(raster)).limits(x_range, y_range).equal_aspect().labels("x [mm]", "y [mm]");

  const auto report = workspace::workspace_area(coverage);
  const std::string& robot = scene.five_bar.robot().name;
  if (!mode) {
    axes.title("Cartesian workspace, all modes (with mode changes): " +
               area_text(report.full.total));
    axes.legend_entry("reached in a free cell", free);
    axes.legend_entry("only through the restricted band", restricted);
  } else if (!scene.five_bar.robot().allows(*mode)) {
    axes.title("mode " + mode_name(*mode) + ": not allowed on " + robot);
  } else {
    const auto m = static_cast<std::size_t>(*mode);
    axes.title("mode " + mode_name(*mode) + ": " + area_text(report.full.per_mode[m]));
  }
  // The small panels share the legends of the joint map and of the total workspace.
  draw_obstacles_and_base(axes, scene, !mode);
}

plot::Figure workspace_figure(const WorkspaceScene& scene) {
  // Eight rows: five for the two large panels, three for the small ones (their frames fill them).
  plot::Figure figure(kWorkspaceFigureWidth, kWorkspaceFigureHeight, 8, 4);
  char title[256];
  const auto report = workspace::workspace_area(scene.coverage);
  std::snprintf(
      title, sizeof title,
      "%s workspace: joint map %d x %d at %g°, Cartesian step %g mm; best single mode %s: %s",
      scene.five_bar.robot().name.c_str(), scene.map.size(), scene.map.size(),
      scene.map.grid().resolution() * kDegPerRad, scene.coverage.step * kMmPerM,
      mode_name(report.full.best_mode).c_str(), area_text(report.full.single_mode_best).c_str());
  std::string text = title;
  if (!scene.obstacles.empty()) {
    std::snprintf(title, sizeof title, "; %zu obstacles, tool radius %g mm",
                  scene.obstacles.obstacles.size(), scene.obstacles.tool_radius * kMmPerM);
    text += title;
  }
  figure.title(text);
  draw_joint_map(figure.panel(0, 0, 5, 2), scene);
  plot::Axes& total = figure.panel(0, 2, 5, 2);
  draw_cartesian_workspace(total, scene, std::nullopt);
  const auto [x_range, y_range] = cartesian_extent(scene);
  total.ticks(ticks_every(x_range, 100.0), ticks_every(y_range, 100.0));  // mm
  for (const WorkingMode mode : model::kAllWorkingModes) {
    draw_cartesian_workspace(figure.panel(5, static_cast<int>(mode), 3, 1), scene, mode);
  }
  return figure;
}

void check_output_path(const std::filesystem::path& path, const char* option) {
  const std::string name = std::string(option) + " '" + path.string() + "'";
  if (path.empty()) throw UsageError(std::string(option) + " needs a file name");
  std::error_code error;
  if (std::filesystem::is_directory(path, error)) throw UsageError(name + " is a directory");
  const std::filesystem::path directory = path.has_parent_path() ? path.parent_path() : ".";
  if (!std::filesystem::is_directory(directory, error)) {
    throw UsageError(name + ": directory '" + directory.string() + "' does not exist");
  }
  if (::access(directory.c_str(), W_OK) != 0) {
    throw UsageError(name + ": directory '" + directory.string() + "' is not writable");
  }
}

void save_figure(const plot::Figure& figure, const std::filesystem::path& path) {
  std::filesystem::path partial = path;
  partial += ".partial-" + std::to_string(::getpid());
  std::error_code ignored;
  try {
    figure.save_png(partial);
  } catch (const plot::PlotError& error) {
    std::filesystem::remove(partial, ignored);
    throw UsageError(error.what());
  }
  std::error_code error;
  std::filesystem::rename(partial, path, error);
  if (error) {
    std::filesystem::remove(partial, ignored);
    throw UsageError("cannot write '" + path.string() + "': " + error.message());
  }
}

}  // namespace fivebar::cli
