#pragma once
// The tabulated law of contact_law.h5 (schema v1): the normal branches read
// from dimensionless tables of x = h/R_ref, R_ref = 2 R* (the equal-pair
// radius; unequal pairs and walls map through R*), forces in units of
// sigma_ref R_ref^2. Rate-independent plasticity without a length scale is
// self-similar, so one table serves every granule size; only the bond's work
// of separation (J/m^2) is kept dimensional, since it carries the cohesive
// length G_b/sigma_b that breaks self-similarity.
#include "common/law_file.h"
#include "dem/law/log_grid_table.h"
#include "dem/law/normal_models.h"

namespace greenbody::dem {

class TabulatedNormal {
 public:
  static constexpr TangentialRule tangential_rule = TangentialRule::dissipative;
  static constexpr bool retraces_loading = false;
  static constexpr bool can_bond = true;
  // Validates the tables (lengths, log-uniform grid, positivity) and throws
  // io::InputError naming the column on failure.
  explicit TabulatedNormal(const io::LawTables& tables);
  const ElasticConstants& elastic() const { return elastic_; }
  double effective_shear_modulus() const { return G_star_; }
  const io::LawTables& tables() const { return tables_; }

  LoadingPoint loading(double h, double R_star) const { return loading_at(locate(h, R_star), h, R_star); }
  UnloadingBranch unloading_branch(double h_max, double R_star, const LoadingPoint& L) const {
    return unloading_branch_at(locate(h_max, R_star), h_max, R_star, L);
  }
  BondEnvelope bond_envelope(double h_max, double R_star, const UnloadingBranch& U) const {
    return bond_envelope_at(locate(h_max, R_star), R_star, U);
  }

  // The same from a grid position found once: on virgin loading the law needs
  // all three at h = h_max, and one lookup (one logarithm) serves them, with
  // the same numbers as the three calls above.
  static constexpr bool shares_lookup = true;
  LogGrid::Position locate(double h, double R_star) const { return grid_.locate(h / (2.0 * R_star)); }
  LoadingPoint loading_at(const LogGrid::Position& p, double h, double R_star) const {
    const double R_ref = 2.0 * R_star;
    LoadingPoint L;
    L.force = sigma_ref_ * R_ref * R_ref * force_(p);
    L.contact_radius = R_ref * radius_(p);
    L.stiffness = force_.log_slope(p, grid_.step()) * L.force / h;
    return L;
  }
  UnloadingBranch unloading_branch_at(const LogGrid::Position& p, double h_max, double R_star,
                                      const LoadingPoint& L) const {
    const double R_ref = 2.0 * R_star;
    UnloadingBranch U;
    U.h_max = h_max;
    U.force_max = L.force;
    U.contact_radius_max = L.contact_radius;
    U.residual_approach = std::max(0.0, h_max - R_ref * elastic_recovery_(p));
    U.force_exponent = force_exponent_(p);
    U.radius_exponent = radius_exponent_(p);
    return U;
  }
  BondEnvelope bond_envelope_at(const LogGrid::Position& p, double R_star, const UnloadingBranch& U) const {
    const double R_ref = 2.0 * R_star;
    const double F_scale = sigma_ref_ * R_ref * R_ref;
    const double area = M_PI * U.contact_radius_max * U.contact_radius_max;
    return make_bond_envelope(F_scale * pull_off_(p), bond_energy_(p) * area,
                              F_scale * tangential_bond_(p), U);
  }

 private:
  io::LawTables tables_;
  ElasticConstants elastic_;
  double G_star_ = 0;
  double sigma_ref_ = 0;
  LogGrid grid_;
  GridColumn force_, radius_, elastic_recovery_, force_exponent_, radius_exponent_;
  GridColumn pull_off_, bond_energy_, tangential_bond_;
};

}  // namespace greenbody::dem
