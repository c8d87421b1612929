#pragma once
// Isotropic hardening laws sigma_y(eps_p) for J2 plasticity.
#include <memory>
#include <vector>

namespace greenbody::fem {

class Hardening {
 public:
  virtual ~Hardening() = default;
  virtual double yield_stress(double eps_p) const = 0;  // Pa
  virtual double slope(double eps_p) const = 0;         // d sigma_y / d eps_p, Pa
};

// sigma_y = sigma0 + H eps_p  (H = 0: perfectly plastic).
class LinearHardening final : public Hardening {
 public:
  LinearHardening(double sigma0, double H);
  double yield_stress(double eps_p) const override { return sigma0_ + H_ * eps_p; }
  double slope(double) const override { return H_; }

 private:
  double sigma0_, H_;
};

// sigma_y = sigma0 (1 + eps_p / eps0)^(1/m).
class PowerHardening final : public Hardening {
 public:
  PowerHardening(double sigma0, double eps0, double m);
  double yield_stress(double eps_p) const override;
  double slope(double eps_p) const override;

 private:
  double sigma0_, eps0_, m_;
};

// Piecewise linear through (eps_p[i], sigma[i]); eps_p[0] must be 0 and the
// points increasing. Beyond the last point the last segment's slope is kept.
class TableHardening final : public Hardening {
 public:
  TableHardening(std::vector<double> eps_p, std::vector<double> sigma);
  double yield_stress(double eps_p) const override;
  double slope(double eps_p) const override;

 private:
  std::size_t segment(double eps_p) const;
  std::vector<double> e_, s_;
};

}  // namespace greenbody::fem
