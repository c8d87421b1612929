#include "fem/case.h"

#include <initializer_list>
#include <string>
#include <vector>

#include "common/errors.h"

namespace greenbody::fem {

using config::Range;

namespace {

// Given in the file or by --set with a value other than its documented
// default. A key at its default is tolerated (as in greenbody-dem,
// dem/law/law_case.cpp): effective_case.toml lists every key and must load back.
bool given(const config::Case& c, const std::string& dotted) {
  if (!c.was_set(dotted)) return false;
  const config::KeySpec& k = *c.schema().find_key(dotted);
  switch (k.kind) {
    case config::Kind::real: return c.real(dotted) != std::get<double>(k.default_value);
    case config::Kind::integer: return c.integer(dotted) != std::get<long>(k.default_value);
    case config::Kind::boolean: return c.boolean(dotted) != std::get<bool>(k.default_value);
    case config::Kind::string: return c.string(dotted) != std::get<std::string>(k.default_value);
    case config::Kind::real_list: return c.real_list(dotted) != std::get<std::vector<double>>(k.default_value);
    case config::Kind::string_list:
      return c.string_list(dotted) != std::get<std::vector<std::string>>(k.default_value);
  }
  return true;
}

// Keys that do not apply to the configuration (the model, the hardening law,
// the mesh, friction, the bond) but are given: an error each, not silently
// ignored — the run would not be the one the user wrote. All are listed at once.
class InapplicableKeys {
 public:
  InapplicableKeys(const config::Case& c, std::string where) : c_(c), where_(std::move(where)) {}
  // `keys` do not apply because of `reason` (e.g. material.model = "j2"); `fix` says what to do.
  void reject(std::initializer_list<std::string> keys, const std::string& reason, const std::string& fix) {
    for (const auto& k : keys)
      if (given(c_, k))
        errors_ += (errors_.empty() ? "" : "\n") + where_ + ": key '" + k + "': does not apply to " + reason +
                   "; remove it" + (fix.empty() ? "" : " or " + fix);
  }
  void throw_if_any() const {
    if (!errors_.empty()) throw io::InputError(errors_);
  }

 private:
  const config::Case& c_;
  std::string where_;
  std::string errors_;
};

void reject_inapplicable_keys(const config::Case& c, const Parameters& p, const std::string& where) {
  InapplicableKeys keys(c, where);
  const auto& m = p.material;
  const std::string model = "material.model = \"" + m.model + "\"";
  if (m.model == "elastic")
    keys.reject({"material.yield_stress_Pa", "material.hardening", "material.hardening_modulus_Pa",
                 "material.hardening_eps0", "material.hardening_exponent", "material.hardening_table_eps_p",
                 "material.hardening_table_sigma_Pa"},
                model + " (no plasticity)", "set material.model = \"j2\" or \"deshpande_fleck\"");
  if (m.model != "deshpande_fleck")
    keys.reject({"material.yield_surface_alpha", "material.initial_relative_density"},
                model + " (a key of the porous granule)", "set material.model = \"deshpande_fleck\"");
  if (m.model != "elastic") {
    const std::string law = "material.hardening = \"" + m.hardening + "\"";
    if (m.hardening != "power")
      keys.reject({"material.hardening_eps0", "material.hardening_exponent"}, law,
                  "set material.hardening = \"power\"");
    if (m.hardening != "linear")
      keys.reject({"material.hardening_modulus_Pa"}, law, "set material.hardening = \"linear\"");
    if (m.hardening != "table")
      keys.reject({"material.hardening_table_eps_p", "material.hardening_table_sigma_Pa"}, law,
                  "set material.hardening = \"table\"");
    else  // the table starts at its own sigma_y0 (fem/material/hardening.h)
      keys.reject({"material.yield_stress_Pa"}, law + " (the table's first stress is the initial yield stress)", "");
  }
  if (p.geometry.geometry != "cylinder")
    keys.reject({"geometry.cylinder_height_m"}, "geometry.mesh = \"" + p.geometry.geometry + "\"",
                "set geometry.mesh = \"cylinder\"");
  else  // the pole refinement is of the quarter disk (fem/mesh.cpp)
    keys.reject({"geometry.pole_refinements", "geometry.pole_zone_over_R"}, "geometry.mesh = \"cylinder\"",
                "set geometry.mesh = \"quarter_disk\"");
  if (p.geometry.pole_refinements == 0)
    keys.reject({"geometry.pole_zone_over_R"}, "geometry.pole_refinements = 0 (no pole zone)",
                "set geometry.pole_refinements > 0");
  // contact.friction > 0 on the pair is rejected below (it names its own fix)
  if (p.contact.kind == "plate" && p.contact.friction == 0)
    keys.reject({"contact.tangential_penalty"}, "contact.friction = 0 (no stick to regularise)",
                "set contact.friction > 0");
  else if (p.contact.kind == "granule_pair")
    keys.reject({"contact.tangential_penalty"}, "contact.kind = \"granule_pair\" (a frictionless symmetry plane)",
                "set contact.kind = \"plate\" with contact.friction > 0");
  if (!(p.bond.strength_Pa > 0)) {  // every bond key but the strength is a property of the bond
    std::string b = "bond.";
    for (const auto& k : c.schema().find_table("bond")->keys)
      if (k.name != "strength_Pa")
        keys.reject({b + k.name}, "bond.strength_Pa = 0 (no bond)", "set bond.strength_Pa > 0");
  } else if (p.contact.kind == "granule_pair") {
    // Mirror symmetry of an equal pair: both bonded surfaces move radially
    // alike, their relative slip is zero (as friction does nothing between
    // two similar bodies, Johnson 1985 sec. 5.4), so a shear strength of the
    // bond could never act.
    keys.reject({"bond.tangential_strength_Pa", "bond.tangential_separation_energy_J_m2"},
                "contact.kind = \"granule_pair\" (the bonded surfaces of an equal pair do not slip relative to "
                "each other)",
                "set contact.kind = \"plate\" (a granule bonded to the plates)");
  } else if (!(p.bond.tangential_strength_Pa > 0)) {
    keys.reject({"bond.tangential_separation_energy_J_m2"}, "bond.tangential_strength_Pa = 0 (no tangential bond)",
                "set bond.tangential_strength_Pa > 0");
  }
  if (!p.loading.unload)
    keys.reject({"loading.reload"}, "loading.unload = false (reloading follows the unloading)",
                "set loading.unload = true");
  keys.throw_if_any();
}

}  // namespace

config::Schema case_schema() {
  const Parameters d;  // the defaults live in the structs
  config::Schema s("greenbody-fem");
  s.table("geometry", "The granule (half of it is meshed: the quarter disk against the symmetry plane)")
      .real("radius_m", d.geometry.radius, "m", "granule radius R", Range::above(0))
      .string("mesh", d.geometry.geometry, "quarter_disk: half granule; cylinder: homogeneous compression test",
              {"quarter_disk", "cylinder"})
      .string("refinement", d.geometry.refinement, "named refinement level of the mesh",
              {"coarse", "medium", "fine", "very_fine"})
      .integer("pole_refinements", d.geometry.pole_refinements,
               "extra refinement levels within pole_zone_over_R of the contact pole", Range::between(0, 12))
      .real("pole_zone_over_R", d.geometry.pole_zone_over_R, "", "radius of the extra-refined zone / R",
            Range{0.0, 1.0, true, false})
      .real("cylinder_height_m", d.geometry.cylinder_height, "m", "full height H of the cylinder (mesh = cylinder)",
            Range::above(0));
  s.table("material", "The granule material (a material.toml from greenbody-calibrate material fits here)")
      .string("model", d.material.model,
              "elastic: Hencky hyperelastic; j2: finite-strain J2 plasticity; deshpande_fleck: porous granule "
              "(pressure-dependent, densifying; yield_stress_Pa and hardening give its uniaxial curve Y)",
              {"elastic", "j2", "deshpande_fleck"})
      .real("youngs_modulus_Pa", d.material.youngs_modulus_Pa, "Pa", "Young's modulus E", Range::above(0))
      .real("poisson_ratio", d.material.poisson_ratio, "", "Poisson's ratio", Range{-1.0, 0.5, true, true})
      .real("yield_stress_Pa", d.material.yield_stress_Pa, "Pa", "initial yield stress sigma_y0", Range::above(0))
      .string("hardening", d.material.hardening,
              "linear: sigma_y0 + H eps_p; power: sigma_y0 (1 + eps_p/eps0)^(1/m); table: piecewise linear",
              {"linear", "power", "table"})
      .real("hardening_modulus_Pa", d.material.hardening_modulus_Pa, "Pa", "H (hardening = linear)",
            Range::at_least(0))
      .real("hardening_eps0", d.material.hardening_eps0, "", "eps0 (hardening = power)", Range::above(0))
      .real("hardening_exponent", d.material.hardening_exponent, "", "m (hardening = power)", Range::above(0))
      .real_list("hardening_table_eps_p", d.material.table_eps_p, "",
                 "equivalent plastic strains of the table (hardening = table), ascending from 0", Range::at_least(0))
      .real_list("hardening_table_sigma_Pa", d.material.table_sigma_Pa, "Pa",
                 "yield stresses at hardening_table_eps_p", Range::above(0))
      // --- porous granule (model = deshpande_fleck; issue 4 part 2) ---
      .real("yield_surface_alpha", d.material.yield_surface_alpha, "",
            "Deshpande-Fleck alpha: hydrostatic/uniaxial yield p_c/Y = sqrt(1 + (alpha/3)^2)/alpha (0: J2)",
            Range::between(0.0, 100.0))
      .real("initial_relative_density", d.material.initial_relative_density, "",
            "relative density D0 of the virgin granule (deshpande_fleck)", Range{0.0, 1.0, true, false});
  // --- end porous granule ---
  s.table("contact", "The rigid flat the granule is pressed against")
      .string("kind", d.contact.kind,
              "granule_pair: frictionless symmetry plane of two equal granules; plate: the plate test",
              {"granule_pair", "plate"})
      .real("friction", d.contact.friction, "", "Coulomb friction at the plate (kind = plate)", Range::at_least(0))
      .real("penalty", d.contact.penalty, "", "penalty stiffness, in units of E / (contact face length)",
            Range::above(0))
      .real("tangential_penalty", d.contact.tangential_penalty, "",
            "stick stiffness of the regularised Coulomb friction, in units of E / (contact face length)",
            Range::above(0));
  s.table("bond", "Bonded unloading of a granule pair: the area in contact at h_max stays bonded (bilinear "
                  "cohesive law); the run goes on past zero force into tension until the granules separate")
      .real("strength_Pa", d.bond.strength_Pa, "Pa", "normal bond strength sigma_b (0: no bond)",
            Range::at_least(0))
      .real("separation_energy_J_m2", d.bond.separation_energy_J_m2, "J/m^2",
            "work of separation G_b per bonded area (> 0 when strength_Pa > 0)", Range::at_least(0))
      .real("tangential_strength_Pa", d.bond.tangential_strength_Pa, "Pa",
            "tangential bond strength tau_b (0: the bond acts normally only); mixed-mode law of Camanho & "
            "Davila 2002 (quadratic onset, Benzeggagh-Kenane propagation, eta = 1.45); contact.kind = plate only",
            Range::at_least(0))
      .real("tangential_separation_energy_J_m2", d.bond.tangential_separation_energy_J_m2, "J/m^2",
            "mode II separation energy G_IIc per bonded area (0: = separation_energy_J_m2)", Range::at_least(0))
      .integer("tension_steps", d.bond.tension_steps, "steps over the expected tension branch (adaptive)",
               Range::between(1, 100000));
  s.table("loading", "The load program: approach-controlled loading to h_max, unloading to zero force")
      .real("h_max_over_R", d.loading.h_max_over_R, "", "largest full approach h_max / R", Range{0.0, 0.6, true, false})
      .integer("load_steps", d.loading.load_steps, "load steps to h_max (adaptive: cut back on failure)",
               Range::between(1, 100000))
      .boolean("unload", d.loading.unload, "unload to zero force after h_max")
      .boolean("reload", d.loading.reload, "reload to h_max after unloading")
      .integer("max_cutbacks", d.loading.max_cutbacks, "consecutive step halvings before giving up",
               Range::between(0, 60))
      .integer("max_newton_iterations", d.loading.max_newton_iterations, "Newton iterations per step at most",
               Range::between(1, 1000))
      .real("residual_tolerance", d.loading.residual_tolerance, "",
            "Newton convergence: |residual| / force scale", Range::above(0));
  s.table("solver", "Nonlinear solver options")
      .boolean("line_search", d.line_search, "backtracking line search on the residual norm")
      .boolean("extrapolate", d.extrapolate, "predict each step from the previous increment")
      .boolean("fbar", d.fbar, "F-bar (Q2/P0 volumetric) against volumetric locking");
  s.table("output", "What is written to --out")
      .integer("vtu_every", d.output.vtu_every, "VTU every N accepted steps (0: only the last state)",
               Range::between(0, 1000000))
      .boolean("verbose", d.output.verbose, "print the Newton table");
  return s;
}

Parameters parameters_from_case(const config::Case& c) {
  Parameters p;
  p.geometry.radius = c.real("geometry.radius_m");
  p.geometry.geometry = c.string("geometry.mesh");
  p.geometry.refinement = c.string("geometry.refinement");
  p.geometry.pole_refinements = static_cast<unsigned>(c.integer("geometry.pole_refinements"));
  p.geometry.pole_zone_over_R = c.real("geometry.pole_zone_over_R");
  p.geometry.cylinder_height = c.real("geometry.cylinder_height_m");
  p.material.model = c.string("material.model");
  p.material.youngs_modulus_Pa = c.real("material.youngs_modulus_Pa");
  p.material.poisson_ratio = c.real("material.poisson_ratio");
  p.material.yield_stress_Pa = c.real("material.yield_stress_Pa");
  p.material.hardening = c.string("material.hardening");
  p.material.hardening_modulus_Pa = c.real("material.hardening_modulus_Pa");
  p.material.hardening_eps0 = c.real("material.hardening_eps0");
  p.material.hardening_exponent = c.real("material.hardening_exponent");
  p.material.table_eps_p = c.real_list("material.hardening_table_eps_p");
  p.material.table_sigma_Pa = c.real_list("material.hardening_table_sigma_Pa");
  p.material.yield_surface_alpha = c.real("material.yield_surface_alpha");            // porous granule
  p.material.initial_relative_density = c.real("material.initial_relative_density");  // porous granule
  p.contact.kind = c.string("contact.kind");
  p.contact.friction = c.real("contact.friction");
  p.contact.penalty = c.real("contact.penalty");
  p.contact.tangential_penalty = c.real("contact.tangential_penalty");
  p.bond.strength_Pa = c.real("bond.strength_Pa");
  p.bond.separation_energy_J_m2 = c.real("bond.separation_energy_J_m2");
  p.bond.tangential_strength_Pa = c.real("bond.tangential_strength_Pa");
  p.bond.tangential_separation_energy_J_m2 = c.real("bond.tangential_separation_energy_J_m2");
  p.bond.tension_steps = static_cast<unsigned>(c.integer("bond.tension_steps"));
  p.loading.h_max_over_R = c.real("loading.h_max_over_R");
  p.loading.load_steps = static_cast<unsigned>(c.integer("loading.load_steps"));
  p.loading.unload = c.boolean("loading.unload");
  p.loading.reload = c.boolean("loading.reload");
  p.loading.max_cutbacks = static_cast<unsigned>(c.integer("loading.max_cutbacks"));
  p.loading.max_newton_iterations = static_cast<unsigned>(c.integer("loading.max_newton_iterations"));
  p.loading.residual_tolerance = c.real("loading.residual_tolerance");
  p.line_search = c.boolean("solver.line_search");
  p.extrapolate = c.boolean("solver.extrapolate");
  p.fbar = c.boolean("solver.fbar");
  p.output.vtu_every = static_cast<unsigned>(c.integer("output.vtu_every"));
  p.output.verbose = c.boolean("output.verbose");

  const std::string where = c.source().empty() ? std::string("case (defaults and --set)") : c.source().string();
  reject_inapplicable_keys(c, p, where);
  if (p.material.hardening == "table") {
    const auto& e = p.material.table_eps_p;
    if (e.size() < 2 || e.size() != p.material.table_sigma_Pa.size() || e.front() != 0)
      throw io::InputError(where + ": key 'material.hardening_table_eps_p': a hardening table needs >= 2 points, "
                           "starting at eps_p = 0, and as many as material.hardening_table_sigma_Pa");
    for (std::size_t i = 1; i < e.size(); ++i)
      if (!(e[i] > e[i - 1]))
        throw io::InputError(where + ": key 'material.hardening_table_eps_p': must be strictly ascending");
  }
  if (p.contact.kind == "granule_pair" && p.contact.friction > 0)
    throw io::InputError(where + ": key 'contact.friction': the symmetry plane of a granule pair is frictionless; "
                         "use contact.kind = \"plate\" for friction");
  if (p.bond.strength_Pa > 0) {
    if (p.geometry.geometry != "quarter_disk")
      throw io::InputError(where + ": key 'bond.strength_Pa': a bond needs the granule (geometry.mesh = "
                           "\"quarter_disk\": a granule pair, or a granule between plates)");
    if (!(p.bond.separation_energy_J_m2 > 0))
      throw io::InputError(where + ": key 'bond.separation_energy_J_m2': must be > 0 when bond.strength_Pa > 0");
    if (!p.loading.unload || !p.loading.h_values_over_R.empty())
      throw io::InputError(where + ": key 'bond.strength_Pa': a bond acts on unloading; set loading.unload = true");
    if (p.loading.reload)
      throw io::InputError(where + ": key 'loading.reload': a bonded pair separates on unloading; reloading after "
                           "separation is not supported (set loading.reload = false or bond.strength_Pa = 0)");
  }
  return p;
}

}  // namespace greenbody::fem
