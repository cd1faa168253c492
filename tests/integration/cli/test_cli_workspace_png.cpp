// `fivebar workspace --png`: the picture is written, readable, and its joint-space map shows the
// colour of each cell's verdict, computed here independently from the kinematics.
#include <gtest/gtest.h>

#include <unistd.h>
#include <algorithm>
#include <array>
#include <cstdint>
#include <filesystem>
#include <fstream>
#include <memory>
#include <optional>
#include <string>

#include "../../support/png_image.hpp"
#include "../../support/run_command.hpp"
#include "fivebar/kinematics/five_bar.hpp"
#include "fivebar/plot/figure.hpp"

namespace {

using fivebar::kinematics::CellState;
using fivebar::kinematics::FiveBar;
using fivebar::kinematics::Reason;
using fivebar::model::WorkingMode;
using fivebar::plot::Color;
using fivebar::test::PngImage;
using fivebar::test::run_command;
namespace palette = fivebar::plot::palette;

constexpr double kDeg = 3.14159265358979323846 / 180.0;
constexpr int kWidth = 1800;   // kWorkspaceFigureWidth
constexpr int kHeight = 1260;  // kWorkspaceFigureHeight

std::string cli(const std::string& arguments) {
  return std::string(FIVEBAR_CLI) + " " + arguments;
}

std::filesystem::path temp_file(const std::string& name) {
  return std::filesystem::temp_directory_path() /
         ("fivebar_png_" + std::to_string(::getpid()) + "_" + name);
}

std::uint32_t argb(const Color& c) {
  const auto channel = [](double v) { return static_cast<std::uint32_t>(v * 255.0 + 0.5); };
  return 0xff000000u | channel(c.r) << 16 | channel(c.g) << 8 | channel(c.b);
}

/// The joint-space map's plot area, found from its one-pixel black frame: the outermost rows and
/// columns of its panel (the top left 900 x 790 px of the picture, title row included) holding a
/// black run longer than any black region of the map.
struct MapArea {
  int left = 0, top = 0, width = 0, height = 0;

  static std::optional<MapArea> find(const PngImage& png) {
    const int right = std::min(png.width(), 900);
    const int bottom = std::min(png.height(), 790);
    const auto black = [&](int x, int y) { return png.pixel(x, y) == 0xff000000u; };
    const auto columns = edges(right, bottom, [&](int x, int y) { return black(x, y); });
    const auto rows = edges(bottom, right, [&](int y, int x) { return black(x, y); });
    if (!columns || !rows) return std::nullopt;
    return MapArea{(*columns)[0] + 1, (*rows)[0] + 1, (*columns)[1] - (*columns)[0] - 1,
                   (*rows)[1] - (*rows)[0] - 1};
  }

  /// First and last of `lines` lines of `length` pixels that hold a black run of 300 pixels.
  template <typename Black>
  static std::optional<std::array<int, 2>> edges(int lines, int length, Black black) {
    constexpr int kRun = 300;
    std::optional<std::array<int, 2>> found;
    for (int i = 0; i < lines; ++i) {
      int run = 0;
      for (int j = 0; j < length && run < kRun; ++j) run = black(i, j) ? run + 1 : 0;
      if (run < kRun) continue;
      if (!found) found = std::array<int, 2>{i, i};
      (*found)[1] = i;
    }
    return found;
  }

  /// Pixel of (q1, q3) [deg] on the principal turn.
  std::uint32_t at(const PngImage& png, double q1, double q3) const {
    const int x = left + static_cast<int>((q1 + 180.0) / 360.0 * width);
    const int y = top + static_cast<int>((180.0 - q3) / 360.0 * height);
    return png.pixel(x, y);
  }
};

/// True when every 1-degree sample within `radius` [deg] of (q1, q3) has this verdict (and mode,
/// when given), so that the cell's pixel does not depend on a pixel's rounding.
bool uniform_around(const FiveBar& five_bar, double q1, double q3, CellState state,
                    std::optional<Reason> reason, std::optional<WorkingMode> mode, int radius = 4) {
  for (int d1 = -radius; d1 <= radius; ++d1) {
    for (int d3 = -radius; d3 <= radius; ++d3) {
      const fivebar::kinematics::Joints q{(q1 + d1) * kDeg, (q3 + d3) * kDeg};
      const auto verdict = five_bar.interference(q);
      if (verdict.state != state || (reason && verdict.reason != *reason)) return false;
      if (mode && five_bar.working_mode(q) != mode) return false;
    }
  }
  return true;
}

class WorkspacePng : public ::testing::Test {
 protected:
  void TearDown() override { std::filesystem::remove(file_); }

  /// Runs `fivebar workspace --png` with these options; reads the PNG back and finds the map.
  void draw(const std::string& options) {
    const auto result =
        run_command(cli("workspace --quiet " + options + " --png " + file_.string()));
    ASSERT_EQ(result.exit_code, 0) << result.err;
    png_ = std::make_unique<PngImage>(file_);
    ASSERT_TRUE(png_->ok());
    EXPECT_EQ(png_->width(), kWidth);
    EXPECT_EQ(png_->height(), kHeight);
    const auto area = MapArea::find(*png_);
    ASSERT_TRUE(area);
    EXPECT_NEAR(area->width, area->height, 2);  // equal aspect
    EXPECT_GT(area->width, 600);
    area_ = *area;
  }
  /// Pixel of (q1, q3) [deg] in the map.
  std::uint32_t at(double q1, double q3) const { return area_.at(*png_, q1, q3); }

  const std::filesystem::path file_ = temp_file("workspace.png");
  std::unique_ptr<PngImage> png_;
  MapArea area_;
};

TEST_F(WorkspacePng, DextarMapShowsEachVerdictInItsColour) {
  ASSERT_NO_FATAL_FAILURE(draw(""));

  const FiveBar five_bar(fivebar::model::dextar());
  // DESIGN.md §2: C = (0, 0.330) m in mode -+ is (106.378, 73.622) deg, free.
  ASSERT_TRUE(uniform_around(five_bar, 106.378, 73.622, CellState::Free, std::nullopt,
                             WorkingMode::MinusPlus));
  EXPECT_EQ(at(106.378, 73.622), argb(palette::kWorkingModes[1]));
  // Proximal links crossing each other above the base: blocked by interference, black.
  ASSERT_TRUE(uniform_around(five_bar, 0.0, 160.0, CellState::Blocked, std::nullopt, std::nullopt));
  ASSERT_NE(five_bar.interference({0.0, 160.0 * kDeg}).reason, Reason::Disassembled);
  EXPECT_EQ(at(0.0, 160.0), argb(palette::kInterference));
  // Elbows too far apart for the distal links: the chain cannot close.
  ASSERT_TRUE(uniform_around(five_bar, -150.0, 0.0, CellState::Blocked, Reason::Disassembled,
                             std::nullopt));
  EXPECT_EQ(at(-150.0, 0.0), argb(palette::kDisassembled));
  // Some restricted patch wide enough to sample: a lighter tint of its mode's colour.
  bool restricted_seen = false;
  for (double q1 = -170.0; q1 < 170.0 && !restricted_seen; q1 += 2.0) {
    for (double q3 = -170.0; q3 < 170.0 && !restricted_seen; q3 += 2.0) {
      const auto mode = five_bar.working_mode({q1 * kDeg, q3 * kDeg});
      if (!mode ||
          !uniform_around(five_bar, q1, q3, CellState::Restricted, std::nullopt, mode, 3)) {
        continue;
      }
      restricted_seen = true;
      const Color free = palette::kWorkingModes[static_cast<std::size_t>(*mode)];
      EXPECT_EQ(at(q1, q3), argb(palette::lighten(free, palette::kRestrictedTint)))
          << q1 << ", " << q3;
    }
  }
  EXPECT_TRUE(restricted_seen);
}

TEST_F(WorkspacePng, ObstaclesHaveTheirOwnColourInTheMap) {
  // Our own post, so the test does not follow edits of deploy/obstacles/move4.yaml.
  const auto obstacles = temp_file("post.yaml");
  {
    std::ofstream file(obstacles);
    file << "tool_radius: 0.010\nobstacles:\n  - name: post\n"
            "    circle: {centre: [0.0, 0.300], radius: 0.025}\n";
  }
  draw("--obstacles " + obstacles.string());
  std::filesystem::remove(obstacles);
  ASSERT_FALSE(HasFatalFailure());
  // The tool at the centre of the post, 35 mm inside the blocked disc, in mode -+.
  const FiveBar five_bar(fivebar::model::dextar());
  const auto q = five_bar.inverse({0.0, 0.300}, WorkingMode::MinusPlus);
  ASSERT_TRUE(q);
  EXPECT_EQ(at((*q)[0] / kDeg, (*q)[1] / kDeg), argb(palette::kObstacle));
  // (0.25, 0.10) m is over 200 mm from the post: still the free -+ colour.
  const auto clear = five_bar.inverse({0.25, 0.10}, WorkingMode::MinusPlus);
  ASSERT_TRUE(clear);
  const double q1 = (*clear)[0] / kDeg;
  const double q3 = (*clear)[1] / kDeg;
  ASSERT_TRUE(
      uniform_around(five_bar, q1, q3, CellState::Free, std::nullopt, WorkingMode::MinusPlus));
  EXPECT_EQ(at(q1, q3), argb(palette::kWorkingModes[1]));
}

TEST_F(WorkspacePng, Rp5ahShowsTheModesItDoesNotAllow) {
  ASSERT_NO_FATAL_FAILURE(draw("--robot rp5ah"));
  const FiveBar five_bar(fivebar::model::rp5ah());
  int checked = 0;
  for (double q1 = -170.0; q1 < 170.0; q1 += 10.0) {
    for (double q3 = -170.0; q3 < 170.0; q3 += 10.0) {
      const auto mode = five_bar.working_mode({q1 * kDeg, q3 * kDeg});
      // The map blocks the free cells of the modes the robot does not allow.
      if (!mode || !uniform_around(five_bar, q1, q3, CellState::Free, std::nullopt, mode)) continue;
      const Color expected =
          *mode == WorkingMode::MinusPlus ? palette::kWorkingModes[1] : palette::kModeNotAllowed;
      EXPECT_EQ(at(q1, q3), argb(expected)) << q1 << ", " << q3;
      ++checked;
    }
  }
  EXPECT_GT(checked, 20);
}

TEST_F(WorkspacePng, BadPathExitsWithStatus2AndWritesNothing) {
  const std::filesystem::path missing = temp_file("no-such-dir") / "map.png";
  auto result = run_command(cli("workspace --quiet --png " + missing.string()));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("--png"), std::string::npos) << result.err;
  EXPECT_NE(result.err.find("does not exist"), std::string::npos) << result.err;
  EXPECT_FALSE(std::filesystem::exists(missing.parent_path()));

  const auto directory = temp_file("a-directory");
  std::filesystem::create_directory(directory);
  result = run_command(cli("workspace --quiet --png " + directory.string()));
  EXPECT_EQ(result.exit_code, 2);
  EXPECT_NE(result.err.find("is a directory"), std::string::npos) << result.err;
  EXPECT_TRUE(std::filesystem::is_empty(directory));
  std::filesystem::remove(directory);
}

}  // namespace
