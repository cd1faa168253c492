#include "fivebar/workspace/singularity_loci.hpp"

#include <array>
#include <cmath>
#include <functional>
#include <limits>
#include <numbers>
#include <stdexcept>
#include <unordered_map>

namespace fivebar::workspace {
namespace {

using kinematics::Joints;
using Field = std::function<double(const Joints&)>;  ///< NaN where undefined

constexpr double kNaN = std::numeric_limits<double>::quiet_NaN();

/// Zero of f on the segment a-b (f(a), f(b) of opposite signs), by bisection.
Joints refine(const Field& f, Joints a, Joints b, double fa) {
  for (int i = 0; i < 40; ++i) {
    const Joints middle = (a + b) / 2.0;
    const double fm = f(middle);
    if (std::isnan(fm)) break;
    if ((fm < 0.0) == (fa < 0.0)) {
      a = middle;
      fa = fm;
    } else {
      b = middle;
    }
  }
  return (a + b) / 2.0;
}

/// Zero-level curves of a field sampled on an (m + 1)^2 grid over [-pi, pi]^2, stitched through
/// the grid edges they cross. Cells with an undefined corner are skipped.
std::vector<Polyline> contour(const Field& f, int m) {
  const double step = 2.0 * std::numbers::pi / m;
  const auto at = [&](int i, int j) {
    return Joints(-std::numbers::pi + i * step, -std::numbers::pi + j * step);
  };
  std::vector<double> values(std::size_t(m + 1) * (m + 1));
  for (int i = 0; i <= m; ++i) {
    for (int j = 0; j <= m; ++j) values[std::size_t(i) * (m + 1) + j] = f(at(i, j));
  }
  const auto value = [&](int i, int j) { return values[std::size_t(i) * (m + 1) + j]; };
  // Edge ids: 2 * node + 0 along q1 (node to i + 1), + 1 along q3 (node to j + 1).
  const auto edge_id = [&](int i, int j, int dir) {
    return 2 * (std::int64_t(i) * (m + 1) + j) + dir;
  };
  std::unordered_map<std::int64_t, Vec2> points;
  std::unordered_map<std::int64_t, std::array<std::int64_t, 2>> links;
  const auto crossing = [&](int i, int j, int dir) -> std::int64_t {
    const int i2 = dir == 0 ? i + 1 : i;
    const int j2 = dir == 0 ? j : j + 1;
    const double a = value(i, j);
    const double b = value(i2, j2);
    if ((a < 0.0) == (b < 0.0)) return -1;
    const std::int64_t id = edge_id(i, j, dir);
    if (!points.contains(id)) points[id] = refine(f, at(i, j), at(i2, j2), a);
    return id;
  };
  const auto link = [&](std::int64_t a, std::int64_t b) {
    for (const auto& [from, to] : {std::pair{a, b}, std::pair{b, a}}) {
      auto [it, inserted] = links.try_emplace(from, std::array<std::int64_t, 2>{-1, -1});
      it->second[it->second[0] < 0 ? 0 : 1] = to;
    }
  };
  for (int i = 0; i < m; ++i) {
    for (int j = 0; j < m; ++j) {
      const double corners[4] = {value(i, j), value(i + 1, j), value(i + 1, j + 1),
                                 value(i, j + 1)};
      if (std::isnan(corners[0]) || std::isnan(corners[1]) || std::isnan(corners[2]) ||
          std::isnan(corners[3])) {
        continue;
      }
      // Sides in order around the cell: bottom, right, top, left.
      const std::array<std::int64_t, 4> sides{crossing(i, j, 0), crossing(i + 1, j, 1),
                                              crossing(i, j + 1, 0), crossing(i, j, 1)};
      std::vector<std::int64_t> hit;
      for (const auto id : sides) {
        if (id >= 0) hit.push_back(id);
      }
      if (hit.size() == 2) {
        link(hit[0], hit[1]);
      } else if (hit.size() == 4) {  // saddle: pair by the sign at the centre
        const double centre = f((at(i, j) + at(i + 1, j + 1)) / 2.0);
        if ((centre < 0.0) == (corners[0] < 0.0)) {
          link(sides[0], sides[1]);
          link(sides[2], sides[3]);
        } else {
          link(sides[0], sides[3]);
          link(sides[1], sides[2]);
        }
      }
    }
  }
  std::vector<Polyline> lines;
  std::unordered_map<std::int64_t, bool> used;
  const auto walk = [&](std::int64_t start) {
    Polyline line;
    std::int64_t previous = -1;
    std::int64_t current = start;
    while (current >= 0 && !used[current]) {
      used[current] = true;
      line.push_back(points[current]);
      const auto& next = links[current];
      const std::int64_t step_to = next[0] != previous ? next[0] : next[1];
      previous = current;
      current = step_to;
    }
    if (current >= 0 && current == start) line.push_back(points[start]);  // closed loop
    if (line.size() > 1) lines.push_back(std::move(line));
  };
  for (const auto& [id, next] : links) {  // open chains from their ends first
    if ((next[0] < 0 || next[1] < 0) && !used[id]) walk(id);
  }
  for (const auto& [id, next] : links) {
    if (!used[id]) walk(id);
  }
  return lines;
}

/// Tool positions of each joint-space line, split where the chain does not assemble.
std::vector<Polyline> to_cartesian(const kinematics::FiveBar& five_bar,
                                   const std::vector<Polyline>& joint_lines) {
  std::vector<Polyline> result;
  for (const Polyline& line : joint_lines) {
    Polyline current;
    for (const Vec2& q : line) {
      if (const auto c = five_bar.direct(q)) {
        current.push_back(*c);
      } else if (!current.empty()) {
        result.push_back(std::move(current));
        current.clear();
      }
    }
    if (!current.empty()) result.push_back(std::move(current));
  }
  return result;
}

}  // namespace

SingularityLoci singularity_loci(const kinematics::FiveBar& five_bar, double resolution) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  if (!std::isfinite(resolution) || resolution < 0.01 * kDeg || resolution > 10.0 * kDeg) {
    throw std::invalid_argument("singularity loci resolution must lie in [0.01, 10] deg");
  }
  const int m = static_cast<int>(std::lround(2.0 * std::numbers::pi / resolution));
  const auto& g = five_bar.robot().geometry;
  SingularityLoci loci;
  for (int arm = 0; arm < 2; ++arm) {
    const Field type1 = [&five_bar, arm](const Joints& q) {
      return five_bar.type1_measure(q, arm).value_or(kNaN);
    };
    for (auto& line : contour(type1, m)) loci.type1.joint.push_back(std::move(line));
  }
  // Type 2 bounds the assembled region: |A1 A2| = l2 + l4 (aligned) or |l2 - l4| (folded).
  const auto elbow_gap = [&five_bar](const Joints& q) {
    return (five_bar.elbow(1, q[1]) - five_bar.elbow(0, q[0])).norm();
  };
  const double outer = g.distal_2 + g.distal_4;
  const double inner = std::abs(g.distal_2 - g.distal_4);
  loci.type2.joint = contour([&](const Joints& q) { return outer - elbow_gap(q); }, m);
  if (inner > 0.0) {
    for (auto& line : contour([&](const Joints& q) { return elbow_gap(q) - inner; }, m)) {
      loci.type2.joint.push_back(std::move(line));
    }
  } else {  // equal distal links: A1 = A2 only at isolated configurations
    const Vec2 o1 = five_bar.base(0);
    const Vec2 o2 = five_bar.base(1);
    const double d = (o2 - o1).norm();
    const double a = (g.proximal_1 * g.proximal_1 - g.proximal_3 * g.proximal_3 + d * d) / (2 * d);
    const double h_sq = g.proximal_1 * g.proximal_1 - a * a;
    if (h_sq >= 0.0) {
      for (const double side : {1.0, -1.0}) {
        const Vec2 p = o1 + Vec2(a, side * std::sqrt(h_sq));
        loci.type2.joint.push_back({Vec2(std::atan2(p.y() - o1.y(), p.x() - o1.x()),
                                         std::atan2(p.y() - o2.y(), p.x() - o2.x()))});
      }
    }
  }
  loci.type1.cartesian = to_cartesian(five_bar, loci.type1.joint);
  loci.type2.cartesian = to_cartesian(five_bar, loci.type2.joint);
  return loci;
}

}  // namespace fivebar::workspace
