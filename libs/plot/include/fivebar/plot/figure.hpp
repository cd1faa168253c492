#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace fivebar::plot {

/// An RGBA colour, each channel in [0, 1].
struct Color {
  double r = 0.0;
  double g = 0.0;
  double b = 0.0;
  double a = 1.0;
};

/// Colours used across the project's pictures, one per working mode and per cell state.
namespace palette {
inline constexpr Color kBlack{0.0, 0.0, 0.0};
inline constexpr Color kGrey{0.55, 0.55, 0.55};
inline constexpr Color kLightGrey{0.85, 0.85, 0.85};
inline constexpr Color kWhite{1.0, 1.0, 1.0};
inline constexpr Color kRed{0.84, 0.15, 0.16};
inline constexpr Color kBlue{0.12, 0.47, 0.71};
inline constexpr Color kGreen{0.17, 0.63, 0.17};
inline constexpr Color kOrange{1.0, 0.5, 0.05};
inline constexpr Color kPurple{0.58, 0.40, 0.74};
/// Working modes, in the order of model::WorkingMode: --, -+, +-, ++ (thesis figure 21 colours).
inline constexpr std::array<Color, 4> kWorkingModes{
    Color{0.12, 0.47, 0.71}, Color{0.17, 0.63, 0.17}, Color{0.89, 0.47, 0.76},
    Color{0.93, 0.73, 0.10}};
/// How much lighter (see lighten) a restricted cell is than a free cell of its mode.
inline constexpr double kRestrictedTint = 0.55;
inline constexpr Color kInterference{0.0, 0.0, 0.0};     ///< blocked by a mechanical interference
inline constexpr Color kDisassembled{0.85, 0.85, 0.85};  ///< the chain cannot close
inline constexpr Color kModeNotAllowed{0.55, 0.55, 0.55};
inline constexpr Color kObstacle{0.55, 0.27, 0.07};
inline constexpr Color kTotalWorkspace{0.25, 0.35, 0.55};
/// A colour of the ten-colour cycle, for series.
Color series(std::size_t index);
/// `color` mixed with white; amount 0 keeps it, 1 gives white.
Color lighten(const Color& color, double amount);
}  // namespace palette

/// A point in data coordinates.
struct Point {
  double x = 0.0;
  double y = 0.0;
};

/// A closed interval of data coordinates.
struct Range {
  double min = 0.0;
  double max = 1.0;
};

/// Error raised when a figure cannot be drawn or written.
class PlotError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// A raster of colours drawn over a rectangle of data space; cell (column i, row j) covers
/// [x.min + i dx, x.min + (i+1) dx] x [y.min + j dy, ...], row 0 at the bottom. Drawn as one
/// image: sharp cells when a cell is larger than a pixel, smoothed when smaller.
struct Raster {
  std::size_t columns = 0;
  std::size_t rows = 0;
  Range x;
  Range y;
  std::vector<Color> cells;  ///< row-major, rows * columns

  Color& at(std::size_t column, std::size_t row) { return cells[row * columns + column]; }
};

/// One plotting panel: axes, title, labels and the things drawn in data coordinates.
class Axes {
 public:
  Axes& title(std::string text);
  Axes& labels(std::string x_label, std::string y_label);
  /// Fixes the visible ranges; without it, they fit the data.
  Axes& limits(Range x, Range y);
  /// One data unit is as long on x as on y (maps, Cartesian workspaces).
  Axes& equal_aspect(bool on = true);
  /// Tick positions in data coordinates; an empty list keeps the automatic ticks of that axis.
  Axes& ticks(std::vector<double> x_ticks, std::vector<double> y_ticks);
  /// Draws the legend right of the plot area instead of over it (for dense pictures).
  Axes& legend_outside(bool on = true);

  Axes& raster(Raster image);
  /// Dashed lines are drawn with 4-pixel dashes.
  Axes& polyline(std::vector<Point> points, Color color, double width_px = 1.5, bool dashed = false,
                 std::string label = "");
  Axes& markers(std::vector<Point> points, Color color, double radius_px = 3.0,
                std::string label = "");
  Axes& polygon(std::vector<Point> points, Color fill, Color edge);
  Axes& text(Point at, std::string label, Color color = palette::kBlack);
  /// A legend entry without drawing anything (e.g. for raster colours).
  Axes& legend_entry(std::string label, Color color);

  struct Line {
    std::vector<Point> points;
    Color color;
    double width_px;
    bool dashed;
  };
  struct Markers {
    std::vector<Point> points;
    Color color;
    double radius_px;
  };
  struct Polygon {
    std::vector<Point> points;
    Color fill;
    Color edge;
  };
  struct Label {
    Point at;
    std::string text;
    Color color;
  };
  /// How a legend entry shows its colour.
  enum class Swatch { Box, Line, DashedLine, Marker };
  struct LegendEntry {
    std::string label;
    Color color;
    Swatch swatch = Swatch::Box;
  };

  // Read by the renderer.
  const std::string& title_text() const { return title_; }
  const std::string& x_label() const { return x_label_; }
  const std::string& y_label() const { return y_label_; }
  bool has_limits() const { return has_limits_; }
  bool is_equal_aspect() const { return equal_aspect_; }
  bool is_legend_outside() const { return legend_outside_; }
  const std::vector<double>& x_ticks() const { return x_ticks_; }
  const std::vector<double>& y_ticks() const { return y_ticks_; }
  /// The ranges to show: the fixed limits, or the data's extent with a margin.
  std::array<Range, 2> visible_ranges() const;
  const std::vector<Raster>& rasters() const { return rasters_; }
  const std::vector<Line>& lines() const { return lines_; }
  const std::vector<Markers>& marker_sets() const { return markers_; }
  const std::vector<Polygon>& polygons() const { return polygons_; }
  const std::vector<Label>& labels_in_data() const { return texts_; }
  const std::vector<LegendEntry>& legend() const { return legend_; }

 private:
  std::string title_;
  std::string x_label_;
  std::string y_label_;
  Range x_limits_;
  Range y_limits_;
  bool has_limits_ = false;
  bool equal_aspect_ = false;
  bool legend_outside_ = false;
  std::vector<double> x_ticks_;
  std::vector<double> y_ticks_;
  std::vector<Raster> rasters_;
  std::vector<Line> lines_;
  std::vector<Markers> markers_;
  std::vector<Polygon> polygons_;
  std::vector<Label> texts_;
  std::vector<LegendEntry> legend_;
};

/// A picture made of a grid of panels, written as PNG (Cairo).
class Figure {
 public:
  /// Throws PlotError for a zero size or grid.
  Figure(int width_px, int height_px, int rows = 1, int columns = 1);

  Axes& panel(int row, int column);
  /// The panel at (row, column) stretched over row_span x column_span cells of the grid; the other
  /// cells it covers are not drawn. Throws PlotError outside the grid or over another panel's span.
  Axes& panel(int row, int column, int row_span, int column_span);
  Figure& title(std::string text);

  /// Renders and writes the PNG; throws PlotError naming the file when it cannot.
  void save_png(const std::filesystem::path& path) const;

 private:
  int width_px_;
  int height_px_;
  int rows_;
  int columns_;
  std::string title_;
  std::vector<Axes> panels_;
  std::vector<std::array<int, 2>> spans_;  ///< rows and columns covered, per panel; {0, 0}: covered
};

/// Round tick positions covering [range.min, range.max], about `target` of them.
std::vector<double> nice_ticks(Range range, int target = 6);

}  // namespace fivebar::plot
