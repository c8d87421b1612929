#pragma once
// A function y(x), x > 0, sampled on a grid uniform in ln x.
//
// Interpolation is linear in (ln x, ln y) ("log-log"): piecewise power laws,
// monotone between monotone samples, exact on any power-law stretch (Hertz
// h^{3/2}, Storåkers h^1) and O(1) to locate on the uniform grid. Columns that
// contain zeros (or exponents) are interpolated linearly in (ln x, y) instead.
// Outside the grid, log-log columns continue the end segments' power laws;
// linear columns are held constant.
#include <cmath>
#include <vector>

namespace greenbody::dem {

class LogGrid {
 public:
  LogGrid() = default;
  // Grid nodes x_i = x_0 * 10^(i / points_per_decade), ascending, uniform in ln x.
  explicit LogGrid(const std::vector<double>& nodes);

  struct Position {
    int segment;   // index of the left node, clamped to [0, size-2]
    double t;      // position in the segment in ln x (may lie outside [0,1] when extrapolating)
    double ln_x;
  };
  // x > 0 (callers evaluate at positive approaches only); x = 0 is clamped to
  // the first segment rather than cast from -inf.
  Position locate(double x) const {
    const double ln_x = x > 0 ? std::log(x) : ln_x0_ - 1.0 / inv_step_;
    const double s = (ln_x - ln_x0_) * inv_step_;
    int i = static_cast<int>(std::floor(s));
    i = i < 0 ? 0 : (i > last_segment_ ? last_segment_ : i);
    return {i, s - i, ln_x};
  }
  int size() const { return last_segment_ + 2; }
  double step() const { return 1.0 / inv_step_; }  // in ln x

 private:
  double ln_x0_ = 0, inv_step_ = 1;
  int last_segment_ = 0;
};

class GridColumn {
 public:
  GridColumn() = default;
  // log_log: interpolate ln y (all samples must be > 0); otherwise y itself.
  GridColumn(const std::vector<double>& values, bool log_log);
  static GridColumn automatic(const std::vector<double>& values);  // log-log when all > 0

  double operator()(const LogGrid::Position& p) const {
    if (log_log_) return std::exp(v_[p.segment] + p.t * (v_[p.segment + 1] - v_[p.segment]));
    const double t = p.t < 0 ? 0 : (p.t > 1 ? 1 : p.t);
    return v_[p.segment] + t * (v_[p.segment + 1] - v_[p.segment]);
  }
  // d ln y / d ln x on the segment (log-log columns): the local power-law exponent.
  double log_slope(const LogGrid::Position& p, double grid_step) const {
    return (v_[p.segment + 1] - v_[p.segment]) / grid_step;
  }
  bool log_log() const { return log_log_; }

 private:
  std::vector<double> v_;
  bool log_log_ = true;
};

}  // namespace greenbody::dem
