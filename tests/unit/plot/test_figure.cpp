#include <cairo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "fivebar/plot/figure.hpp"

namespace fivebar::plot {
namespace {

struct Png {
  cairo_surface_t* surface;
  explicit Png(const std::filesystem::path& path)
      : surface(cairo_image_surface_create_from_png(path.c_str())) {}
  ~Png() { cairo_surface_destroy(surface); }
  bool ok() const { return cairo_surface_status(surface) == CAIRO_STATUS_SUCCESS; }
  int width() const { return cairo_image_surface_get_width(surface); }
  int height() const { return cairo_image_surface_get_height(surface); }
  /// 0xAARRGGBB at a pixel.
  uint32_t pixel(int x, int y) const {
    cairo_surface_flush(surface);
    const auto* data = cairo_image_surface_get_data(surface);
    const int stride = cairo_image_surface_get_stride(surface);
    return *reinterpret_cast<const uint32_t*>(data + y * stride + x * 4);
  }
};

TEST(Figure, WritesARasterWithItsColours) {
  const auto path = std::filesystem::temp_directory_path() / "fivebar_test_figure.png";
  Figure figure(400, 300);
  Raster raster{2, 1, {0.0, 2.0}, {0.0, 1.0}, {palette::kRed, palette::kBlue}};
  figure.panel(0, 0).raster(raster).title("two cells").labels("x", "y");
  figure.save_png(path);
  const Png png(path);
  ASSERT_TRUE(png.ok());
  EXPECT_EQ(png.width(), 400);
  EXPECT_EQ(png.height(), 300);
  // The plot area spans x in [62, 384] px, y in [28, 254] px: left half red, right half blue.
  const uint32_t left = png.pixel(62 + 80, 140);
  const uint32_t right = png.pixel(384 - 80, 140);
  EXPECT_GT((left >> 16) & 0xff, 0xc0u);   // red channel
  EXPECT_LT(left & 0xff, 0x40u);           // little blue
  EXPECT_GT(right & 0xff, 0xa0u);          // blue channel
  EXPECT_LT((right >> 16) & 0xff, 0x40u);  // little red
  std::filesystem::remove(path);
}

TEST(Figure, PanelsLinesAndUnwritablePath) {
  Figure figure(600, 300, 1, 2);
  figure.title("two panels");
  figure.panel(0, 0).polyline({{0, 0}, {1, 1}, {NAN, NAN}, {2, 0}}, palette::kBlack, 2.0, false, "a");
  figure.panel(0, 1).markers({{0, 0}, {3, 4}}, palette::kGreen).equal_aspect();
  EXPECT_THROW(figure.panel(1, 0), PlotError);
  EXPECT_THROW(figure.save_png("/nonexistent-dir/x.png"), PlotError);
  EXPECT_THROW(Figure(0, 10), PlotError);
  Raster wrong{3, 3, {0, 1}, {0, 1}, {palette::kRed}};
  EXPECT_THROW(figure.panel(0, 0).raster(wrong), PlotError);
}

TEST(NiceTicks, RoundStepsCoveringTheRange) {
  const auto ticks = nice_ticks({-0.37, 1.52}, 6);
  ASSERT_GE(ticks.size(), 4u);
  EXPECT_GE(ticks.front(), -0.37);
  EXPECT_LE(ticks.back(), 1.52);
  const double step = ticks[1] - ticks[0];
  for (std::size_t i = 1; i < ticks.size(); ++i) EXPECT_NEAR(ticks[i] - ticks[i - 1], step, 1e-12);
  EXPECT_NEAR(step, 0.5, 1e-12);
  EXPECT_EQ(nice_ticks({-540, 540}, 6).front(), -400);
  EXPECT_EQ(nice_ticks({1, 1}).size(), 1u);
}

}  // namespace
}  // namespace fivebar::plot
