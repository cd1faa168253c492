#include <cairo.h>
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>

#include "../../support/png_image.hpp"
#include "fivebar/plot/figure.hpp"

namespace fivebar::plot {
namespace {

using Png = test::PngImage;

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
  figure.panel(0, 0).polyline({{0, 0}, {1, 1}, {NAN, NAN}, {2, 0}}, palette::kBlack, 2.0, false,
                              "a");
  figure.panel(0, 1).markers({{0, 0}, {3, 4}}, palette::kGreen).equal_aspect();
  EXPECT_THROW(figure.panel(1, 0), PlotError);
  EXPECT_THROW(figure.save_png("/nonexistent-dir/x.png"), PlotError);
  EXPECT_THROW(Figure(0, 10), PlotError);
  Raster wrong{3, 3, {0, 1}, {0, 1}, {palette::kRed}};
  EXPECT_THROW(figure.panel(0, 0).raster(wrong), PlotError);
}

TEST(Figure, SpannedPanelsCoverTheirCellsAndFramesSitOutsideThePlotArea) {
  const auto path = std::filesystem::temp_directory_path() / "fivebar_test_figure_spans.png";
  Figure figure(400, 300, 2, 2);
  figure.panel(0, 0, 2, 1).raster({1, 1, {0.0, 1.0}, {0.0, 1.0}, {palette::kRed}});
  figure.panel(0, 1, 2, 1).raster({1, 1, {0.0, 1.0}, {0.0, 1.0}, {palette::kBlue}});
  EXPECT_NO_THROW(figure.panel(0, 0, 2, 1));          // the same span again
  EXPECT_THROW(figure.panel(1, 0), PlotError);        // covered by (0, 0)
  EXPECT_THROW(figure.panel(0, 0, 1, 2), PlotError);  // already spans other cells
  EXPECT_THROW(figure.panel(0, 1, 3, 1), PlotError);  // beyond the grid
  EXPECT_THROW(figure.panel(0, 0, 0, 1), PlotError);
  figure.save_png(path);
  const Png png(path);
  ASSERT_TRUE(png.ok());
  // Each panel is 200 x 300 px; its plot area spans x in [62, 184), y in [28, 254).
  EXPECT_EQ(png.pixel(100, 150), 0xffd62629u);  // kRed over the whole height
  EXPECT_EQ(png.pixel(300, 150), 0xff1f78b5u);  // kBlue
  EXPECT_EQ(png.pixel(61, 150), 0xff000000u);   // the frame, one whole pixel left of the area
  EXPECT_EQ(png.pixel(62, 150), 0xffd62629u);
  EXPECT_EQ(png.pixel(100, 27), 0xff000000u);
  std::filesystem::remove(path);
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
