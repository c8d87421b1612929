#include "dem/law/tabulated_normal.h"

#include <cmath>
#include <string>

#include "common/errors.h"

namespace greenbody::dem {

namespace {
[[noreturn]] void table_error(const std::string& what) {
  throw io::InputError("contact law tables: " + what +
                       ". Regenerate the file with `greenbody-calibrate law` or `greenbody-dem law-table`.");
}
}  // namespace

LogGrid::LogGrid(const std::vector<double>& x) {
  if (x.size() < 2) table_error("/tables/h_over_R needs at least 2 nodes, has " + std::to_string(x.size()));
  if (!(x.front() > 0)) table_error("/tables/h_over_R must be positive");
  const double step = std::log(x[1] / x[0]);
  for (std::size_t i = 1; i < x.size(); ++i) {
    const double s = std::log(x[i] / x[i - 1]);
    // The O(1) lookup needs a log-uniform grid; allow rounding in the file.
    if (!(s > 0) || std::abs(s - step) > 1e-6 * step)
      table_error("/tables/h_over_R must be ascending and uniform in log(h/R); node " + std::to_string(i) +
                  " breaks it");
  }
  ln_x0_ = std::log(x.front());
  inv_step_ = 1.0 / step;
  last_segment_ = static_cast<int>(x.size()) - 2;
}

GridColumn::GridColumn(const std::vector<double>& values, bool log_log) : log_log_(log_log) {
  v_.reserve(values.size());
  for (double y : values) v_.push_back(log_log ? std::log(y) : y);
}

GridColumn GridColumn::automatic(const std::vector<double>& values) {
  bool positive = true;
  for (double y : values) positive = positive && y > 0;
  return GridColumn(values, positive);
}

TabulatedNormal::TabulatedNormal(const io::LawTables& t)
    : tables_(t),
      elastic_{t.youngs_modulus_Pa, t.poisson_ratio},
      G_star_(elastic_.effective_shear_modulus()),
      sigma_ref_(t.reference_stress_Pa),
      grid_(t.h_over_R) {
  if (!(t.reference_stress_Pa > 0)) table_error("reference_stress_Pa must be > 0");
  if (!(t.youngs_modulus_Pa > 0)) table_error("youngs_modulus_Pa must be > 0");
  if (!(t.poisson_ratio > -1 && t.poisson_ratio < 0.5)) table_error("poisson_ratio must lie in (-1, 0.5)");
  const std::size_t n = t.h_over_R.size();
  const auto check = [&](const std::vector<double>& column, const char* name, bool positive) {
    if (column.size() != n)
      table_error(std::string("/tables/") + name + " has " + std::to_string(column.size()) + " entries, h_over_R has " +
                  std::to_string(n));
    for (std::size_t i = 0; i < n; ++i)
      if (!std::isfinite(column[i]) || (positive ? !(column[i] > 0) : column[i] < 0))
        table_error(std::string("/tables/") + name + "[" + std::to_string(i) + "] = " + std::to_string(column[i]) +
                    (positive ? " must be > 0" : " must be >= 0"));
  };
  check(t.loading_force, "loading_force", true);
  check(t.loading_contact_radius, "loading_contact_radius", true);
  check(t.residual_approach, "residual_approach", false);
  check(t.unloading_force_exponent, "unloading_force_exponent", true);
  for (std::size_t i = 0; i < n; ++i) {
    // n < 1 would make dF/dh infinite at h_r (no stable time step).
    if (t.unloading_force_exponent[i] < 1)
      table_error("/tables/unloading_force_exponent[" + std::to_string(i) + "] = " +
                  std::to_string(t.unloading_force_exponent[i]) + " must be >= 1");
    if (i > 0 && !(t.loading_force[i] > t.loading_force[i - 1] &&
                   t.loading_contact_radius[i] >= t.loading_contact_radius[i - 1]))
      table_error("/tables/loading_force and loading_contact_radius must increase with h/R (node " +
                  std::to_string(i) + ")");
  }
  check(t.unloading_radius_exponent, "unloading_radius_exponent", false);
  check(t.pull_off_force, "pull_off_force", false);
  check(t.bond_energy_J_per_m2, "bond_energy_J_per_m2", false);
  check(t.tangential_bond_force, "tangential_bond_force", false);

  // Interpolate the elastic recovery h_max - h_r rather than h_r: it is > 0
  // everywhere and a power law wherever the loading curve is one.
  std::vector<double> recovery(n);
  for (std::size_t i = 0; i < n; ++i) {
    recovery[i] = t.h_over_R[i] - t.residual_approach[i];
    if (!(recovery[i] > 0))
      table_error("/tables/residual_approach[" + std::to_string(i) + "] must be below h_max/R = " +
                  std::to_string(t.h_over_R[i]));
  }
  force_ = GridColumn(t.loading_force, true);
  radius_ = GridColumn(t.loading_contact_radius, true);
  elastic_recovery_ = GridColumn(recovery, true);
  force_exponent_ = GridColumn(t.unloading_force_exponent, false);
  radius_exponent_ = GridColumn(t.unloading_radius_exponent, false);
  pull_off_ = GridColumn::automatic(t.pull_off_force);
  bond_energy_ = GridColumn::automatic(t.bond_energy_J_per_m2);
  tangential_bond_ = GridColumn::automatic(t.tangential_bond_force);
}

}  // namespace greenbody::dem
