#include "fivebar/collocation/collocation.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>
#include <nlopt.hpp>
#include <variant>

namespace fivebar::collocation {
namespace {

using kinematics::Vec2;
using Vector = Eigen::VectorXd;

/// Largest normalized excess over a limit, and largest goal residual (position [rad], velocity
/// over its limit), of a converged solution.
constexpr double kExcess = 1e-6;
constexpr double kInfinity = std::numeric_limits<double>::infinity();
constexpr double kResidual = 1e-4;

/// Signed distance from p to a convex polygon (negative inside) [m].
double polygon_distance(const std::vector<Vec2>& vertices, const Vec2& p) {
  double inside = -1e9, outside = 1e9;
  const std::size_t n = vertices.size();
  double area = 0.0;
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = vertices[i];
    const Vec2& b = vertices[(i + 1) % n];
    area += a.x() * b.y() - a.y() * b.x();
  }
  for (std::size_t i = 0; i < n; ++i) {
    const Vec2& a = vertices[i];
    const Vec2& b = vertices[(i + 1) % n];
    const Vec2 edge = b - a;
    Vec2 normal(edge.y(), -edge.x());  // outward for a counter-clockwise polygon
    if (area < 0.0) normal = -normal;
    inside = std::max(inside, normal.normalized().dot(p - a));
    const double u = std::clamp((p - a).dot(edge) / edge.squaredNorm(), 0.0, 1.0);
    outside = std::min(outside, (p - (a + u * edge)).norm());
  }
  return inside > 0.0 ? outside : inside;
}

/// Signed distance from p to an obstacle [m].
double obstacle_distance(const workspace::Obstacle& obstacle, const Vec2& p) {
  if (const auto* circle = std::get_if<workspace::Circle>(&obstacle.shape)) {
    return (p - circle->centre).norm() - circle->radius;
  }
  if (const auto* box = std::get_if<workspace::Box>(&obstacle.shape))
    return polygon_distance(box->corners(), p);
  return polygon_distance(std::get<workspace::ConvexPolygon>(obstacle.shape).vertices, p);
}

/// The problem with its variables z = (T / T0, w_0 / scale, ..., w_{N-1} / scale).
class Shooting {
 public:
  Shooting(const Problem& problem, int intervals, double t0)
      : p_(problem),
        d_(problem.path ? 1 : 2),
        n_(intervals),
        t0_(t0),
        scale_(problem.limits.max_acceleration_dynamic),
        friction_(problem.model->friction().any()) {
    y0_ = problem.path ? Vector::Zero(1) : Vector(problem.start);
    y1_ = problem.path ? Vector::Constant(1, problem.path->length()) : Vector(problem.goal);
  }

  int variables() const { return 1 + n_ * d_; }
  int equalities() const { return 2 * d_; }
  /// Rows at a node that depend on the state only; at an interval end, on the state and w.
  int node_rows() const {
    return 4 + (p_.path ? 1 : 3 + static_cast<int>(p_.obstacles.obstacles.size()));
  }
  int end_rows() const { return 4 + (friction_ ? 4 : 0) + (p_.path ? 4 : 0); }
  int inequalities() const { return (n_ + 1) * node_rows() + 2 * n_ * end_rows(); }

  /// States at the nodes for variables z.
  void integrate(const double* z, std::vector<Vector>& y, std::vector<Vector>& yd) const {
    const double h = z[0] * t0_ / n_;
    y.assign(n_ + 1, y0_);
    yd.assign(n_ + 1, Vector::Zero(d_));
    for (int k = 0; k < n_; ++k) {
      const Vector w = control(z, k);
      y[k + 1] = y[k] + h * yd[k] + 0.5 * h * h * w;
      yd[k + 1] = yd[k] + h * w;
    }
  }

  Vector control(const double* z, int k) const {
    return Eigen::Map<const Vector>(z + 1 + k * d_, d_) * scale_;
  }

  /// Joint position, velocity and acceleration of a (y, yd, w) state.
  void joints(const Vector& y, const Vector& yd, const Vector& w, Joints& q, Joints& qd,
              Joints& qdd) const {
    if (!p_.path) {
      q = y;
      qd = yd;
      qdd = w;
      return;
    }
    const trajectory::PathPoint point = p_.path->at(y[0]);
    q = point.q;
    qd = point.dq * yd[0];
    qdd = point.dq * w[0] + point.ddq * (yd[0] * yd[0]);
  }

  /// Rows that depend on the state only (velocity, and on a free path the interference).
  void node(const Vector& y, const Vector& yd, double* out) const {
    Joints q, qd, qdd;
    joints(y, yd, Vector::Zero(d_), q, qd, qdd);
    for (int j = 0; j < 2; ++j) {
      out[2 * j] = qd[j] / p_.limits.max_velocity - 1.0;
      out[2 * j + 1] = -qd[j] / p_.limits.max_velocity - 1.0;
    }
    if (p_.path) {
      out[4] = -yd[0];  // s never runs backwards
      return;
    }
    const auto& five_bar = p_.model->kinematics();
    const auto& limits = five_bar.robot().interference;
    const auto pose = five_bar.pose(q);
    if (!pose) {
      std::fill(out + 4, out + node_rows(), 10.0);
      return;
    }
    const double alpha = *five_bar.distal_angle(q);
    out[4] = (limits.distal_angle_min - alpha) / 0.1;
    out[5] = (alpha - limits.distal_angle_max) / 0.1;
    out[6] = (limits.min_proximal_gap - five_bar.proximal_gap(q)) / 0.01;
    for (std::size_t i = 0; i < p_.obstacles.obstacles.size(); ++i) {
      out[7 + i] =
          (p_.obstacles.tool_radius - obstacle_distance(p_.obstacles.obstacles[i], pose->tool)) /
          0.01;
    }
  }

  /// Rows at an interval end: torque, with the motors' friction too when the robot has some
  /// (the drives overcome it, and it never brakes for them: trajectory::drive_torque), and on a
  /// fixed path the joint accelerations.
  void end(const Vector& y, const Vector& yd, const Vector& w, double* out) const {
    Joints q, qd, qdd;
    joints(y, yd, w, q, qd, qdd);
    const auto tau = p_.model->inverse(q, qd, qdd);
    const auto bound = [&](double value, double limit, double* rows) {
      rows[0] = value / limit - 1.0;
      rows[1] = -value / limit - 1.0;
    };
    const Joints friction = friction_ ? p_.model->friction().torque(qd) : Joints::Zero();
    for (int j = 0; j < 2; ++j) {
      const double torque = tau.ok() ? tau.value[j] : 10.0 * p_.limits.max_torque;
      bound(torque, p_.limits.max_torque, out + 2 * j);
      double* rest = out + 4;
      if (friction_) {
        bound(torque + friction[j], p_.limits.max_torque, rest + 2 * j);
        rest += 4;
      }
      if (p_.path) bound(qdd[j], p_.limits.max_acceleration_dynamic, rest + 2 * j);
    }
  }

  /// All inequality rows, with their gradient (m x n, row-major) when asked.
  void inequalities(const double* z, double* out, double* gradient) const {
    std::vector<Vector> y, yd;
    integrate(z, y, yd);
    const int n = variables();
    if (gradient) std::fill(gradient, gradient + static_cast<std::size_t>(inequalities()) * n, 0.0);
    int row = 0;
    const Vector none = Vector::Zero(d_);
    for (int k = 0; k <= n_; ++k) {
      node(y[k], yd[k], out + row);
      if (gradient) {
        chain(
            z, k, -1, node_rows(), y[k], yd[k], none,
            [&](const Vector& a, const Vector& b, const Vector&, double* o) { node(a, b, o); },
            gradient + static_cast<std::size_t>(row) * n);
      }
      row += node_rows();
    }
    for (int k = 0; k < n_; ++k) {
      const Vector w = control(z, k);
      for (const int at : {k, k + 1}) {
        end(y[at], yd[at], w, out + row);
        if (gradient) {
          chain(
              z, at, k, end_rows(), y[at], yd[at], w,
              [&](const Vector& a, const Vector& b, const Vector& c, double* o) {
                end(a, b, c, o);
              },
              gradient + static_cast<std::size_t>(row) * n);
        }
        row += end_rows();
      }
    }
  }

  /// y_N - goal and yd_N, with their gradient.
  void equalities(const double* z, double* out, double* gradient) const {
    const double h = z[0] * t0_ / n_;
    std::vector<Vector> y, yd;
    integrate(z, y, yd);
    const int n = variables();
    for (int i = 0; i < d_; ++i) {
      out[i] = y[n_][i] - y1_[i];
      out[d_ + i] = yd[n_][i] / p_.limits.max_velocity;
    }
    if (!gradient) return;
    std::fill(gradient, gradient + static_cast<std::size_t>(2 * d_) * n, 0.0);
    for (int i = 0; i < d_; ++i) {
      double* g_y = gradient + static_cast<std::size_t>(i) * n;
      double* g_yd = gradient + static_cast<std::size_t>(d_ + i) * n;
      g_y[0] = 2.0 * (y[n_][i] - y0_[i]) / z[0];
      g_yd[0] = yd[n_][i] / z[0] / p_.limits.max_velocity;
      for (int m = 0; m < n_; ++m) {
        g_y[1 + m * d_ + i] = h * h * (n_ - m - 0.5) * scale_;
        g_yd[1 + m * d_ + i] = h * scale_ / p_.limits.max_velocity;
      }
    }
  }

 private:
  /// Gradient of `rows` rows f(y_k, yd_k, w_direct) over z: local central differences, then the
  /// chain rule through the integration (y_k and yd_k depend on T and on w_0..w_{k-1}).
  template <typename F>
  void chain(const double* z, int k, int direct, int rows, const Vector& y, const Vector& yd,
             const Vector& w, const F& f, double* gradient) const {
    const int n = variables();
    const double h = z[0] * t0_ / n_;
    std::vector<double> plus(rows), minus(rows);
    Eigen::MatrixXd local(rows, 3 * d_);  // columns: y, yd, w
    for (int c = 0; c < 3 * d_; ++c) {
      Vector a = y, b = yd, u = w;
      Vector& v = c < d_ ? a : (c < 2 * d_ ? b : u);
      const int i = c % d_;
      const double step =
          c < d_ ? 1e-6 : (c < 2 * d_ ? 1e-5 * (1.0 + std::abs(v[i])) : 1e-3 * scale_);
      v[i] += step;
      f(a, b, u, plus.data());
      v[i] -= 2.0 * step;
      f(a, b, u, minus.data());
      for (int r = 0; r < rows; ++r) local(r, c) = (plus[r] - minus[r]) / (2.0 * step);
    }
    for (int r = 0; r < rows; ++r) {
      double* g = gradient + static_cast<std::size_t>(r) * n;
      for (int i = 0; i < d_; ++i) {
        const double g_y = local(r, i), g_yd = local(r, d_ + i);
        g[0] += (g_y * 2.0 * (y[i] - y0_[i]) + g_yd * yd[i]) / z[0];
        for (int m = 0; m < k; ++m) {
          g[1 + m * d_ + i] += (g_y * h * h * (k - m - 0.5) + g_yd * h) * scale_;
        }
        if (direct >= 0) g[1 + direct * d_ + i] += local(r, 2 * d_ + i) * scale_;
      }
    }
  }

  const Problem& p_;
  int d_;
  int n_;
  double t0_;
  double scale_;
  bool friction_;  ///< the robot's motors have friction: its torque rows too
  Vector y0_, y1_;
};

/// Largest drive torque / limit over the piecewise-constant-acceleration motion, 20 samples an
/// interval.
double torque_between(const Shooting& shooting, const Problem& problem,
                      const std::vector<double>& z, int intervals, double t0) {
  std::vector<Vector> y, yd;
  shooting.integrate(z.data(), y, yd);
  const double h = z[0] * t0 / intervals;
  double peak = 0.0;
  for (int k = 0; k < intervals; ++k) {
    const Vector w = shooting.control(z.data(), k);
    for (int i = 0; i <= 20; ++i) {
      const double t = h * i / 20.0;
      Joints q, qd, qdd;
      shooting.joints(y[k] + t * yd[k] + 0.5 * t * t * w, yd[k] + t * w, w, q, qd, qdd);
      const auto tau = problem.model->inverse(q, qd, qdd);
      if (tau.ok()) {
        const Joints drive = trajectory::drive_torque(tau.value, qd, problem.model->friction());
        peak = std::max(peak, drive.maxCoeff() / problem.limits.max_torque);
      }
    }
  }
  return peak;
}

}  // namespace

std::vector<Eigen::VectorXd> velocity_guess(const trajectory::Trajectory& trajectory,
                                            int intervals) {
  std::vector<Eigen::VectorXd> velocities;
  std::size_t hint = 0;
  for (int k = 0; k <= intervals; ++k) {
    velocities.emplace_back(
        trajectory::interpolate(trajectory, trajectory.duration() * k / intervals, hint).velocity);
  }
  return velocities;
}

Result solve(const Problem& problem, int intervals, double guess_duration,
             const std::vector<Eigen::VectorXd>& guess_velocities) {
  Result result;
  if (!problem.obstacles.obstacles.empty() && problem.obstacles.links_must_clear) {
    result.message = "links_must_clear is not modelled";
    return result;
  }
  const Shooting shooting(problem, intervals, guess_duration);
  const int n = shooting.variables();
  const double h = guess_duration / intervals;
  const double scale = problem.limits.max_acceleration_dynamic;
  std::vector<double> z(n, 0.0), lower(n), upper(n);
  z[0] = 1.0;
  lower[0] = 0.3;
  upper[0] = 3.0;
  const int d = problem.path ? 1 : 2;
  for (int k = 0; k < intervals; ++k) {
    for (int i = 0; i < d; ++i) {
      z[1 + k * d + i] = (guess_velocities[k + 1][i] - guess_velocities[k][i]) / h / scale;
      lower[1 + k * d + i] = problem.path ? -4.0 : -1.0;  // free: |q_ddot| <= the limit
      upper[1 + k * d + i] = problem.path ? 4.0 : 1.0;
      z[1 + k * d + i] = std::clamp(z[1 + k * d + i], lower[1 + k * d + i], upper[1 + k * d + i]);
    }
  }
  nlopt::opt optimizer(nlopt::LD_SLSQP, static_cast<unsigned>(n));
  optimizer.set_lower_bounds(lower);
  optimizer.set_upper_bounds(upper);
  optimizer.set_min_objective(
      [](unsigned size, const double* x, double* gradient, void*) {
        if (gradient) {
          std::fill(gradient, gradient + size, 0.0);
          gradient[0] = 1.0;
        }
        return x[0];
      },
      nullptr);
  optimizer.add_inequality_mconstraint(
      [](unsigned, double* out, unsigned, const double* x, double* gradient, void* data) {
        static_cast<const Shooting*>(data)->inequalities(x, out, gradient);
      },
      const_cast<Shooting*>(&shooting), std::vector<double>(shooting.inequalities(), 1e-9));
  optimizer.add_equality_mconstraint(
      [](unsigned, double* out, unsigned, const double* x, double* gradient, void* data) {
        static_cast<const Shooting*>(data)->equalities(x, out, gradient);
      },
      const_cast<Shooting*>(&shooting), std::vector<double>(shooting.equalities(), 1e-10));
  optimizer.set_xtol_rel(1e-10);
  // No ftol: a step that only moves the accelerations leaves T, the objective, unchanged.
  optimizer.set_maxeval(3000);
  double value = 0.0;
  nlopt::result code = nlopt::FAILURE;
  std::vector<double> inequality(shooting.inequalities()), equality(shooting.equalities());
  // SLSQP may stop on its tolerances a little outside the limits. Time scaling restores them
  // exactly (T k with w / k^2 keeps the positions; velocities scale by 1/k, accelerations and
  // torques by 1/k^2: no gravity), and SLSQP goes on from the feasible point.
  double excess = 0.0, residual = 0.0;
  const auto measure = [&] {
    shooting.inequalities(z.data(), inequality.data(), nullptr);
    shooting.equalities(z.data(), equality.data(), nullptr);
    excess = 0.0;
    residual = 0.0;
    for (const double g : inequality) excess = std::max(excess, g);
    for (const double e : equality) residual = std::max(residual, std::abs(e));
  };
  const auto slow_down = [&] {
    const double k = (1.0 + excess) * (1.0 + 1e-9);
    z[0] *= k;
    for (int i = 1; i < n; ++i) z[i] /= k * k;
  };
  // SLSQP also stops early on its tolerances, its quasi-Newton model spent: it restarts from
  // where it stopped while a round still gains time.
  double previous = kInfinity;
  for (int round = 0; round < 30; ++round) {
    try {
      code = optimizer.optimize(z, value);
    } catch (const std::exception& error) {
      result.message = error.what();
      code = nlopt::FAILURE;
    }
    result.evaluations += optimizer.get_numevals();
    measure();
    if (code <= 0) break;
    if (excess > kExcess) slow_down();
    if (excess <= kExcess && residual <= kResidual && z[0] > previous * (1.0 - 1e-7)) break;
    previous = std::min(previous, z[0]);
  }
  if (code > 0 && excess > kExcess) {
    slow_down();
    measure();
  }
  result.violation = excess;
  result.residual = residual;
  result.duration = z[0] * guess_duration;
  result.torque_between = torque_between(shooting, problem, z, intervals, guess_duration);
  result.converged = code > 0 && excess <= kExcess && residual <= kResidual;
  std::vector<Vector> y;
  shooting.integrate(z.data(), y, result.velocities);
  if (result.message.empty()) {
    char text[128];
    std::snprintf(text, sizeof text, "%s: NLopt code %d, excess %.2g, goal residual %.2g",
                  result.converged ? "converged" : "not converged", static_cast<int>(code), excess,
                  residual);
    result.message = text;
  }
  return result;
}

}  // namespace fivebar::collocation
