#include "dem/law/law_case.h"

#include <cmath>
#include <string>
#include <variant>

#include "common/errors.h"
#include "common/law_file.h"

namespace greenbody::dem {

using config::Range;

namespace {
// Preset keys and the families they apply to.
struct PresetKey {
  const char* key;
  bool hertz_mindlin;
  bool elastic_plastic;
};
constexpr PresetKey preset_keys[] = {
    {"youngs_modulus_Pa", true, true},        {"poisson_ratio", true, true},
    {"yield_stress_Pa", false, true},         {"hardness_factor", false, true},
    {"plastic_radius_factor", false, true},   {"bond_strength_Pa", false, true},
    {"bond_energy_J_per_m2", false, true},    {"tangential_bond_strength_Pa", false, true},
};
}  // namespace

void add_law_schema(config::Schema& s) {
  s.table("law", "The contact law (DESIGN.md, 'The contact law'): one family, used alike by the law tester and the DEM")
      .string("family", "elastic_plastic_adhesive",
              "hertz_mindlin: elastic Hertz + Mindlin with LIGGGHTS-style viscous damping; "
              "elastic_plastic_adhesive: Hertz -> Storaakers plastic loading, Thornton-Ning unloading, "
              "bond strength x contact area; tabulated: the calibrated law of law.file",
              {"hertz_mindlin", "elastic_plastic_adhesive", "tabulated"})
      .string("file", "", "contact_law.h5 for family = \"tabulated\" (relative to this case file)")
      .real("restitution", 1.0, "", "coefficient of restitution of the viscous damping; 1 = none",
            Range{0.0, 1.0, true, false})
      .real("youngs_modulus_Pa", 1.0e9, "Pa", "Young's modulus E of the granule (presets)", Range::above(0))
      .real("poisson_ratio", 0.3, "", "Poisson's ratio of the granule (presets)", Range{-1.0, 0.5, true, true})
      .real("yield_stress_Pa", 5.0e6, "Pa", "yield stress sigma_y (elastic_plastic_adhesive)", Range::above(0))
      .real("hardness_factor", 3.0, "", "mean plastic contact pressure / sigma_y (Tabor: 3)", Range::above(0))
      .real("plastic_radius_factor", 1.43, "", "c^2 in a^2 = 2 c^2 R* h (Storaakers et al.: 1.43)", Range::above(0))
      .real("bond_strength_Pa", 0.8e6, "Pa", "bond strength sigma_b: pull-off = sigma_b pi a_max^2", Range::at_least(0))
      .real("bond_energy_J_per_m2", 0.2, "J/m^2", "work of separation per bonded area G_b", Range::at_least(0))
      .real("tangential_bond_strength_Pa", 0.8e6, "Pa", "shear strength of the bond tau_b: F_tb = tau_b pi a_max^2",
            Range::at_least(0));
}

void add_pair_schema(config::Schema& s) {
  s.table("pair", "The two bodies of the contact")
      .real("radius_m", 50e-6, "m", "radius R1 of the granule", Range::above(0))
      .string("partner", "particle", "what the granule touches", {"particle", "wall"})
      .real("partner_radius_m", 50e-6, "m", "radius R2 of the partner granule (partner = \"particle\")",
            Range::above(0))
      .real("density_kg_per_m3", 6936.0, "kg/m^3",
            "granule density (mass for the damping): Powder A rho_th x D_part = 14450 x 0.48", Range::above(0))
      .real("friction", 0.58, "", "Coulomb friction coefficient of the pair (Powder A: 0.58)", Range::at_least(0))
      .boolean("bonding", true, "may the contact bond (bonded tension and shear)");
}

ContactLaw make_contact_law(const config::Case& c) {
  const std::string& family = c.string("law.family");
  const auto reject_unused = [&](auto applies) {
    for (const auto& k : preset_keys) {
      const std::string dotted = std::string("law.") + k.key;
      // A key at its documented default is tolerated: an effective_case.toml
      // written by a run lists every key, and a crush reloads the compact's.
      if (!applies(k) && c.was_set(dotted) && c.real(dotted) != std::get<double>(c.schema().find_key(dotted)->default_value))
        throw case_error(c, dotted,
                         "does not apply to law.family = \"" + family + "\"; remove it" +
                             (family == "tabulated" ? " (a tabulated law takes every parameter from law.file)" : ""));
    }
  };
  const DampingParameters damping{c.real("law.restitution")};
  if (family == "hertz_mindlin") {
    reject_unused([](const PresetKey& k) { return k.hertz_mindlin; });
    return ContactLaw(HertzNormal({c.real("law.youngs_modulus_Pa"), c.real("law.poisson_ratio")}), damping);
  }
  if (family == "elastic_plastic_adhesive") {
    reject_unused([](const PresetKey& k) { return k.elastic_plastic; });
    ElasticPlasticAdhesiveParameters p;
    p.youngs_modulus_Pa = c.real("law.youngs_modulus_Pa");
    p.poisson_ratio = c.real("law.poisson_ratio");
    p.yield_stress_Pa = c.real("law.yield_stress_Pa");
    p.hardness_factor = c.real("law.hardness_factor");
    p.plastic_radius_factor = c.real("law.plastic_radius_factor");
    p.bond_strength_Pa = c.real("law.bond_strength_Pa");
    p.bond_energy_J_per_m2 = c.real("law.bond_energy_J_per_m2");
    p.tangential_bond_strength_Pa = c.real("law.tangential_bond_strength_Pa");
    return ContactLaw(ElasticPlasticAdhesiveNormal(p), damping);
  }
  // tabulated
  reject_unused([](const PresetKey&) { return false; });
  const std::string& file = c.string("law.file");
  if (file.empty())
    throw case_error(c, "law.file",
                     "is empty; law.family = \"tabulated\" needs the contact_law.h5 to read (make one with "
                     "greenbody-calibrate law or greenbody-dem law-table)");
  return ContactLaw(TabulatedNormal(io::read_law_file(config::resolve_relative_to(c.source(), file)).tables), damping);
}

io::InputError case_error(const config::Case& c, std::string_view dotted, std::string_view message) {
  const std::string where = c.source().empty() ? std::string("case (defaults and --set)") : c.source().string();
  return io::InputError(where + ": key '" + std::string(dotted) + "': " + std::string(message));
}

double granule_radius(const config::Case& c) { return c.real("pair.radius_m"); }

ContactPair make_contact_pair(const config::Case& c) {
  const double R1 = c.real("pair.radius_m");
  const double rho = c.real("pair.density_kg_per_m3");
  const double m1 = 4.0 / 3.0 * M_PI * R1 * R1 * R1 * rho;
  const double mu = c.real("pair.friction");
  const bool bonding = c.boolean("pair.bonding");
  if (c.string("pair.partner") == "wall") return ContactPair::wall(R1, m1, mu, bonding);
  const double R2 = c.real("pair.partner_radius_m");
  return ContactPair::particles(R1, R2, m1, 4.0 / 3.0 * M_PI * R2 * R2 * R2 * rho, mu, bonding);
}

}  // namespace greenbody::dem
