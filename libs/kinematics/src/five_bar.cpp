#include "fivebar/kinematics/five_bar.hpp"

#include <cmath>
#include <numbers>

#include "fivebar/kinematics/link_geometry.hpp"

namespace fivebar::kinematics {
namespace {

/// z component of the 2D cross product.
double cross(const Vec2& a, const Vec2& b) {
  return a.x() * b.y() - a.y() * b.x();
}

/// a rotated by +90 degrees.
Vec2 perpendicular(const Vec2& a) {
  return {-a.y(), a.x()};
}

/// Relative tolerance on a square root's argument: tangent circles still meet.
constexpr double kContactTolerance = 1e-12;

}  // namespace

std::string_view to_string(CellState state) {
  switch (state) {
    case CellState::Free:
      return "free";
    case CellState::Restricted:
      return "restricted";
    case CellState::Blocked:
      return "blocked";
  }
  return "unknown";
}

std::string_view to_string(Reason reason) {
  switch (reason) {
    case Reason::None:
      return "";
    case Reason::Disassembled:
      return "disassembled";
    case Reason::DistalAngle:
      return "distal angle";
    case Reason::RestrictedBand:
      return "restricted band";
    case Reason::ProximalContact:
      return "proximal contact";
    case Reason::Obstacle:
      return "obstacle";
    case Reason::ModeNotAllowed:
      return "mode not allowed";
  }
  return "unknown";
}

double wrap_angle(double angle) {
  double wrapped = std::remainder(angle, 2.0 * std::numbers::pi);
  if (wrapped <= -std::numbers::pi) wrapped += 2.0 * std::numbers::pi;
  return wrapped;
}

FiveBar::FiveBar(model::RobotModel robot) : robot_(std::move(robot)) {
  robot_.validate();
}

Vec2 FiveBar::base(int arm) const {
  const double half = robot_.geometry.base_distance / 2.0;
  return {arm == 0 ? -half : half, 0.0};
}

Vec2 FiveBar::elbow(int arm, double q) const {
  return base(arm) + robot_.proximal(arm) * Vec2(std::cos(q), std::sin(q));
}

std::optional<Pose> FiveBar::pose(const Joints& q, Assembly assembly) const {
  return pose_at_elbows(elbow(0, q[0]), elbow(1, q[1]), assembly);
}

std::optional<Pose> FiveBar::pose_at_elbows(const Vec2& elbow_1, const Vec2& elbow_2,
                                            Assembly assembly) const {
  Pose pose{base(0), base(1), elbow_1, elbow_2, Vec2::Zero()};
  // C is where the circle about A1 (radius l2) meets the circle about A2 (radius l4).
  const Vec2 elbow_to_elbow = pose.elbow_2 - pose.elbow_1;
  const double s = elbow_to_elbow.norm();
  const double l2 = robot_.geometry.distal_2;
  const double l4 = robot_.geometry.distal_4;
  // Written so that a non-finite elbow (joints that are not numbers) never assembles.
  if (!(s > 0.0 && s <= l2 + l4 && s >= std::abs(l2 - l4))) return std::nullopt;
  const Vec2 v = elbow_to_elbow / s;
  const double along = (l2 * l2 - l4 * l4 + s * s) / (2.0 * s);
  const double height_sq = l2 * l2 - along * along;
  if (height_sq < -kContactTolerance * l2 * l2) return std::nullopt;
  const double height = std::sqrt(std::max(height_sq, 0.0));
  const double side = assembly == Assembly::Positive ? 1.0 : -1.0;
  pose.tool = pose.elbow_1 + along * v + side * height * perpendicular(v);
  return pose;
}

std::optional<Vec2> FiveBar::direct(const Joints& q, Assembly assembly) const {
  const auto p = pose(q, assembly);
  if (!p) return std::nullopt;
  return p->tool;
}

std::optional<double> FiveBar::inverse_arm(int arm, const Vec2& c, ArmSign sign) const {
  const Vec2 to_tool = c - base(arm);
  const double r = to_tool.norm();
  const double lp = robot_.proximal(arm);
  const double ld = robot_.distal(arm);
  if (!std::isfinite(r) || r <= 0.0 || r > lp + ld || r < std::abs(lp - ld)) return std::nullopt;
  const Vec2 u = to_tool / r;
  const double f = (lp * lp - ld * ld + r * r) / (2.0 * r);
  const double h_sq = lp * lp - f * f;
  if (h_sq < -kContactTolerance * lp * lp) return std::nullopt;
  const double h = std::sqrt(std::max(h_sq, 0.0));
  const double w = sign == ArmSign::Plus ? 1.0 : -1.0;
  const Vec2 proximal = f * u - w * h * perpendicular(u);
  return std::atan2(proximal.y(), proximal.x());
}

std::optional<Joints> FiveBar::inverse(const Vec2& c, WorkingMode mode) const {
  const auto q1 = inverse_arm(0, c, model::arm_sign(mode, 0));
  const auto q3 = inverse_arm(1, c, model::arm_sign(mode, 1));
  if (!q1 || !q3) return std::nullopt;
  return Joints(*q1, *q3);
}

std::vector<IkSolution> FiveBar::inverse_all(const Vec2& c) const {
  std::vector<IkSolution> solutions;
  for (const WorkingMode mode : model::kAllWorkingModes) {
    const auto q = inverse(c, mode);
    if (!q) continue;
    const auto reached = direct(*q, Assembly::Positive);
    const double tolerance = 1e-9 * (1.0 + robot_.arm_reach(0));
    solutions.push_back({mode, *q, reached && (*reached - c).norm() <= tolerance});
  }
  return solutions;
}

std::optional<WorkingMode> FiveBar::working_mode(const Joints& q) const {
  const auto p = pose(q);
  if (!p) return std::nullopt;
  return working_mode(*p);
}

WorkingMode FiveBar::working_mode(const Pose& p) const {
  const auto sign_of = [](double value) { return value >= 0.0 ? ArmSign::Plus : ArmSign::Minus; };
  return model::make_working_mode(sign_of(cross(p.elbow_1 - p.base_1, p.tool - p.elbow_1)),
                                  sign_of(cross(p.elbow_2 - p.base_2, p.tool - p.elbow_2)));
}

std::optional<PassiveJoints> FiveBar::passive(const Joints& q) const {
  const auto p = pose(q);
  if (!p) return std::nullopt;
  const Vec2 distal_1 = p->tool - p->elbow_1;
  const Vec2 distal_2 = p->tool - p->elbow_2;
  return PassiveJoints{wrap_angle(std::atan2(distal_1.y(), distal_1.x()) - q[0]),
                       wrap_angle(std::atan2(distal_2.y(), distal_2.x()) - q[1])};
}

std::optional<double> FiveBar::distal_angle(const Joints& q) const {
  const auto p = pose(q);
  if (!p) return std::nullopt;
  const Vec2 a = p->tool - p->elbow_1;
  const Vec2 b = p->tool - p->elbow_2;
  return std::atan2(cross(a, b), a.dot(b));
}

double FiveBar::proximal_gap(const Joints& q) const {
  return segment_distance(base(0), elbow(0, q[0]), base(1), elbow(1, q[1]));
}

Interference FiveBar::interference(const Joints& q) const {
  const auto p = pose(q);
  if (p) return interference(*p);
  Interference verdict;  // blocked, disassembled
  verdict.proximal_gap = proximal_gap(q);
  return verdict;
}

Interference FiveBar::interference(const Pose& p) const {
  Interference verdict;
  verdict.proximal_gap = segment_distance(p.base_1, p.elbow_1, p.base_2, p.elbow_2);
  const Vec2 a = p.tool - p.elbow_1;
  const Vec2 b = p.tool - p.elbow_2;
  const double alpha = std::atan2(cross(a, b), a.dot(b));
  verdict.distal_angle = alpha;
  const auto& lim = robot_.interference;
  // Negated tests: a pose that is not a number is blocked, never free.
  if (!(alpha >= lim.restricted_angle_min && alpha <= lim.restricted_angle_max)) {
    verdict.reason = Reason::DistalAngle;
  } else if (!(verdict.proximal_gap >= lim.min_proximal_gap)) {
    verdict.reason = Reason::ProximalContact;
  } else if (alpha < lim.distal_angle_min || alpha > lim.distal_angle_max) {
    verdict.state = CellState::Restricted;
    verdict.reason = Reason::RestrictedBand;
  } else {
    verdict.state = CellState::Free;
    verdict.reason = Reason::None;
  }
  return verdict;
}

std::optional<double> FiveBar::type1_measure(const Joints& q, int arm) const {
  const auto p = pose(q);
  if (!p) return std::nullopt;
  const Vec2& o = arm == 0 ? p->base_1 : p->base_2;
  const Vec2& a = arm == 0 ? p->elbow_1 : p->elbow_2;
  return cross(a - o, p->tool - a) / (robot_.proximal(arm) * robot_.distal(arm));
}

std::optional<double> FiveBar::type2_measure(const Joints& q) const {
  const auto p = pose(q);
  if (!p) return std::nullopt;
  return cross(p->tool - p->elbow_1, p->tool - p->elbow_2) /
         (robot_.geometry.distal_2 * robot_.geometry.distal_4);
}

bool FiveBar::is_type1_singular(const Joints& q, double tolerance) const {
  for (int arm = 0; arm < 2; ++arm) {
    const auto measure = type1_measure(q, arm);
    if (measure && std::abs(*measure) <= tolerance) return true;
  }
  return false;
}

bool FiveBar::is_type2_singular(const Joints& q, double tolerance) const {
  const auto measure = type2_measure(q);
  return measure && std::abs(*measure) <= tolerance;
}

std::optional<Jacobians> FiveBar::jacobians(const Joints& q) const {
  const auto p = pose(q);
  if (!p) return std::nullopt;
  const Vec2 d1 = p->tool - p->elbow_1;
  const Vec2 d2 = p->tool - p->elbow_2;
  Jacobians j;
  j.a << d1.x(), d1.y(), d2.x(), d2.y();
  j.b << cross(p->elbow_1 - p->base_1, d1), 0.0, 0.0, cross(p->elbow_2 - p->base_2, d2);
  return j;
}

std::optional<Eigen::Matrix2d> FiveBar::tool_jacobian(const Joints& q) const {
  const auto j = jacobians(q);
  if (!j) return std::nullopt;
  const double det = j->det_a();
  const double scale = robot_.geometry.distal_2 * robot_.geometry.distal_4;
  if (std::abs(det) <= 1e-12 * scale) return std::nullopt;
  return Eigen::Matrix2d(j->a.inverse() * j->b);
}

}  // namespace fivebar::kinematics
