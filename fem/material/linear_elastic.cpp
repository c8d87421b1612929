#include "fem/material/linear_elastic.h"

#include "common/errors.h"

namespace greenbody::fem {

LinearElastic::LinearElastic(double E, double nu) : G_(E / (2.0 * (1.0 + nu))), K_(E / (3.0 * (1.0 - 2.0 * nu))) {
  if (!(E > 0.0)) throw io::InputError("material.youngs_modulus_Pa must be > 0");
  if (!(nu > -1.0 && nu < 0.5)) throw io::InputError("material.poisson_ratio must be in (-1, 0.5)");
}

bool LinearElastic::update(const AxiF& F, const History& old, History& updated, Response& out,
                           UpdateMode) const {
  updated = old;
  const double err = F[Frr] - 1.0, ezz = F[Fzz] - 1.0, ett = F[Ftt] - 1.0, erz = 0.5 * (F[Frz] + F[Fzr]);
  const double lambda = K_ - 2.0 * G_ / 3.0, tr = err + ezz + ett;
  out.tau = {{lambda * tr + 2 * G_ * err, 2 * G_ * erz, lambda * tr + 2 * G_ * ezz, lambda * tr + 2 * G_ * ett}};
  for (auto& row : out.dtau_dF) row.fill(0.0);
  const int diag[3][2] = {{Trr, Frr}, {Tzz, Fzz}, {Ttt, Ftt}};
  for (const auto& d : diag) {
    for (const auto& e : diag) out.dtau_dF[d[0]][e[1]] = lambda;
    out.dtau_dF[d[0]][d[1]] += 2 * G_;
  }
  out.dtau_dF[Trz][Frz] = out.dtau_dF[Trz][Fzr] = G_;
  out.plastic = false;
  return true;
}

}  // namespace greenbody::fem
