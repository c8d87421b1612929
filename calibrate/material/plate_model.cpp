#include "calibrate/material/plate_model.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>

namespace greenbody::calibrate {

namespace {
// Linear interpolation on samples with x ascending; clamped at the ends.
double interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (x.empty()) throw std::logic_error("PlateCurve: empty branch");
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const auto i = static_cast<std::size_t>(std::upper_bound(x.begin(), x.end(), at) - x.begin());
  const double t = (at - x[i - 1]) / (x[i] - x[i - 1]);
  return y[i - 1] + t * (y[i] - y[i - 1]);
}
}  // namespace

const char* model_name(MaterialModel model) {
  return model == MaterialModel::deshpande_fleck ? "deshpande_fleck" : "j2";
}

// Below the first FE load step (h_1, F_1) the plate test has no sample, yet
// the tests have points there (the bundled ones: 6 of 60 per test below h_1 of
// a 20-step run to 0.15 D); holding F_1 there put them 6-35 sigma off. The
// contact starts as Hertz's, a sphere pressed by two flat plates, F ~ h^{3/2}
// (Johnson 1985, Contact Mechanics, sec. 4.2), until it yields (for E 1 GPa,
// sigma_y0 5 MPa at h/R ~ 3e-4), then tends to the fully plastic F ~ h^{1+...}
// of Storakers et al. (1997), F ~ h for a non-hardening granule: its local
// exponent d ln F / d ln h falls from 3/2 towards 1 as h grows. So below h_1
// the power law through (h_1, F_1) with the exponent of the first FE segment
// (h_1, h_2), kept within [1, 3/2]: exactly Hertz when the first steps are
// elastic, the FE's own elastic-plastic slope otherwise (an upper bound on the
// force there, Hertz's 3/2 the lower one). Measured on the CalculiX curve of
// the bundled data (A2_noise_free.csv, 20 steps to 0.15 D: h_1 = 0.75 um,
// local exponent 1.27): at h_1/2 the FE-slope law is 0.6 % below the CalculiX
// force, Hertz's 3/2 15 % below.
double PlateCurve::small_approach_exponent() const {
  constexpr double hertz = 1.5, fully_plastic = 1.0;
  if (load_h.size() < 2 || !(load_F[0] > 0) || !(load_F[1] > load_F[0]) || !(load_h[1] > load_h[0]) ||
      !(load_h[0] > 0))
    return hertz;
  const double n = std::log(load_F[1] / load_F[0]) / std::log(load_h[1] / load_h[0]);
  return std::clamp(n, fully_plastic, hertz);
}

double PlateCurve::loading_force(double h) const {
  if (load_h.empty()) throw std::logic_error("PlateCurve: empty branch");
  if (h <= 0) return 0.0;  // no contact before the plates touch
  if (h < load_h.front()) {
    if (!(load_F.front() > 0) || !(load_h.front() > 0)) return std::max(load_F.front(), 0.0);
    return load_F.front() * std::pow(h / load_h.front(), small_approach_exponent());
  }
  return interpolate(load_h, load_F, h);
}

double PlateCurve::unloading_force(double h) const {
  if (!unload_h.empty() && h < unload_h.front()) return 0.0;  // below the residual approach: no contact
  return interpolate(unload_h, unload_F, h);
}

}  // namespace greenbody::calibrate
