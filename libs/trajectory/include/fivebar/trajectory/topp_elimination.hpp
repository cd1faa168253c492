#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

namespace fivebar::trajectory {

/// One linear constraint alpha u + beta x <= gamma of a TOPP interval on (u, x) = (sdd, sd^2).
struct ToppRow {
  double alpha;
  double beta;
  double gamma;
};

/// The constraints of one grid point on an interval's unknowns, sorted by what they do to u:
/// bound it above (alpha > 0), below (alpha < 0), or bound x alone (alpha = 0).
struct StationRows {
  std::array<ToppRow, 8> upper;  ///< the first `uppers` are set
  std::array<ToppRow, 8> lower;  ///< the first `lowers` are set
  std::size_t uppers = 0;
  std::size_t lowers = 0;
  double x_min = 0.0;  ///< from the rows free of u
  double x_max = std::numeric_limits<double>::infinity();
  double least_gamma = std::numeric_limits<double>::infinity();  ///< of the rows bounding u

  /// No rows.
  void clear() {
    uppers = lowers = 0;
    x_min = 0.0;
    x_max = least_gamma = std::numeric_limits<double>::infinity();
  }
  void add(double alpha, double beta, double gamma) {
    if (!std::isfinite(gamma)) return;
    if (alpha > 0.0) {
      upper[uppers++] = {alpha, beta, gamma};
      least_gamma = std::min(least_gamma, gamma);
    } else if (alpha < 0.0) {
      lower[lowers++] = {alpha, beta, gamma};
      least_gamma = std::min(least_gamma, gamma);
    } else if (beta > 0.0) {
      x_max = std::min(x_max, gamma / beta);
    } else if (beta < 0.0) {
      x_min = std::max(x_min, gamma / beta);
    } else if (gamma < 0.0) {
      x_max = -std::numeric_limits<double>::infinity();
    }
  }
};

/// [lo, hi] of the x for which some u meets the rows of both grid points of an interval and puts
/// x + 2 delta u in [next_lo, next_hi]; lo and hi come in as the bounds on x known before.
/// Fourier-Motzkin elimination of u, every pair of a row bounding u above and one bounding it
/// below, exact for two variables and free of any division by a small alpha (a zero-inertia
/// point is no special case).
void eliminate(const StationRows& start, const StationRows& end, double two_delta, double next_lo,
               double next_hi, double& lo, double& hi);

/// What bound hi at an interval: the pair of the upper and the lower row by their places in
/// (start's, end's, next_upper) and (start's, end's, next_lower), or the bounds free of u.
struct ToppBinding {
  enum class Kind { Unknown, Bounds, Pair };
  Kind kind = Kind::Unknown;
  std::size_t upper = 0;
  std::size_t lower = 0;
};

/// eliminate() bit for bit, warm-started: when `binding` (that of the interval before) still
/// gives a hi that every other pair of rows clears by a margin far above rounding, and no row
/// can raise lo, that hi is taken in O(rows) and true returned; otherwise eliminate() runs and
/// `binding` becomes this interval's.
bool eliminate_warm(const StationRows& start, const StationRows& end, double two_delta,
                    double next_lo, double next_hi, double& lo, double& hi, ToppBinding& binding);

}  // namespace fivebar::trajectory
