#include "fem/kinematics.h"

#include <cmath>

namespace greenbody::fem {

void cell_kinematics(const dealii::FEValues<2>& fv, const dealii::Vector<double>& u, bool fbar, CellKinematics& k) {
  const unsigned int nq = fv.n_quadrature_points;
  std::vector<std::vector<dealii::Tensor<1, 2>>> grads(nq, std::vector<dealii::Tensor<1, 2>>(2));
  std::vector<dealii::Vector<double>> vals(nq, dealii::Vector<double>(2));
  fv.get_function_gradients(u, grads);
  fv.get_function_values(u, vals);
  k.F.resize(nq);
  k.F_bar.resize(nq);
  k.weight.resize(nq);
  double vol = 0.0, jv = 0.0;
  for (unsigned int q = 0; q < nq; ++q) {
    const double R = fv.quadrature_point(q)[0];
    k.F[q] = {{1.0 + grads[q][0][0], grads[q][0][1], grads[q][1][0], 1.0 + grads[q][1][1], 1.0 + vals[q][0] / R}};
    k.weight[q] = 2.0 * M_PI * R * fv.JxW(q);
    vol += k.weight[q];
    jv += det_axi(k.F[q]) * k.weight[q];
  }
  k.J_bar = fbar ? jv / vol : 1.0;
  for (unsigned int q = 0; q < nq; ++q) {
    k.F_bar[q] = k.F[q];
    if (!fbar) continue;
    const double J = det_axi(k.F[q]);
    const double s = (J > 0.0 && k.J_bar > 0.0) ? std::cbrt(k.J_bar / J) : std::nan("");
    for (double& c : k.F_bar[q]) c *= s;
  }
}

}  // namespace greenbody::fem
