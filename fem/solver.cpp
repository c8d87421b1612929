#include "fem/solver.h"

#include <deal.II/base/function.h>
#include <deal.II/base/mpi.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_tools.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/lac/dynamic_sparsity_pattern.h>
#include <deal.II/lac/full_matrix.h>
#include <deal.II/lac/petsc_solver.h>
#include <deal.II/lac/solver_control.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <cstdlib>
#include <cmath>
#include <cstdio>
#include <iostream>

#include "fem/contact.h"
#include "fem/contact_faces.h"
#include "fem/kinematics.h"
#include "fem/material/dual.h"

namespace greenbody::fem {

using namespace dealii;

namespace {
constexpr double two_pi = 2.0 * M_PI;
constexpr unsigned int n_cell_q = 3;   // QGauss(3): exact for the Q2 mass-type terms
constexpr unsigned int n_face_q = 4;   // contact quadrature per face

// P = tau(F_bar) F^{-T} with F_bar = (J_bar/J)^(1/3) F; its derivatives with
// respect to F at fixed J_bar (A) and with respect to J_bar (AJ), via AD. With
// fbar == false, F_bar = F and AJ = 0.
void first_piola(const AxiF& Fv, double Jbar_v, bool fbar, const Response& r, double P[5], double A[5][5],
                 double AJ[5]) {
  using D = Dual<6>;
  D F[5];
  for (int i = 0; i < 5; ++i) F[i] = D::variable(Fv[i], i);
  D Fb[5];
  if (fbar) {
    const D Jb = D::variable(Jbar_v, 5);
    const D J = (F[Frr] * F[Fzz] - F[Frz] * F[Fzr]) * F[Ftt];
    const D s = exp(log(Jb / J) / 3.0);
    for (int i = 0; i < 5; ++i) Fb[i] = s * F[i];
  } else {
    for (int i = 0; i < 5; ++i) Fb[i] = F[i];
  }
  D t[4];
  for (int a = 0; a < 4; ++a) {
    t[a] = D(r.tau[a]);
    for (int k = 0; k < 6; ++k) {
      double d = 0.0;
      for (int b = 0; b < 5; ++b) d += r.dtau_dF[a][b] * Fb[b].d[k];
      t[a].d[k] = d;
    }
  }
  const D det = F[Frr] * F[Fzz] - F[Frz] * F[Fzr];
  const D iT11 = F[Fzz] / det, iT12 = -F[Fzr] / det, iT21 = -F[Frz] / det, iT22 = F[Frr] / det;
  const D Pd[5] = {t[Trr] * iT11 + t[Trz] * iT21, t[Trr] * iT12 + t[Trz] * iT22,
                   t[Trz] * iT11 + t[Tzz] * iT21, t[Trz] * iT12 + t[Tzz] * iT22,
                   t[Ttt] / F[Ftt]};
  for (int a = 0; a < 5; ++a) {
    P[a] = Pd[a].v;
    for (int b = 0; b < 5; ++b) A[a][b] = Pd[a].d[b];
    AJ[a] = Pd[a].d[5];
  }
}
}  // namespace

AxisymmetricSolver::AxisymmetricSolver(const Parameters& p, std::shared_ptr<const Material> material)
    : prm_(p),
      material_(material ? std::move(material) : make_material(p.material)),
      fe_(FE_Q<2>(2), 2),
      dof_(tria_),
      mapping_(2) {
  if (Utilities::MPI::n_mpi_processes(MPI_COMM_WORLD) != 1)
    throw SolverError("greenbody-fem: this version runs on one MPI rank; start it without mpirun -np > 1");
  if (tangential_bond() && !bond_kinematics().relative_slip)
    throw SolverError("greenbody-fem: key 'bond.tangential_strength_Pa': the tangential bond needs contact.kind = "
                      "\"plate\" (the bonded surfaces of an equal pair do not slip relative to each other)");
  make_mesh(prm_.geometry, tria_);
  setup_system();
}

AxisymmetricSolver::~AxisymmetricSolver() { dof_.clear(); }

unsigned int AxisymmetricSolver::n_dofs() const { return dof_.n_dofs(); }

void AxisymmetricSolver::log(const std::string& s) const {
  if (prm_.output.verbose) std::cout << s << std::flush;
}

void AxisymmetricSolver::setup_system() {
  dof_.distribute_dofs(fe_);
  const unsigned int n = dof_.n_dofs();
  u_.reinit(n);
  u_accepted_.reinit(n);
  residual_hom_.reinit(n);

  make_constraints(0.0);
  DynamicSparsityPattern dsp(n, n);
  DoFTools::make_sparsity_pattern(dof_, dsp, constraints_hom_, false);
  const IndexSet owned = complete_index_set(n);
  K_.reinit(owned, owned, dsp, MPI_COMM_WORLD);
  rhs_.reinit(owned, MPI_COMM_WORLD);
  du_petsc_.reinit(owned, MPI_COMM_WORLD);

  const IndexSet loaded = DoFTools::extract_boundary_dofs(dof_, ComponentMask(std::vector<bool>{false, true}), {1});
  loaded_z_dof_.assign(n, false);
  for (auto i : loaded) loaded_z_dof_[i] = true;

  const std::size_t nq = tria_.n_active_cells() * n_cell_q * n_cell_q;
  hist_old_.assign(nq, History());
  hist_new_ = hist_old_;
  plastic_.assign(nq, 0);
  flips_.assign(nq, 0);
  active_.assign(tria_.n_active_cells() * GeometryInfo<2>::faces_per_cell * n_face_q, 0);
  active_accepted_ = active_;
  anchor_.assign(active_.size(), 0.0);
  anchor_accepted_ = anchor_;
  bond_ratio_.assign(active_.size(), 0.0);
  bond_gap_.assign(active_.size(), 0.0);
  kappa_.assign(active_.size(), 0.0);
  kappa_accepted_ = kappa_;
  bond_xr_.assign(active_.size(), 0.0);
  damage_.assign(active_.size(), 0.0);
  damage_accepted_ = damage_;
  if (std::getenv("GREENBODY_FEM_DIAGNOSTICS")) {
    const QGauss<2> qc(n_cell_q);
    FEValues<2> fv(mapping_, fe_, qc, update_JxW_values | update_quadrature_points);
    double worst = 1e300;
    Point<2> where;
    for (const auto& cell : dof_.active_cell_iterators()) {
      fv.reinit(cell);
      for (unsigned int q = 0; q < qc.size(); ++q) {
        const double r = fv.JxW(q) / cell->measure() * qc.size();
        if (r < worst) { worst = r; where = fv.quadrature_point(q); }
      }
    }
    std::printf("  mesh check: min JxW*nq/|cell| = %.3e at (%.4f, %.4f) R\n", worst, where[0] / prm_.geometry.radius,
                where[1] / prm_.geometry.radius);
  }
  summary_.n_dofs = n;
  summary_.n_cells = tria_.n_active_cells();
}

void AxisymmetricSolver::make_constraints(double increment_z) {
  for (int pass = 0; pass < 2; ++pass) {
    AffineConstraints<double>& c = pass == 0 ? constraints_hom_ : constraints_inhom_;
    const double inc = pass == 0 ? 0.0 : increment_z;
    c.clear();
    DoFTools::make_hanging_node_constraints(dof_, c);
    const ComponentMask r_mask(std::vector<bool>{true, false}), z_mask(std::vector<bool>{false, true});
    VectorTools::interpolate_boundary_values(mapping_, dof_, 0, Functions::ZeroFunction<2>(2), c, r_mask);
    VectorTools::interpolate_boundary_values(mapping_, dof_, 1,
                                             Functions::ConstantFunction<2>(std::vector<double>{0.0, inc}),
                                             c, z_mask);
    if (prm_.geometry.geometry == "cylinder")
      VectorTools::interpolate_boundary_values(mapping_, dof_, 3, Functions::ZeroFunction<2>(2), c, z_mask);
    c.close();
  }
}

double AxisymmetricSolver::force_scale() const {
  const double E = 9.0 * material_->bulk_modulus() * material_->shear_modulus() /
                   (3.0 * material_->bulk_modulus() + material_->shear_modulus());
  const double R = prm_.geometry.radius;
  // Why F_max_run_: after plastic loading the body keeps self-equilibrated
  // residual stresses of order sigma_y, so the nodal forces stay of order
  // F_max while the contact force goes to zero on unloading; a residual
  // scaled by the current F alone then asks for more digits than round-off
  // allows and Newton "stagnates" at |r|/F ~ 1e-6..1e-1 near release.
  return std::max({std::abs(F_contact_), std::abs(F_reaction_), F_max_run_, 1e-14 * E * R * R});
}

AxisymmetricSolver::AssemblyResult AxisymmetricSolver::assemble(bool first_iteration) {
  AssemblyResult res;
  K_ = 0.0;
  rhs_ = 0.0;
  residual_hom_ = 0.0;
  F_contact_ = F_reaction_ = max_penetration_ = dissipation_ = 0.0;
  bond_area_total_ = bond_area_intact_ = bond_overshoot_ = 0.0;
  n_intact_bonds_ = 0;
  contact_samples_.clear();
  const AffineConstraints<double>& cons = first_iteration ? constraints_inhom_ : constraints_hom_;

  const QGauss<2> qc(n_cell_q);
  const QGauss<1> qf(n_face_q);
  FEValues<2> fv(mapping_, fe_, qc,
                 update_values | update_gradients | update_quadrature_points | update_JxW_values);
  FEFaceValues<2> ffv(mapping_, fe_, qf, update_values | update_quadrature_points | update_JxW_values);
  const unsigned int dpc = fe_.n_dofs_per_cell();
  FullMatrix<double> Kc(dpc, dpc);
  Vector<double> rc(dpc), f_cell(dpc);
  std::vector<types::global_dof_index> dofs(dpc);
  std::vector<Vector<double>> fvals(qf.size(), Vector<double>(2));
  std::vector<std::array<double, 5>> dF(dpc);
  std::vector<unsigned int> comp(dpc);
  for (unsigned int i = 0; i < dpc; ++i) comp[i] = fe_.system_to_component_index(i).first;
  const double E = 9.0 * material_->bulk_modulus() * material_->shear_modulus() /
                   (3.0 * material_->bulk_modulus() + material_->shear_modulus());
  const bool small_strain = material_->small_strain();

  const bool fbar = prm_.fbar && !small_strain;
  const double mu = prm_.contact.kind == "plate" ? prm_.contact.friction : 0.0;
  CellKinematics kin;
  std::vector<double> g_j(dpc), b_i(dpc);
  for (const auto& cell : dof_.active_cell_iterators()) {
    fv.reinit(cell);
    cell->get_dof_indices(dofs);
    Kc = 0.0;
    rc = 0.0;
    f_cell = 0.0;
    cell_kinematics(fv, u_, fbar, kin);
    double vol = 0.0;
    for (double w : kin.weight) vol += w;
    std::fill(g_j.begin(), g_j.end(), 0.0);
    std::fill(b_i.begin(), b_i.end(), 0.0);
    const std::size_t base = cell->active_cell_index() * qc.size();
    // d J_bar / d u_j = sum_q (w_q / vol) dJ_q/dF_q : dF_q/du_j
    if (fbar)
      for (unsigned int q = 0; q < qc.size(); ++q) {
        const AxiF& F = kin.F[q];
        const double dJ[5] = {F[Fzz] * F[Ftt], -F[Fzr] * F[Ftt], -F[Frz] * F[Ftt], F[Frr] * F[Ftt],
                              F[Frr] * F[Fzz] - F[Frz] * F[Fzr]};
        const double R = fv.quadrature_point(q)[0];
        for (unsigned int j = 0; j < dpc; ++j) {
          const Tensor<1, 2> g = fv.shape_grad(j, q);
          const double v = comp[j] == 0 ? dJ[Frr] * g[0] + dJ[Frz] * g[1] + dJ[Ftt] * fv.shape_value(j, q) / R
                                        : dJ[Fzr] * g[0] + dJ[Fzz] * g[1];
          g_j[j] += kin.weight[q] / vol * v;
        }
      }
    for (unsigned int q = 0; q < qc.size(); ++q) {
      const double R = fv.quadrature_point(q)[0];
      const AxiF& F = kin.F[q];
      Response resp;
      // A point whose elastic/plastic status has already flipped back and forth
      // in this step after the first iterations is held plastic.
      const UpdateMode mode = flips_[base + q] >= 2 ? UpdateMode::keep_plastic : UpdateMode::automatic;
      if (!std::isfinite(kin.F_bar[q][0]) ||
          !material_->update(kin.F_bar[q], hist_old_[base + q], hist_new_[base + q], resp, mode)) {
        res.material_ok = false;
        break;
      }
      {
        const char pl = resp.plastic ? 1 : 0;
        if (pl != plastic_[base + q]) {
          ++res.plastic_changes;
          if (newton_iteration_ >= 4 && flips_[base + q] < 255) ++flips_[base + q];
        }
        plastic_[base + q] = pl;
        res.n_plastic += pl;
      }
      double P[5], A[5][5], AJ[5] = {0, 0, 0, 0, 0};
      if (small_strain) {  // P = sigma on the 5-block
        const int map[5] = {Trr, Trz, Trz, Tzz, Ttt};
        for (int a = 0; a < 5; ++a) {
          P[a] = resp.tau[map[a]];
          for (int b = 0; b < 5; ++b) A[a][b] = resp.dtau_dF[map[a]][b];
        }
      } else {
        first_piola(F, kin.J_bar, fbar, resp, P, A, AJ);
      }
      const double w = kin.weight[q];
      dissipation_ += hist_new_[base + q].dissipation * w;
      for (unsigned int i = 0; i < dpc; ++i) {
        const Tensor<1, 2> g = fv.shape_grad(i, q);
        auto& d = dF[i];
        if (comp[i] == 0) d = {{g[0], g[1], 0.0, 0.0, fv.shape_value(i, q) / R}};
        else d = {{0.0, 0.0, g[0], g[1], 0.0}};
      }
      for (unsigned int i = 0; i < dpc; ++i) {
        const auto& di = dF[i];
        double fi = 0.0, Ad[5] = {0, 0, 0, 0, 0}, bi = 0.0;
        for (int a = 0; a < 5; ++a) {
          if (di[a] == 0.0) continue;
          fi += P[a] * di[a];
          bi += AJ[a] * di[a];
          for (int b = 0; b < 5; ++b) Ad[b] += di[a] * A[a][b];
        }
        f_cell(i) += fi * w;
        b_i[i] += bi * w;
        for (unsigned int j = 0; j < dpc; ++j) {
          const auto& dj = dF[j];
          double kij = 0.0;
          for (int b = 0; b < 5; ++b) kij += Ad[b] * dj[b];
          Kc(i, j) += kij * w;
        }
      }
    }
    if (!res.material_ok) break;
    if (fbar)
      for (unsigned int i = 0; i < dpc; ++i)
        for (unsigned int j = 0; j < dpc; ++j) Kc(i, j) += b_i[i] * g_j[j];
    for (unsigned int i = 0; i < dpc; ++i) {
      rc(i) -= f_cell(i);
      if (loaded_z_dof_[dofs[i]]) F_reaction_ -= f_cell(i);
    }

    // contact with the rigid plane z = 0 on the arc (boundary id 2)
    for_each_contact_face(cell, ffv, u_, fvals, [&](unsigned int f) {
      const double eps_n = prm_.contact.penalty * E / cell->face(f)->diameter();
      // Tangential penalty softer than the normal one: the elastic slip in
      // stick, mu p / eps_T ~ mu (p / E) l_face / tangential_penalty, is
      // still far below the element size, and a moderate eps_T keeps Newton
      // from two-cycling between stick (stiffness eps_T) and slip (none).
      const double eps_t = prm_.contact.tangential_penalty * E / cell->face(f)->diameter();
      const CohesiveLaw bond = cohesive_law(eps_n);
      const double n_factor = bond_kinematics().opening_per_gap;
      const bool mixed = tangential_bond();
      const MixedModeCohesiveLaw mixed_law = mixed ? mixed_mode_law(eps_n) : MixedModeCohesiveLaw{};
      for (unsigned int q = 0; q < qf.size(); ++q) {
        const Point<2> X = ffv.quadrature_point(q);
        const std::size_t idx = (cell->active_cell_index() * GeometryInfo<2>::faces_per_cell + f) * n_face_q + q;
        const double gap = X[1] + fvals[q][1];
        const double x_r = X[0] + fvals[q][0];
        const double w = two_pi * X[0] * ffv.JxW(q);
        const bool bonded = bond_ratio_[idx] > 0.0;
        BondState bs;
        ContactState s;
        // mixed-mode bond (tangential bond on the plate): the traction vector
        // (t_r, p) on the granule and its 2x2 tangent (mixed_bonded_contact)
        const bool mixed_point = bonded && mixed;
        MixedBondedContact mc;
        const MixedBondResponse& mb = mc.bond;
        if (mixed_point) {
          // Delta_s = x_r - x_r at bonding: the relative slip against the rigid plate
          mc = mixed_bonded_contact(gap, x_r - bond_xr_[idx], eps_n, mixed_law, bond_ratio_[idx],
                                    damage_accepted_[idx], bond_frozen_, bond_gap_[idx], n_factor);
          s = mc.normal;
          damage_[idx] = mb.damage;
          bs.broken = mb.broken;
          bs.softening = mb.softening;
        } else {
          s = bonded ? bonded_contact(gap, eps_n, bond, bond_ratio_[idx], kappa_accepted_[idx], bond_frozen_, bs,
                                      bond_gap_[idx], n_factor)
                     : penalty_contact(gap, eps_n);
        }
        if (bonded) {
          if (!mixed) kappa_[idx] = bs.kappa;
          bond_area_total_ += bond_ratio_[idx] * w;
          if (!bs.broken) {
            bond_area_intact_ += bond_ratio_[idx] * w;
            ++n_intact_bonds_;
            bond_overshoot_ = std::max(bond_overshoot_, mixed ? mb.overshoot
                                                              : (n_factor * (gap - bond_gap_[idx]) -
                                                                 std::max(kappa_accepted_[idx], bond.delta_0())) /
                                                                    bond.delta_f());
          }
        }
        const char now = s.active ? 1 : 0;
        if (now != active_[idx]) ++res.contact_changes;
        active_[idx] = now;
        if (!s.active) continue;
        ++res.n_active;
        F_contact_ += s.pressure * w;
        max_penetration_ = std::max(max_penetration_, -s.gap);
        // Friction from the second step in contact on: a point that touches
        // within this step is anchored where it is at the end of the step
        // (no tangential traction in its first step; the standard choice for
        // a node-to-rigid-surface penalty, error of order one step's slip).
        // An intact bond on the plate: the tangential bond holds the point
        // (no friction besides it); without one, friction acts where the
        // bonded point is pressed (p > 0), not in tension.
        FrictionState fr;
        anchor_[idx] = x_r;
        const bool bond_intact = bonded && !bs.broken;
        if (mu > 0.0 && active_accepted_[idx] && !(bond_intact && (mixed || !(s.pressure > 0.0)))) {
          fr = coulomb_friction(x_r, anchor_accepted_[idx], s, eps_n, eps_t, mu);
          anchor_[idx] = fr.anchor;
          if (fr.slip) ++res.n_slip;
        }
        // an intact mixed-mode bond: its traction vector and 2x2 block; a
        // broken one is the penalty contact (with friction) below
        const bool mixed_assembly = mixed_point && !bs.broken;
        contact_samples_.push_back({idx, X[0], x_r, s.pressure, mixed_assembly ? mc.traction : fr.traction, fr.slip,
                                    bond_intact,
                                    bond_intact && (mixed ? mb.softening : bs.kappa > bond.delta_0()),
                                    bonded ? x_r - bond_xr_[idx] : 0.0});
        if (mixed_assembly) {  // K = -d r / d u, r += (t_r, p) phi
          for (unsigned int i = 0; i < dpc; ++i) {
            const double phi_i = ffv.shape_value(i, q);
            rc(i) += (comp[i] == 1 ? s.pressure : mc.traction) * phi_i * w;
            for (unsigned int j = 0; j < dpc; ++j)
              Kc(i, j) -= mc.D[comp[i]][comp[j]] * phi_i * ffv.shape_value(j, q) * w;
          }
          continue;
        }
        for (unsigned int i = 0; i < dpc; ++i) {
          const double phi_i = ffv.shape_value(i, q);
          if (comp[i] == 1) {
            rc(i) += s.pressure * phi_i * w;
            for (unsigned int j = 0; j < dpc; ++j)
              if (comp[j] == 1) Kc(i, j) += s.stiffness * phi_i * ffv.shape_value(j, q) * w;
          } else if (fr.traction != 0.0 || fr.d_traction_d_ur != 0.0 || fr.d_traction_d_uz != 0.0) {
            rc(i) += fr.traction * phi_i * w;
            for (unsigned int j = 0; j < dpc; ++j)  // K = -d r / d u
              Kc(i, j) -= (comp[j] == 0 ? fr.d_traction_d_ur : fr.d_traction_d_uz) * phi_i * ffv.shape_value(j, q) * w;
          }
        }
      }
    });
    cons.distribute_local_to_global(Kc, rc, dofs, K_, rhs_);
    constraints_hom_.distribute_local_to_global(rc, dofs, residual_hom_);
  }
  K_.compress(VectorOperation::add);
  rhs_.compress(VectorOperation::add);
  res.residual_norm = residual_hom_.l2_norm();
  return res;
}

bool AxisymmetricSolver::solve_at(double h) {
  h_trial_ = h;
  u_ = u_accepted_;
  active_ = active_accepted_;
  std::fill(flips_.begin(), flips_.end(), 0);
  newton_iteration_ = 0;
  make_constraints(-0.5 * (h - h_accepted_));
  residual_history_.clear();
  const double R = prm_.geometry.radius;
  const double tol = prm_.loading.residual_tolerance;
  double du_norm = 0.0;
  char line[200];
  log("     it   |r|/F_scale     |du|/R   d_act  active  slip  ls  d_pl  plastic\n");
  // Predictor: the last accepted increment scaled to this step (it satisfies
  // the new boundary values exactly), if loading continues in the same
  // direction; otherwise the tangent predictor (first iteration solved with
  // the inhomogeneous boundary increment).
  const double dh = h - h_accepted_;
  bool extrapolated = false;
  if (prm_.extrapolate && dh_last_ != 0.0 && dh * dh_last_ > 0.0 && du_last_.size() == u_.size()) {
    u_.add(dh / dh_last_, du_last_);
    extrapolated = true;
  }
  AssemblyResult ar = assemble(!extrapolated);
  if (extrapolated && !ar.material_ok) {  // fall back to the tangent predictor
    u_ = u_accepted_;
    active_ = active_accepted_;
    extrapolated = false;
    ar = assemble(true);
  }
  unsigned int ls_cuts = 0;
  Vector<double> du(dof_.n_dofs()), u_old(dof_.n_dofs());
  for (unsigned int it = 0; it <= prm_.loading.max_newton_iterations; ++it) {
    if (!ar.material_ok) {
      log("      material update failed (return map / inverted element)\n");
      return false;
    }
    const double rel = ar.residual_norm / force_scale();
    if (!std::isfinite(rel)) return false;
    if (it > 0) {
      residual_history_.push_back(rel);
      std::snprintf(line, sizeof line, "    %3u  %11.3e  %11.3e  %5u  %6u  %4u  %2u  %4u  %7u\n", it, rel, du_norm / R,
                    ar.contact_changes, ar.n_active, ar.n_slip, ls_cuts, ar.plastic_changes, ar.n_plastic);
      log(line);
      if (std::getenv("GREENBODY_FEM_DIAGNOSTICS") && it >= 12) {
        std::vector<Point<2>> sp(dof_.n_dofs());
        DoFTools::map_dofs_to_support_points(mapping_, dof_, sp);
        unsigned int imax = 0;
        for (unsigned int i = 0; i < residual_hom_.size(); ++i)
          if (std::abs(residual_hom_[i]) > std::abs(residual_hom_[imax])) imax = i;
        std::printf("        max residual dof %u at (%.4e, %.4e)/R = %.3e (comp %u)\n", imax, sp[imax][0] / R,
                    sp[imax][1] / R, residual_hom_[imax] / force_scale(), imax % 2);
      }
      if (ar.contact_changes == 0 && (rel <= tol || (du_norm <= 1e-13 * R && rel <= 1e-6))) {
        last_iterations_ = it;
        return true;
      }
    }
    if (it == prm_.loading.max_newton_iterations) break;
    newton_iteration_ = it + 1;
    try {
      SolverControl sc(1, 0.0);
      PETScWrappers::SparseDirectMUMPS direct(sc, MPI_COMM_WORLD);
      direct.solve(K_, du_petsc_, rhs_);
    } catch (const std::exception& e) {
      log(std::string("      linear solve failed: ") + e.what() + "\n");
      return false;
    }
    for (unsigned int i = 0; i < du.size(); ++i) du[i] = du_petsc_[i];
    const bool inhom = it == 0 && !extrapolated;
    (inhom ? constraints_inhom_ : constraints_hom_).distribute(du);
    du_norm = du.l2_norm();
    if (!std::isfinite(du_norm)) return false;
    u_old = u_;
    // Backtracking line search on the residual norm (not on the first
    // iteration, which carries the prescribed boundary increment, and not
    // near convergence, where it would only fight round-off).
    const bool search = prm_.line_search && !inhom && rel > 1e3 * tol;
    const double r_prev = ar.residual_norm;
    double alpha = 1.0;
    ls_cuts = 0;
    const std::vector<char> active_before = active_;
    for (;;) {
      u_ = u_old;
      u_.add(alpha, du);
      active_ = active_before;
      ar = assemble(false);
      if (!search || ls_cuts >= 5) break;
      if (ar.material_ok && ar.residual_norm < (1.0 - 1e-4 * alpha) * r_prev) break;
      alpha *= 0.5;
      ++ls_cuts;
    }
    du_norm *= alpha;
  }
  log("      Newton did not converge\n");
  return false;
}

void AxisymmetricSolver::accept() {
  du_last_ = u_;
  du_last_ -= u_accepted_;
  dh_last_ = h_trial_ - h_accepted_;
  u_accepted_ = u_;
  hist_old_ = hist_new_;
  active_accepted_ = active_;
  anchor_accepted_ = anchor_;
  kappa_accepted_ = kappa_;
  damage_accepted_ = damage_;
  h_previous_ = h_accepted_;
  F_contact_previous_ = F_contact_acc_;
  h_accepted_ = h_trial_;
  F_contact_acc_ = F_contact_;
  F_max_run_ = std::max({F_max_run_, std::abs(F_contact_), std::abs(F_reaction_)});
  for (const auto& c : contact_samples_)  // the converged state's samples
    if (c.bonded) summary_.max_bond_slip = std::max(summary_.max_bond_slip, std::abs(c.bond_slip));
}

void AxisymmetricSolver::reject() {
  u_ = u_accepted_;
  active_ = active_accepted_;
}

AxisymmetricSolver::BondKinematics AxisymmetricSolver::bond_kinematics() const {
  if (prm_.contact.kind == "plate") return {1.0, true};
  return {2.0, false};  // granule_pair
}

// k0 = eps_N / opening per gap: dt/dg = eps_N, the bond is as stiff as the
// penalty contact it continues (fem/contact.h)
CohesiveLaw AxisymmetricSolver::cohesive_law(double eps_n) const {
  return CohesiveLaw{prm_.bond.strength_Pa, prm_.bond.separation_energy_J_m2,
                     eps_n / bond_kinematics().opening_per_gap};
}

// G_IIc = 0 (unset): the mode II energy is G_b, a mode-independent
// toughness (B-K then gives G_c = G_b at every mix).
MixedModeCohesiveLaw AxisymmetricSolver::mixed_mode_law(double eps_n) const {
  const auto& b = prm_.bond;
  const CohesiveLaw normal = cohesive_law(eps_n);
  MixedModeCohesiveLaw m;
  m.normal_strength = b.strength_Pa;
  m.shear_strength = b.tangential_strength_Pa;
  m.normal_energy = b.separation_energy_J_m2;
  m.shear_energy = b.tangential_separation_energy_J_m2 > 0.0 ? b.tangential_separation_energy_J_m2
                                                             : b.separation_energy_J_m2;
  m.k0 = normal.k0;
  return m;
}

void AxisymmetricSolver::check_bond_laws(double eps_n) const {
  if (tangential_bond()) {  // the same condition at every mode mix
    const MixedModeCohesiveLaw m = mixed_mode_law(eps_n);
    for (int k = 0; k <= 100; ++k)
      if (m.lambda_f(k / 100.0) < 2.0 * m.lambda_0(k / 100.0))
        throw SolverError("greenbody-fem: keys 'bond.separation_energy_J_m2', "
                          "'bond.tangential_separation_energy_J_m2': the mixed-mode separation energy "
                          "G_c(B = " + std::to_string(k / 100.0) + ") = " +
                          std::to_string(m.fracture_energy(k / 100.0)) +
                          " J/m^2 is below k0 lambda_0^2 for the bond stiffness k0 = " + std::to_string(m.k0) +
                          " Pa/m of this mesh (the softening would be steeper than the elastic rise); raise "
                          "them, lower the strengths or raise contact.penalty");
  }
  const CohesiveLaw law = cohesive_law(eps_n);
  if (law.delta_f() < 2.0 * law.delta_0())
    throw SolverError("greenbody-fem: key 'bond.separation_energy_J_m2': G_b = " +
                      std::to_string(law.separation_energy) + " J/m^2 is below sigma_b^2 / k0 = " +
                      std::to_string(law.strength * law.strength / law.k0) +
                      " J/m^2 for the bond stiffness k0 = " + std::to_string(law.k0) +
                      " Pa/m of this mesh (contact.penalty E / l_face per opening of the gap; the softening would "
                      "be steeper than the elastic rise); raise it, lower bond.strength_Pa or raise contact.penalty");
}

void AxisymmetricSolver::form_bonds() {
  const QGauss<1> qf(n_face_q);
  FEFaceValues<2> ffv(mapping_, fe_, qf,
                      update_values | update_gradients | update_quadrature_points | update_JxW_values |
                          update_normal_vectors);
  std::vector<Vector<double>> vals(qf.size(), Vector<double>(2));
  std::vector<std::vector<Tensor<1, 2>>> grads(qf.size(), std::vector<Tensor<1, 2>>(2));
  const double E = 9.0 * material_->bulk_modulus() * material_->shear_modulus() /
                   (3.0 * material_->bulk_modulus() + material_->shear_modulus());
  // The bonded area is the contact area at h_max, pi a^2 with a the
  // interpolated zero of the gap (the contact radius reported): the mesh must
  // not decide it. Every point inside a is bonded, the edge face's points by
  // the fraction of their share of the face inside a (bonded_fractions), which
  // weights their cohesive traction; points of the edge face not penetrating
  // at h_max bond stress-free at their gap (bonded_contact, gap_at_bonding).
  u_ = u_accepted_;
  const double a = contact_radius();
  std::vector<double> s_q(qf.size()), w_q(qf.size()), r_q(qf.size());
  for (unsigned int q = 0; q < qf.size(); ++q) {
    s_q[q] = qf.point(q)[0];
    w_q[q] = qf.weight(q);
  }
  double area = 0.0;
  for (const auto& cell : dof_.active_cell_iterators())
    for_each_contact_face(cell, ffv, u_accepted_, vals, [&](unsigned int f) {
      for (unsigned int q = 0; q < qf.size(); ++q) r_q[q] = ffv.quadrature_point(q)[0] + vals[q][0];
      // faces well outside a: none of their share is inside (and the linear
      // extrapolation of r to their ends must not hand them a sliver)
      if (*std::min_element(r_q.begin(), r_q.end()) > a + 0.5 * cell->face(f)->diameter()) return;
      const std::vector<double> fraction = bonded_fractions(s_q, w_q, r_q, a);
      ffv.get_function_gradients(u_accepted_, grads);
      // a face that bonds nothing is not checked (its penalty is not used by a bond)
      if (std::none_of(fraction.begin(), fraction.end(), [](double x) { return x > 0.0; })) return;
      const double eps_n = prm_.contact.penalty * E / cell->face(f)->diameter();
      check_bond_laws(eps_n);
      for (unsigned int q = 0; q < qf.size(); ++q) {
        const std::size_t idx = (cell->active_cell_index() * GeometryInfo<2>::faces_per_cell + f) * n_face_q + q;
        if (!(fraction[q] > 0.0)) continue;
        // deformed / reference area of the surface element: hoop stretch
        // x_r / X_r times the stretch of the meridian tangent T
        const Point<2> X = ffv.quadrature_point(q);
        const Tensor<1, 2> n = ffv.normal_vector(q);
        const Tensor<1, 2> T({-n[1], n[0]});
        Tensor<1, 2> t = T;
        for (unsigned int i = 0; i < 2; ++i) t[i] += grads[q][i] * T;
        bond_ratio_[idx] = fraction[q] * (X[0] + vals[q][0]) / X[0] * t.norm();
        bond_gap_[idx] = std::max(0.0, X[1] + vals[q][1]);
        bond_xr_[idx] = X[0] + vals[q][0];
        kappa_[idx] = kappa_accepted_[idx] = 0.0;
        damage_[idx] = damage_accepted_[idx] = 0.0;
        area += bond_ratio_[idx] * two_pi * X[0] * ffv.JxW(q);
      }
    });
  bond_area_total_ = bond_area_intact_ = area;
  summary_.bonded_radius = std::sqrt(area / M_PI);
}

double AxisymmetricSolver::contact_radius() const {
  std::vector<std::tuple<double, double, double>> samples;  // angle, r, gap
  const QIterated<1> qs(QTrapezoid<1>(), 12);
  FEFaceValues<2> ffv(mapping_, fe_, qs, update_values | update_quadrature_points);
  std::vector<Vector<double>> vals(qs.size(), Vector<double>(2));
  const double R = prm_.geometry.radius;
  for (const auto& cell : dof_.active_cell_iterators())
    for_each_contact_face(cell, ffv, u_, vals, [&](unsigned int) {
      for (unsigned int q = 0; q < qs.size(); ++q) {
        const Point<2> X = ffv.quadrature_point(q);
        samples.emplace_back(std::atan2(X[0], R - X[1]), X[0] + vals[q][0], X[1] + vals[q][1]);
      }
    });
  std::sort(samples.begin(), samples.end());
  std::vector<std::pair<double, double>> rg;
  rg.reserve(samples.size());
  for (const auto& s : samples) rg.emplace_back(std::get<1>(s), std::get<2>(s));
  return fem::contact_radius(rg);
}

double AxisymmetricSolver::deformed_radius_at(double z_ref) const {
  Vector<double> v(2);
  const Point<2> X(prm_.geometry.radius, z_ref);
  VectorTools::point_value(mapping_, dof_, u_, X, v);
  return X[0] + v[0];
}

}  // namespace greenbody::fem

namespace greenbody::fem {
double AxisymmetricSolver::tangent_fd_error(double amplitude, double step) {
  const unsigned int n = dof_.n_dofs();
  Vector<double> v(n);
  unsigned long long seed = 12345;
  for (unsigned int i = 0; i < n; ++i) {
    seed = seed * 6364136223846793005ULL + 1442695040888963407ULL;
    v[i] = static_cast<double>(seed >> 11) / 9007199254740992.0 - 0.5;
  }
  make_constraints(0.0);
  // No Newton-step state may leak into the evaluations: a point whose status
  // flips between them would otherwise be held plastic (flips_, see assemble).
  std::fill(flips_.begin(), flips_.end(), 0);
  newton_iteration_ = 0;
  constraints_hom_.set_zero(v);
  Vector<double> vd = v;  // conforming direction: hanging dofs follow their masters
  constraints_hom_.distribute(vd);
  const Vector<double> u0 = u_accepted_;
  u_ = u0;
  u_.add(amplitude, vd);
  constraints_hom_.distribute(u_);
  const Vector<double> ubase = u_;
  assemble(false);
  PETScWrappers::MPI::Vector vp(complete_index_set(n), MPI_COMM_WORLD), Kv(vp);
  for (unsigned int i = 0; i < n; ++i) vp[i] = v[i];
  vp.compress(VectorOperation::insert);
  K_.vmult(Kv, vp);
  u_ = ubase;
  u_.add(step, vd);
  assemble(false);
  const Vector<double> rp = residual_hom_;
  u_ = ubase;
  u_.add(-step, vd);
  assemble(false);
  const Vector<double> rm = residual_hom_;
  double err = 0.0, scale = 0.0;
  for (unsigned int i = 0; i < n; ++i) {
    if (constraints_hom_.is_constrained(i)) continue;
    const double fd = -(rp[i] - rm[i]) / (2.0 * step);  // residual = f_ext - f_int
    err = std::max(err, std::abs(fd - Kv[i]));
    scale = std::max(scale, std::abs(Kv[i]));
  }
  u_ = u0;
  active_ = active_accepted_;
  return err / scale;
}
}  // namespace greenbody::fem
