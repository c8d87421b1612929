#pragma once
// A closed-form stand-in for the FE plate test, to exercise the fitting
// machinery where the truth is known: each rigid plate indents the granule by
// h/2; Hertz (E* = E/(1 - nu^2) against a rigid flat) until Storåkers'
// fully plastic force F = 3 sigma pi a^2, a^2 = c^2 R h, with
// sigma = sigma_y0 + H * 0.2 a/R (Tabor's representative strain); Thornton–Ning
// unloading. Not a physics claim about granules: tests only.
#include <algorithm>
#include <cmath>

#include "calibrate/material/plate_model.h"

namespace greenbody::calibrate::testing {

class AnalyticPlateModel : public PlateTestModel {
 public:
  std::string name() const override { return "analytic surrogate"; }
  std::vector<PlateCurve> run(const std::vector<PlateRun>& batch) override {
    std::vector<PlateCurve> out;
    for (const auto& r : batch) out.push_back(curve(r));
    return out;
  }
  static double loading_force(const J2Material& m, double R, double h) {
    const double E_star = m.youngs_modulus / (1 - m.poisson_ratio * m.poisson_ratio);
    const double delta = h / 2;
    const double F_hertz = 4.0 / 3.0 * E_star * std::sqrt(R) * std::pow(delta, 1.5);
    const double a2 = 1.43 * R * h;
    const double sigma = m.yield_stress + m.hardening_modulus * 0.2 * std::sqrt(a2) / R;
    return std::min(F_hertz, 3 * M_PI * sigma * a2);
  }
  static PlateCurve curve(const PlateRun& r) {
    const double R = r.diameter / 2;
    PlateCurve c;
    for (int i = 0; i <= 400; ++i) {
      const double h = r.h_max * i / 400.0;
      c.load_h.push_back(h);
      c.load_F.push_back(loading_force(r.material, R, h));
    }
    const double E_star = r.material.youngs_modulus / (1 - r.material.poisson_ratio * r.material.poisson_ratio);
    const double F_max = c.load_F.back();
    const double F_plastic_equivalent_a = std::sqrt(1.43 * R * r.h_max);
    const double h_r = std::max(0.0, r.h_max - 2 * 3 * F_max / (4 * E_star * F_plastic_equivalent_a));
    for (int i = 0; i <= 200; ++i) {
      const double xi = i / 200.0;
      c.unload_h.push_back(h_r + xi * (r.h_max - h_r));
      c.unload_F.push_back(F_max * std::pow(xi, 1.5));
    }
    return c;
  }
};

}  // namespace greenbody::calibrate::testing
