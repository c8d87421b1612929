#include <limits>

#include "common/errors.h"
#include "fem/material/deshpande_fleck.h"
#include "fem/material/j2_hencky.h"
#include "fem/material/linear_elastic.h"
#include "fem/parameters.h"

namespace greenbody::fem {

std::shared_ptr<const Material> make_material(const MaterialParameters& p) {
  if (p.model == "elastic")
    return std::make_shared<J2Hencky>(p.youngs_modulus_Pa, p.poisson_ratio, nullptr);
  if (p.model == "linear_elastic")
    return std::make_shared<LinearElastic>(p.youngs_modulus_Pa, p.poisson_ratio);
  if (p.model != "j2" && p.model != "deshpande_fleck")
    throw io::InputError("material.model: unknown model '" + p.model +
                         "' (elastic | j2 | deshpande_fleck | linear_elastic)");
  std::shared_ptr<const Hardening> h;
  if (p.hardening == "linear")
    h = std::make_shared<LinearHardening>(p.yield_stress_Pa, p.hardening_modulus_Pa);
  else if (p.hardening == "power")
    h = std::make_shared<PowerHardening>(p.yield_stress_Pa, p.hardening_eps0, p.hardening_exponent);
  else if (p.hardening == "table")
    h = std::make_shared<TableHardening>(p.table_eps_p, p.table_sigma_Pa);
  else
    throw io::InputError("material.hardening: unknown law '" + p.hardening + "' (linear | power | table)");
  // --- porous granule (issue 4 part 2): Y(eps_hat_p) is the same hardening law ---
  if (p.model == "deshpande_fleck")
    return std::make_shared<DeshpandeFleck>(p.youngs_modulus_Pa, p.poisson_ratio, p.yield_surface_alpha,
                                            p.initial_relative_density, h);
  // --- end porous granule ---
  return std::make_shared<J2Hencky>(p.youngs_modulus_Pa, p.poisson_ratio, h);
}

}  // namespace greenbody::fem
