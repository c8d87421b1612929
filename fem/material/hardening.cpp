#include "fem/material/hardening.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "common/errors.h"

namespace greenbody::fem {

LinearHardening::LinearHardening(double sigma0, double H) : sigma0_(sigma0), H_(H) {
  if (!(sigma0 > 0.0)) throw io::InputError("material.yield_stress_Pa must be > 0");
  if (!(H >= 0.0)) throw io::InputError("material.hardening_modulus_Pa must be >= 0");
}

PowerHardening::PowerHardening(double sigma0, double eps0, double m)
    : sigma0_(sigma0), eps0_(eps0), m_(m) {
  if (!(sigma0 > 0.0)) throw io::InputError("material.yield_stress_Pa must be > 0");
  if (!(eps0 > 0.0)) throw io::InputError("material.hardening_eps0 must be > 0");
  if (!(m > 0.0)) throw io::InputError("material.hardening_exponent must be > 0");
}
double PowerHardening::yield_stress(double ep) const {
  return sigma0_ * std::pow(1.0 + std::max(ep, 0.0) / eps0_, 1.0 / m_);
}
double PowerHardening::slope(double ep) const {
  return sigma0_ / (m_ * eps0_) * std::pow(1.0 + std::max(ep, 0.0) / eps0_, 1.0 / m_ - 1.0);
}

TableHardening::TableHardening(std::vector<double> e, std::vector<double> s)
    : e_(std::move(e)), s_(std::move(s)) {
  if (e_.size() < 2 || e_.size() != s_.size())
    throw io::InputError("material.hardening_table: need >= 2 (eps_p, sigma_y) pairs of equal length");
  if (e_[0] != 0.0) throw io::InputError("material.hardening_table: first eps_p must be 0");
  for (std::size_t i = 1; i < e_.size(); ++i)
    if (!(e_[i] > e_[i - 1]))
      throw io::InputError("material.hardening_table: eps_p must increase strictly (entry " +
                           std::to_string(i) + ")");
  for (double v : s_)
    if (!(v > 0.0)) throw io::InputError("material.hardening_table: sigma_y must be > 0");
}
std::size_t TableHardening::segment(double ep) const {
  auto it = std::upper_bound(e_.begin(), e_.end(), ep);
  std::size_t i = static_cast<std::size_t>(std::max<std::ptrdiff_t>(it - e_.begin() - 1, 0));
  return std::min(i, e_.size() - 2);
}
double TableHardening::yield_stress(double ep) const {
  const std::size_t i = segment(ep);
  return s_[i] + slope(ep) * (ep - e_[i]);
}
double TableHardening::slope(double ep) const {
  const std::size_t i = segment(ep);
  return (s_[i + 1] - s_[i]) / (e_[i + 1] - e_[i]);
}

}  // namespace greenbody::fem
