#pragma once
// Axisymmetric kinematics at the quadrature points of one cell, including the
// F-bar modification against volumetric locking (de Souza Neto et al. 1996):
//   F_bar = (J_bar / J)^(1/3) F,  J_bar = cell average of J = det F (the hoop
// stretch included), weighted by 2 pi r dA. With Q2 displacements this is
// the Q2/P0 mixed element in displacement form: one volumetric constraint
// per cell, stable and free of volumetric locking in plastic flow.
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/vector.h>

#include <vector>

#include "fem/material/material.h"

namespace greenbody::fem {

struct CellKinematics {
  std::vector<AxiF> F, F_bar;
  std::vector<double> weight;  // 2 pi r JxW
  double J_bar = 1.0;
};

inline double det_axi(const AxiF& F) { return (F[Frr] * F[Fzz] - F[Frz] * F[Fzr]) * F[Ftt]; }

void cell_kinematics(const dealii::FEValues<2>& fv, const dealii::Vector<double>& u, bool fbar, CellKinematics& k);

}  // namespace greenbody::fem
