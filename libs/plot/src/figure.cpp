#include "fivebar/plot/figure.hpp"

#include <cairo.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <iterator>
#include <limits>
#include <memory>

namespace fivebar::plot {

namespace palette {

Color series(std::size_t index) {
  static constexpr std::array<Color, 10> kCycle{Color{0.12, 0.47, 0.71}, Color{1.0, 0.5, 0.05},
                                                Color{0.17, 0.63, 0.17}, Color{0.84, 0.15, 0.16},
                                                Color{0.58, 0.40, 0.74}, Color{0.55, 0.34, 0.29},
                                                Color{0.89, 0.47, 0.76}, Color{0.5, 0.5, 0.5},
                                                Color{0.74, 0.74, 0.13}, Color{0.09, 0.75, 0.81}};
  return kCycle[index % kCycle.size()];
}

Color lighten(const Color& color, double amount) {
  const auto mix = [amount](double channel) { return channel + (1.0 - channel) * amount; };
  return {mix(color.r), mix(color.g), mix(color.b), color.a};
}

}  // namespace palette

Axes& Axes::title(std::string text) {
  title_ = std::move(text);
  return *this;
}

Axes& Axes::labels(std::string x_label, std::string y_label) {
  x_label_ = std::move(x_label);
  y_label_ = std::move(y_label);
  return *this;
}

Axes& Axes::limits(Range x, Range y) {
  x_limits_ = x;
  y_limits_ = y;
  has_limits_ = true;
  return *this;
}

Axes& Axes::equal_aspect(bool on) {
  equal_aspect_ = on;
  return *this;
}

Axes& Axes::ticks(std::vector<double> x_ticks, std::vector<double> y_ticks) {
  x_ticks_ = std::move(x_ticks);
  y_ticks_ = std::move(y_ticks);
  return *this;
}

Axes& Axes::legend_outside(bool on) {
  legend_outside_ = on;
  return *this;
}

Axes& Axes::raster(Raster image) {
  if (image.cells.size() != image.rows * image.columns) {
    throw PlotError("raster has " + std::to_string(image.cells.size()) + " cells, expected " +
                    std::to_string(image.rows * image.columns));
  }
  rasters_.push_back(std::move(image));
  return *this;
}

Axes& Axes::polyline(std::vector<Point> points, Color color, double width_px, bool dashed,
                     std::string label) {
  if (!label.empty()) {
    legend_.push_back({std::move(label), color, dashed ? Swatch::DashedLine : Swatch::Line});
  }
  lines_.push_back({std::move(points), color, width_px, dashed});
  return *this;
}

Axes& Axes::markers(std::vector<Point> points, Color color, double radius_px, std::string label) {
  if (!label.empty()) legend_.push_back({std::move(label), color, Swatch::Marker});
  markers_.push_back({std::move(points), color, radius_px});
  return *this;
}

Axes& Axes::polygon(std::vector<Point> points, Color fill, Color edge) {
  polygons_.push_back({std::move(points), fill, edge});
  return *this;
}

Axes& Axes::text(Point at, std::string label, Color color) {
  texts_.push_back({at, std::move(label), color});
  return *this;
}

Axes& Axes::legend_entry(std::string label, Color color) {
  legend_.push_back({std::move(label), color, Swatch::Box});
  return *this;
}

std::array<Range, 2> Axes::visible_ranges() const {
  if (has_limits_) return {x_limits_, y_limits_};
  constexpr double inf = std::numeric_limits<double>::infinity();
  Range x{inf, -inf};
  Range y{inf, -inf};
  const auto grow = [&](const Point& p) {
    if (!std::isfinite(p.x) || !std::isfinite(p.y)) return;
    x = {std::min(x.min, p.x), std::max(x.max, p.x)};
    y = {std::min(y.min, p.y), std::max(y.max, p.y)};
  };
  for (const auto& image : rasters_) {
    grow({image.x.min, image.y.min});
    grow({image.x.max, image.y.max});
  }
  for (const auto& line : lines_) std::for_each(line.points.begin(), line.points.end(), grow);
  for (const auto& set : markers_) std::for_each(set.points.begin(), set.points.end(), grow);
  for (const auto& shape : polygons_) std::for_each(shape.points.begin(), shape.points.end(), grow);
  if (x.min > x.max) return {Range{0.0, 1.0}, Range{0.0, 1.0}};
  const auto pad = [](Range r) {
    const double span = r.max - r.min;
    const double margin = span > 0.0 ? 0.04 * span : std::max(1.0, std::abs(r.min) * 0.1);
    return Range{r.min - margin, r.max + margin};
  };
  return {rasters_.empty() ? pad(x) : x, rasters_.empty() ? pad(y) : y};
}

std::vector<double> nice_ticks(Range range, int target) {
  const double span = range.max - range.min;
  if (!(span > 0.0) || !std::isfinite(span)) return {range.min};
  const double raw = span / std::max(target, 1);
  const double magnitude = std::pow(10.0, std::floor(std::log10(raw)));
  double step = magnitude;
  for (const double factor : {1.0, 2.0, 2.5, 5.0, 10.0}) {
    step = factor * magnitude;
    if (step >= raw) break;
  }
  std::vector<double> ticks;
  for (double tick = std::ceil(range.min / step) * step; tick <= range.max + step * 1e-9;
       tick += step) {
    ticks.push_back(std::abs(tick) < step * 1e-9 ? 0.0 : tick);
  }
  return ticks;
}

namespace {

struct SurfaceDeleter {
  void operator()(cairo_surface_t* surface) const { cairo_surface_destroy(surface); }
};
struct ContextDeleter {
  void operator()(cairo_t* context) const { cairo_destroy(context); }
};

void set_color(cairo_t* cr, const Color& color) {
  cairo_set_source_rgba(cr, color.r, color.g, color.b, color.a);
}

std::string tick_label(double value) {
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%g", value);
  return buffer;
}

/// Maps data coordinates to pixels inside one panel's plot area.
struct Frame {
  double left, top, width, height;
  Range x, y;

  double px(double data_x) const { return left + (data_x - x.min) / (x.max - x.min) * width; }
  double py(double data_y) const {
    return top + height - (data_y - y.min) / (y.max - y.min) * height;
  }
};

void draw_text(cairo_t* cr, double x, double y, const std::string& text, double size,
               double align_x, double align_y, double angle = 0.0) {
  cairo_set_font_size(cr, size);
  cairo_text_extents_t extents;
  cairo_text_extents(cr, text.c_str(), &extents);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_rotate(cr, angle);
  cairo_move_to(cr, -extents.width * align_x - extents.x_bearing,
                -extents.height * align_y - extents.y_bearing);
  cairo_show_text(cr, text.c_str());
  cairo_restore(cr);
}

void set_dash(cairo_t* cr, bool dashed) {
  const double dash = 4.0;
  cairo_set_dash(cr, &dash, dashed ? 1 : 0, 0.0);
}

/// Paints a raster as one image: sharp cells when they are larger than a pixel, smoothed when
/// smaller (fine Cartesian grids).
void draw_raster(cairo_t* cr, const Frame& frame, const Raster& image) {
  const int columns = static_cast<int>(image.columns);
  const int rows = static_cast<int>(image.rows);
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, columns, rows));
  if (cairo_surface_status(surface.get()) != CAIRO_STATUS_SUCCESS) {
    throw PlotError("raster too large: " + std::to_string(columns) + " x " + std::to_string(rows));
  }
  unsigned char* data = cairo_image_surface_get_data(surface.get());
  const int stride = cairo_image_surface_get_stride(surface.get());
  const auto channel = [](double value, double alpha) {
    return static_cast<std::uint32_t>(std::lround(std::clamp(value, 0.0, 1.0) * alpha * 255.0));
  };
  for (int row = 0; row < rows; ++row) {
    // Image rows run downwards, raster rows upwards; channels are premultiplied by alpha.
    auto* line = reinterpret_cast<std::uint32_t*>(
        data + static_cast<std::ptrdiff_t>(rows - 1 - row) * stride);
    for (int column = 0; column < columns; ++column) {
      const Color& c = image.cells[static_cast<std::size_t>(row) * image.columns +
                                   static_cast<std::size_t>(column)];
      const double a = std::clamp(c.a, 0.0, 1.0);
      line[column] =
          channel(1.0, a) << 24 | channel(c.r, a) << 16 | channel(c.g, a) << 8 | channel(c.b, a);
    }
  }
  cairo_surface_mark_dirty(surface.get());
  const double x0 = frame.px(image.x.min);
  const double y0 = frame.py(image.y.max);
  const double sx = (frame.px(image.x.max) - x0) / columns;
  const double sy = (frame.py(image.y.min) - y0) / rows;
  cairo_save(cr);
  cairo_translate(cr, x0, y0);
  cairo_scale(cr, sx, sy);
  cairo_set_source_surface(cr, surface.get(), 0.0, 0.0);
  cairo_pattern_t* pattern = cairo_get_source(cr);
  cairo_pattern_set_filter(pattern,
                           sx >= 1.0 && sy >= 1.0 ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
  cairo_pattern_set_extend(pattern, CAIRO_EXTEND_PAD);
  cairo_rectangle(cr, 0.0, 0.0, columns, rows);
  cairo_fill(cr);
  cairo_restore(cr);
}

void draw_swatch(cairo_t* cr, const Axes::LegendEntry& entry, double left, double top) {
  set_color(cr, entry.color);
  switch (entry.swatch) {
    case Axes::Swatch::Box:
      cairo_rectangle(cr, left, top, 14.0, 10.0);
      cairo_fill_preserve(cr);
      set_color(cr, palette::kGrey);
      cairo_set_line_width(cr, 0.5);
      cairo_stroke(cr);
      break;
    case Axes::Swatch::Line:
    case Axes::Swatch::DashedLine:
      cairo_set_line_width(cr, 2.0);
      set_dash(cr, entry.swatch == Axes::Swatch::DashedLine);
      cairo_move_to(cr, left, top + 5.0);
      cairo_line_to(cr, left + 14.0, top + 5.0);
      cairo_stroke(cr);
      set_dash(cr, false);
      break;
    case Axes::Swatch::Marker:
      cairo_arc(cr, left + 7.0, top + 5.0, 3.5, 0.0, 2.0 * M_PI);
      cairo_fill(cr);
      break;
  }
}

constexpr double kLegendFont = 10.0;
constexpr double kLegendRow = 15.0;
constexpr double kLegendSwatch = 18.0;  ///< swatch width and the gap after it [px]

double legend_width(cairo_t* cr, const Axes& axes) {
  double width = 0.0;
  cairo_set_font_size(cr, kLegendFont);
  for (const auto& entry : axes.legend()) {
    cairo_text_extents_t extents;
    cairo_text_extents(cr, entry.label.c_str(), &extents);
    width = std::max(width, extents.x_advance);
  }
  return axes.legend().empty() ? 0.0 : width + kLegendSwatch + 8.0;
}

/// Legend entries stacked from (left, top), on a white box.
void draw_legend(cairo_t* cr, const Axes& axes, double left, double top, double width) {
  if (axes.legend().empty()) return;
  set_color(cr, palette::kWhite);
  cairo_rectangle(cr, left - 4.0, top - 4.0, width,
                  kLegendRow * static_cast<double>(axes.legend().size()) + 4.0);
  cairo_fill(cr);
  double y = top;
  for (const auto& entry : axes.legend()) {
    draw_swatch(cr, entry, left, y);
    set_color(cr, palette::kBlack);
    draw_text(cr, left + kLegendSwatch, y + 5.0, entry.label, kLegendFont, 0.0, 0.5);
    y += kLegendRow;
  }
}

/// The given ticks inside the range, or round ones.
std::vector<double> visible_ticks(const std::vector<double>& given, Range range) {
  if (given.empty()) return nice_ticks(range);
  std::vector<double> ticks;
  const double slack = (range.max - range.min) * 1e-9;
  std::copy_if(given.begin(), given.end(), std::back_inserter(ticks),
               [&](double tick) { return tick >= range.min - slack && tick <= range.max + slack; });
  return ticks;
}

void draw_panel(cairo_t* cr, const Axes& axes, double left, double top, double width,
                double height) {
  constexpr double kMarginLeft = 62.0;
  constexpr double kMarginRight = 16.0;
  constexpr double kMarginTop = 28.0;
  constexpr double kMarginBottom = 46.0;
  const double legend_w = legend_width(cr, axes);
  const double outside_w = axes.is_legend_outside() && legend_w > 0.0 ? legend_w + 10.0 : 0.0;
  auto [x_range, y_range] = axes.visible_ranges();
  Frame frame{left + kMarginLeft,
              top + kMarginTop,
              width - kMarginLeft - kMarginRight - outside_w,
              height - kMarginTop - kMarginBottom,
              x_range,
              y_range};
  if (frame.width <= 10.0 || frame.height <= 10.0) throw PlotError("panel too small to draw");
  if (axes.is_equal_aspect()) {
    const double sx = frame.width / (x_range.max - x_range.min);
    const double sy = frame.height / (y_range.max - y_range.min);
    const double scale = std::min(sx, sy);
    const double w = scale * (x_range.max - x_range.min);
    const double h = scale * (y_range.max - y_range.min);
    frame.left += (frame.width - w) / 2.0;
    frame.top += (frame.height - h) / 2.0;
    frame.width = w;
    frame.height = h;
  }
  // Whole pixels: crisp frame lines and raster edges.
  frame.left = std::round(frame.left);
  frame.top = std::round(frame.top);
  frame.width = std::round(frame.width);
  frame.height = std::round(frame.height);

  cairo_save(cr);
  cairo_rectangle(cr, frame.left, frame.top, frame.width, frame.height);
  cairo_clip(cr);
  for (const auto& image : axes.rasters()) {
    if (!image.cells.empty()) draw_raster(cr, frame, image);
  }
  for (const auto& shape : axes.polygons()) {
    if (shape.points.empty()) continue;
    cairo_move_to(cr, frame.px(shape.points[0].x), frame.py(shape.points[0].y));
    for (const auto& p : shape.points) cairo_line_to(cr, frame.px(p.x), frame.py(p.y));
    cairo_close_path(cr);
    set_color(cr, shape.fill);
    cairo_fill_preserve(cr);
    set_color(cr, shape.edge);
    cairo_set_line_width(cr, 1.0);
    cairo_stroke(cr);
  }
  for (const auto& line : axes.lines()) {
    set_color(cr, line.color);
    cairo_set_line_width(cr, line.width_px);
    set_dash(cr, line.dashed);
    bool pen_down = false;
    for (const auto& p : line.points) {
      // A NaN point lifts the pen: one polyline can hold several curves.
      if (!std::isfinite(p.x) || !std::isfinite(p.y)) {
        pen_down = false;
        continue;
      }
      if (pen_down) {
        cairo_line_to(cr, frame.px(p.x), frame.py(p.y));
      } else {
        cairo_move_to(cr, frame.px(p.x), frame.py(p.y));
        pen_down = true;
      }
    }
    cairo_stroke(cr);
    set_dash(cr, false);
  }
  for (const auto& set : axes.marker_sets()) {
    set_color(cr, set.color);
    for (const auto& p : set.points) {
      cairo_arc(cr, frame.px(p.x), frame.py(p.y), set.radius_px, 0.0, 2.0 * M_PI);
      cairo_fill(cr);
    }
  }
  for (const auto& label : axes.labels_in_data()) {
    set_color(cr, label.color);
    draw_text(cr, frame.px(label.at.x) + 4.0, frame.py(label.at.y) - 4.0, label.text, 11.0, 0.0,
              1.0);
  }
  cairo_restore(cr);

  // Frame, ticks and labels.
  // One pixel wide, just outside the plot area.
  set_color(cr, palette::kBlack);
  cairo_set_line_width(cr, 1.0);
  cairo_rectangle(cr, frame.left - 0.5, frame.top - 0.5, frame.width + 1.0, frame.height + 1.0);
  cairo_stroke(cr);
  for (const double tick : visible_ticks(axes.x_ticks(), frame.x)) {
    const double x = frame.px(tick);
    cairo_move_to(cr, x, frame.top + frame.height);
    cairo_line_to(cr, x, frame.top + frame.height + 4.0);
    cairo_stroke(cr);
    draw_text(cr, x, frame.top + frame.height + 7.0, tick_label(tick), 10.0, 0.5, 0.0);
  }
  for (const double tick : visible_ticks(axes.y_ticks(), frame.y)) {
    const double y = frame.py(tick);
    cairo_move_to(cr, frame.left - 4.0, y);
    cairo_line_to(cr, frame.left, y);
    cairo_stroke(cr);
    draw_text(cr, frame.left - 7.0, y, tick_label(tick), 10.0, 1.0, 0.5);
  }
  // Labels and title follow the frame, which equal_aspect may have shrunk.
  draw_text(cr, frame.left + frame.width / 2.0, frame.top + frame.height + kMarginBottom - 6.0,
            axes.x_label(), 12.0, 0.5, 1.0);
  draw_text(cr, frame.left - kMarginLeft + 6.0, frame.top + frame.height / 2.0, axes.y_label(),
            12.0, 0.5, 0.0, -M_PI / 2.0);
  draw_text(cr, frame.left + frame.width / 2.0, frame.top - kMarginTop + 6.0, axes.title_text(),
            13.0, 0.5, 0.0);

  if (axes.is_legend_outside()) {
    draw_legend(cr, axes, frame.left + frame.width + 14.0, frame.top + 4.0, legend_w);
  } else {
    // Top right inside the frame.
    draw_legend(cr, axes, frame.left + frame.width - legend_w, frame.top + 8.0, legend_w);
  }
}

}  // namespace

Figure::Figure(int width_px, int height_px, int rows, int columns)
    : width_px_(width_px), height_px_(height_px), rows_(rows), columns_(columns) {
  if (width_px <= 0 || height_px <= 0 || rows <= 0 || columns <= 0) {
    throw PlotError("figure size and grid must be positive");
  }
  panels_.resize(static_cast<std::size_t>(rows * columns));
  spans_.assign(panels_.size(), {1, 1});
}

Axes& Figure::panel(int row, int column) {
  return panel(row, column, 1, 1);
}

Axes& Figure::panel(int row, int column, int row_span, int column_span) {
  const std::string name = "panel (" + std::to_string(row) + ", " + std::to_string(column) + ")";
  if (row < 0 || row >= rows_ || column < 0 || column >= columns_) throw PlotError("no " + name);
  if (row_span < 1 || column_span < 1 || row + row_span > rows_ ||
      column + column_span > columns_) {
    throw PlotError(name + " cannot span " + std::to_string(row_span) + " x " +
                    std::to_string(column_span) + " cells of a " + std::to_string(rows_) + " x " +
                    std::to_string(columns_) + " grid");
  }
  const auto slot = [this](int r, int c) { return static_cast<std::size_t>(r * columns_ + c); };
  const std::array<int, 2> span{row_span, column_span};
  auto& own = spans_[slot(row, column)];
  if (own == span) return panels_[slot(row, column)];
  if (own == std::array<int, 2>{0, 0}) throw PlotError(name + " is covered by another panel");
  if (own != std::array<int, 2>{1, 1}) throw PlotError(name + " already spans other cells");
  for (int r = row; r < row + row_span; ++r) {
    for (int c = column; c < column + column_span; ++c) {
      if (spans_[slot(r, c)] != std::array<int, 2>{1, 1}) {
        throw PlotError(name + " would overlap the span of another panel");
      }
    }
  }
  for (int r = row; r < row + row_span; ++r) {
    for (int c = column; c < column + column_span; ++c) spans_[slot(r, c)] = {0, 0};
  }
  own = span;
  return panels_[slot(row, column)];
}

Figure& Figure::title(std::string text) {
  title_ = std::move(text);
  return *this;
}

void Figure::save_png(const std::filesystem::path& path) const {
  std::unique_ptr<cairo_surface_t, SurfaceDeleter> surface(
      cairo_image_surface_create(CAIRO_FORMAT_ARGB32, width_px_, height_px_));
  std::unique_ptr<cairo_t, ContextDeleter> context(cairo_create(surface.get()));
  cairo_t* cr = context.get();
  set_color(cr, palette::kWhite);
  cairo_paint(cr);
  cairo_select_font_face(cr, "sans-serif", CAIRO_FONT_SLANT_NORMAL, CAIRO_FONT_WEIGHT_NORMAL);
  const double title_height = title_.empty() ? 0.0 : 30.0;
  if (!title_.empty()) {
    set_color(cr, palette::kBlack);
    draw_text(cr, width_px_ / 2.0, 8.0, title_, 16.0, 0.5, 0.0);
  }
  const double panel_w = static_cast<double>(width_px_) / columns_;
  const double panel_h = (height_px_ - title_height) / rows_;
  for (int row = 0; row < rows_; ++row) {
    for (int column = 0; column < columns_; ++column) {
      const auto slot = static_cast<std::size_t>(row * columns_ + column);
      const auto [row_span, column_span] = spans_[slot];
      if (row_span == 0) continue;
      draw_panel(cr, panels_[slot], column * panel_w, title_height + row * panel_h,
                 column_span * panel_w, row_span * panel_h);
    }
  }
  if (cairo_status(cr) != CAIRO_STATUS_SUCCESS) {
    throw PlotError(std::string("drawing failed: ") + cairo_status_to_string(cairo_status(cr)));
  }
  const cairo_status_t written = cairo_surface_write_to_png(surface.get(), path.c_str());
  if (written != CAIRO_STATUS_SUCCESS) {
    throw PlotError(path.string() + ": cannot write PNG: " + cairo_status_to_string(written));
  }
}

}  // namespace fivebar::plot
