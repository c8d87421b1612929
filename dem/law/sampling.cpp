#include "dem/law/sampling.h"

#include <cmath>
#include <stdexcept>

namespace greenbody::dem {

std::vector<double> TableGrid::nodes() const {
  if (!(h_over_R_min > 0 && h_over_R_max > h_over_R_min && points_per_decade >= 1))
    throw std::invalid_argument("table grid: need 0 < h_over_R_min < h_over_R_max and points_per_decade >= 1");
  const int n = static_cast<int>(std::ceil(std::log10(h_over_R_max / h_over_R_min) * points_per_decade)) + 1;
  std::vector<double> x(n);
  for (int i = 0; i < n; ++i) x[i] = h_over_R_min * std::pow(10.0, static_cast<double>(i) / points_per_decade);
  return x;
}

double natural_reference_stress(const ContactLaw& law) {
  struct Scale {
    double operator()(const HertzNormal& n) const { return n.elastic().effective_modulus(); }
    double operator()(const ElasticPlasticAdhesiveNormal& n) const { return n.parameters().yield_stress_Pa; }
    double operator()(const TabulatedNormal& n) const { return n.tables().reference_stress_Pa; }
  };
  return law.visit(Scale{});
}

io::LawTables sample_tables(const ContactLaw& law, double R, double sigma_ref, const TableGrid& grid) {
  if (!(R > 0 && sigma_ref > 0)) throw std::invalid_argument("sample_tables: radius and reference stress must be > 0");
  io::LawTables t;
  t.reference_stress_Pa = sigma_ref;
  t.reference_radius_m = R;
  t.youngs_modulus_Pa = law.elastic().youngs_modulus;
  t.poisson_ratio = law.elastic().poisson_ratio;
  t.h_over_R = grid.nodes();
  const double R_star = R / 2;
  const double F_scale = sigma_ref * R * R;
  law.visit([&](const auto& normal) {
    for (double x : t.h_over_R) {
      const double h = x * R;
      const LoadingPoint L = normal.loading(h, R_star);
      const UnloadingBranch U = normal.unloading_branch(h, R_star, L);
      const BondEnvelope B = normal.bond_envelope(h, R_star, U);
      const double area = M_PI * U.contact_radius_max * U.contact_radius_max;
      t.loading_force.push_back(L.force / F_scale);
      t.loading_contact_radius.push_back(L.contact_radius / R);
      t.residual_approach.push_back(U.residual_approach / R);
      t.unloading_force_exponent.push_back(U.force_exponent);
      t.unloading_radius_exponent.push_back(U.radius_exponent);
      t.pull_off_force.push_back(B.pull_off_force / F_scale);
      // The envelope's effective work of separation, per unit bonded area.
      t.bond_energy_J_per_m2.push_back(0.5 * B.pull_off_force * B.failure_opening / area);
      t.tangential_bond_force.push_back(B.tangential_strength / F_scale);
    }
  });
  return t;
}

}  // namespace greenbody::dem
