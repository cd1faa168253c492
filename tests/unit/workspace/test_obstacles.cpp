// Obstacle validation, the YAML format, FCL distances against closed forms, obstacles in the map.
#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "fivebar/workspace/joint_map.hpp"
#include "obstacle_distance.hpp"

namespace {

using namespace fivebar::workspace;
using fivebar::kinematics::CellState;
using fivebar::kinematics::Reason;
using fivebar::test::point_obstacle;
constexpr double kDeg = std::numbers::pi / 180.0;

ObstacleSet sample_set() {
  ObstacleSet set;
  set.tool_radius = 0.01;
  set.obstacles.push_back({"post", Circle{Vec2(0.0, 0.30), 0.03}});
  set.obstacles.push_back({"bar", Box{Vec2(0.12, 0.20), Vec2(0.10, 0.03), 30.0 * kDeg}});
  set.obstacles.push_back(
      {"wedge", ConvexPolygon{{Vec2(-0.15, 0.15), Vec2(-0.05, 0.12), Vec2(-0.08, 0.22)}}});
  return set;
}

std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const ObstacleError& error) {
    return error.what();
  }
  return "";
}

TEST(Obstacles, ValidationRejectsBadShapesWithClearMessages) {
  EXPECT_NE(error_of([] {
              Circle{Vec2(std::nan(""), 0.0), 0.1}.validate();
            }).find("finite"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              Circle{Vec2(0.0, 0.0), -0.1}.validate();
            }).find("positive"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              Circle{Vec2(0.0, 0.0), std::nan("")}.validate();
            }).find("finite"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              Box{Vec2(0.0, 0.0), Vec2(0.1, 0.0), 0.0}.validate();
            }).find("positive"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              Box{Vec2(0.0, 0.0), Vec2(0.1, 0.1), std::nan("")}.validate();
            }).find("angle"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              ConvexPolygon{{Vec2(0, 0), Vec2(1, 0)}}.validate();
            }).find("at least 3"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              ConvexPolygon{{Vec2(0, 0), Vec2(1, 0), Vec2(2, 0)}}.validate();
            }).find("collinear"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              ConvexPolygon{{Vec2(0, 0), Vec2(0, 0), Vec2(1, 1)}}.validate();
            }).find("degenerate"),
            std::string::npos);
  EXPECT_NE(error_of([] {
              ConvexPolygon{{Vec2(0, 0), Vec2(2, 0), Vec2(1, 0.2), Vec2(1, 2)}}.validate();
            }).find("not convex"),
            std::string::npos);
  const std::string pentagram = error_of([] {
    std::vector<Vec2> star;
    for (int i = 0; i < 5; ++i) {
      const double a = 2.0 * std::numbers::pi * (2 * i) / 5.0;
      star.emplace_back(std::cos(a), std::sin(a));
    }
    ConvexPolygon{star}.validate();
  });
  EXPECT_NE(pentagram.find("not convex"), std::string::npos) << pentagram;
  EXPECT_NE(error_of([] {
              Obstacle{"pin", Circle{Vec2(0, 0), 0.0}}.validate();
            }).find("'pin'"),
            std::string::npos);
  ObstacleSet set = sample_set();
  set.tool_radius = -0.01;
  EXPECT_NE(error_of([&] { set.validate(); }).find("tool_radius"), std::string::npos);
  EXPECT_THROW(ObstacleField{set}, ObstacleError);
  EXPECT_NO_THROW(sample_set().validate());
}

TEST(Obstacles, YamlRoundsTheShapesAndNamesFileLineAndField) {
  const auto set = obstacles_from_yaml(R"(tool_radius: 0.01
links_must_clear: true
obstacles:
  - name: a
    circle: {centre: [0.1, 0.2], radius: 0.03}
  - name: b
    box: {centre: [0.0, 0.3], size: [0.1, 0.02], angle_deg: 90}
  - polygon: [[0, 0], [0.1, 0], [0, 0.1]]
)",
                                       "test.yaml");
  ASSERT_EQ(set.obstacles.size(), 3u);
  EXPECT_TRUE(set.links_must_clear);
  EXPECT_DOUBLE_EQ(std::get<Circle>(set.obstacles[0].shape).radius, 0.03);
  EXPECT_NEAR(std::get<Box>(set.obstacles[1].shape).angle, std::numbers::pi / 2.0, 1e-15);
  EXPECT_EQ(set.obstacles[2].name, "obstacle 2");
  const auto fails = [](const std::string& text) {
    return error_of([&] { obstacles_from_yaml(text, "bad.yaml"); });
  };
  EXPECT_NE(fails("obstacles:\n  - circle: {centre: [0, 0], radius: -1}\n").find("bad.yaml:2"),
            std::string::npos);
  EXPECT_NE(fails("obstacles:\n  - circle: {centre: [0, .nan], radius: 1}\n").find("finite"),
            std::string::npos);
  EXPECT_NE(fails("obstacles:\n  - circle: {centre: [0, 0], radius: 1}\n    box: {}\n")
                .find("exactly one shape"),
            std::string::npos);
  EXPECT_NE(fails("obstacles:\n  - circle: {centre: [0, 0], radius: 1, colour: red}\n")
                .find("unknown field"),
            std::string::npos);
  EXPECT_NE(fails("obstacles:\n  - polygon: [[0, 0], [1, 1], [2, 2]]\n").find("collinear"),
            std::string::npos);
  EXPECT_NE(fails("tool_radius: -1\nobstacles: []\n").find("tool_radius"), std::string::npos);
  EXPECT_NE(fails("nothing: 1\n").find("unknown field"), std::string::npos);
  EXPECT_NE(fails("obstacles: [\n").find("not valid YAML"), std::string::npos);
  EXPECT_NE(error_of([] { load_obstacles("/nonexistent/obstacles.yaml"); }).find("cannot open"),
            std::string::npos);
}

// Issue 18: yaml-cpp kept the first of two entries and the second was silently ignored.
TEST(Obstacles, ADuplicateKeyInAnObstacleFileIsRefused) {
  const auto fails = [](const std::string& text) {
    return error_of([&] { obstacles_from_yaml(text, "bad.yaml"); });
  };
  EXPECT_EQ(fails("tool_radius: 0.01\ntool_radius: 0.5\nobstacles: []\n"),
            "bad.yaml:2: key 'tool_radius' given twice (first at line 1)");
  EXPECT_EQ(fails("obstacles:\n  - name: a\n    circle: {centre: [0, 0.3], radius: 0.01, "
                  "radius: 0.2}\n"),
            "bad.yaml:3: key 'radius' given twice (first at line 3)");
}

/// An obstacle file of `count` posts, one a line after the two of the header.
std::string posts_yaml(std::size_t count) {
  std::string text = "tool_radius: 0.01\nobstacles:\n";
  for (std::size_t i = 0; i < count; ++i) {
    text += "  - {name: p" + std::to_string(i) + ", circle: {centre: [0.0, 0.3], radius: 0.001}}\n";
  }
  return text;
}

// Issue 18: 100,000 obstacles cost the CLI 468 MB and 4 s before the rejection. The reader stops
// at the first entry beyond the cap, before it builds a node of the list.
TEST(Obstacles, AnObstacleFileOfAHundredThousandObstaclesIsRejectedWhileReading) {
  EXPECT_EQ(
      obstacles_from_yaml(posts_yaml(ObstacleSet::kMaxObstacles), "cap.yaml").obstacles.size(),
      256u);
  const std::string error = error_of([] { obstacles_from_yaml(posts_yaml(100'000), "many.yaml"); });
  EXPECT_EQ(error,
            "many.yaml:259: obstacles[256]: at least 257 obstacles: above the cap of 256 obstacles "
            "(MAX_OBSTACLES)");
  ObstacleSet set;
  set.obstacles.resize(257, {"p", Circle{Vec2(0.0, 0.3), 0.001}});
  EXPECT_EQ(error_of([&] { set.validate(); }),
            "257 obstacles: above the cap of 256 obstacles (MAX_OBSTACLES)");
}

TEST(Obstacles, ShippedMove4SetBlocksTheStraightLineButNotItsEnds) {
  const ObstacleField field(load_obstacles(FIVEBAR_SOURCE_DIR "/deploy/obstacles/move4.yaml"));
  EXPECT_FALSE(field.tool_hit(Vec2(-0.180, 0.300)));
  EXPECT_FALSE(field.tool_hit(Vec2(0.180, 0.300)));
  bool blocked = false;
  for (double x = -0.180; x <= 0.180; x += 0.001) blocked = blocked || field.tool_hit(Vec2(x, 0.3));
  EXPECT_TRUE(blocked);
  const FiveBar five_bar(fivebar::model::dextar());
  for (const Vec2& end : {Vec2(-0.180, 0.300), Vec2(0.180, 0.300)}) {
    const auto q = five_bar.inverse(end, fivebar::model::WorkingMode::MinusPlus);
    ASSERT_TRUE(q);
    EXPECT_EQ(five_bar.interference(*q).state, CellState::Free);
  }
}

TEST(Obstacles, FclToolDistanceMatchesClosedForms) {
  const ObstacleSet set = sample_set();
  const ObstacleField field(set);
  std::mt19937_64 random(11);
  std::uniform_real_distribution<double> x(-0.3, 0.3);
  std::uniform_real_distribution<double> y(0.0, 0.45);
  for (int i = 0; i < 3000; ++i) {
    const Vec2 p(x(random), y(random));
    for (std::size_t k = 0; k < set.obstacles.size(); ++k) {
      const double exact = point_obstacle(p, set.obstacles[k]) - set.tool_radius;
      const double fcl = field.tool_distance(p, k);
      if (exact > 0.0)
        ASSERT_NEAR(fcl, exact, 1e-7) << p.transpose() << " obstacle " << k;
      else
        ASSERT_LE(fcl, 1e-6);
    }
  }
}

TEST(Obstacles, BoxCornersLieOnTheBoxInCounterClockwiseOrder) {
  const ObstacleSet set = sample_set();
  const ObstacleField field(set);
  const Box& box = std::get<Box>(set.obstacles[1].shape);
  const auto corners = box.corners();
  ASSERT_EQ(corners.size(), 4u);
  for (std::size_t i = 0; i < 4; ++i) {
    EXPECT_NEAR(point_obstacle(corners[i], set.obstacles[1]), 0.0, 1e-12);
    EXPECT_LE(field.tool_distance(corners[i], 1), 0.0);
    EXPECT_NEAR(field.tool_distance(corners[i] + 0.05 * (corners[i] - box.centre).normalized(), 1),
                0.05 - set.tool_radius, 1e-7);
    const Vec2 a = corners[(i + 1) % 4] - corners[i];
    const Vec2 b = corners[(i + 2) % 4] - corners[(i + 1) % 4];
    EXPECT_GT(fivebar::test::cross2(a, b), 0.0);
  }
}

TEST(Obstacles, MapBlocksExactlyTheCellsWhoseToolDiscTouches) {
  const FiveBar five_bar(fivebar::model::dextar());
  MapOptions options;
  options.grid = GridSpec{180};
  const JointMap plain = JointMap::build(five_bar, options);
  options.obstacles = sample_set();
  const JointMap blocked = JointMap::build(five_bar, options);
  std::size_t obstacle_cells = 0;
  for (int i1 = 0; i1 < plain.size(); ++i1) {
    for (int i3 = 0; i3 < plain.size(); ++i3) {
      if (plain.state(i1, i3) == CellState::Blocked) {
        ASSERT_EQ(blocked.cell(i1, i3).reason, plain.cell(i1, i3).reason);
        continue;
      }
      const Vec2 tool = *five_bar.direct(plain.centre(i1, i3));
      double clearance = 1e9;
      for (const auto& obstacle : options.obstacles.obstacles) {
        clearance =
            std::min(clearance, point_obstacle(tool, obstacle) - options.obstacles.tool_radius);
      }
      if (std::abs(clearance) < 1e-7) continue;  // on the edge: either verdict is right
      const bool hit = clearance <= 0.0;
      obstacle_cells += hit ? 1 : 0;
      ASSERT_EQ(blocked.reason(i1, i3) == Reason::Obstacle, hit) << i1 << "," << i3;
      ASSERT_EQ(blocked.state(i1, i3), hit ? CellState::Blocked : plain.state(i1, i3));
    }
  }
  EXPECT_GT(obstacle_cells, 50u);
}

TEST(Obstacles, LinksThatMustClearBlockMoreCells) {
  const FiveBar five_bar(fivebar::model::dextar());
  MapOptions options;
  options.grid = GridSpec{120};
  options.obstacles = sample_set();
  const JointMap tool_only = JointMap::build(five_bar, options);
  options.obstacles.links_must_clear = true;
  const JointMap links = JointMap::build(five_bar, options);
  std::size_t extra = 0;
  for (int i1 = 0; i1 < 120; ++i1) {
    for (int i3 = 0; i3 < 120; ++i3) {
      if (tool_only.reason(i1, i3) == Reason::Obstacle) {
        ASSERT_EQ(links.reason(i1, i3), Reason::Obstacle);
      }
      if (links.reason(i1, i3) == Reason::Obstacle &&
          tool_only.reason(i1, i3) != Reason::Obstacle) {
        ++extra;
        // Some link capsule really comes within its half width of an obstacle.
        const auto pose = *five_bar.pose(links.centre(i1, i3));
        const auto capsules = fivebar::kinematics::link_capsules(pose, 0.040);
        double nearest = 1e9;
        for (const auto& capsule : capsules) {
          for (const auto& obstacle : options.obstacles.obstacles) {
            for (int s = 0; s <= 200; ++s) {
              const Vec2 p = capsule.start + (capsule.end - capsule.start) * (s / 200.0);
              nearest = std::min(nearest, point_obstacle(p, obstacle) - capsule.radius);
            }
          }
        }
        ASSERT_LE(nearest, 1e-3);
      }
    }
  }
  EXPECT_GT(extra, 0u);
}

}  // namespace
