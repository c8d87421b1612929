#include "fem/output.h"

#include <deal.II/base/data_out_base.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/fe/mapping_q_eulerian.h>
#include <deal.II/numerics/data_out.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <unistd.h>

#include "common/atomic_file.h"
#include "common/errors.h"
#include "common/json.h"
#include "common/version.h"
#include "fem/contact.h"
#include "fem/contact_faces.h"
#include "fem/kinematics.h"
#include "fem/material/deshpande_fleck.h"

namespace greenbody::fem {

using namespace dealii;

namespace {
// Every fem output goes through the project's one atomic writer (temporary
// name beside the target, fsync, rename).
void write_file_atomically(const std::string& path, const std::string& content) {
  io::write_file_atomically(path, content);
}
}  // namespace

void write_curve_csv(const std::string& path, const std::vector<CurvePoint>& curve) {
  std::ostringstream s;
  s << "h_m,F_N,a_m,phase,plastic_dissipation_J,bonded_radius_m\n";
  s.precision(10);
  for (const auto& c : curve) s << c.h << ',' << c.F << ',' << c.a << ',' << c.phase << ',' << c.dissipation << ',' << c.bonded_radius << '\n';
  write_file_atomically(path, s.str());
}

namespace {
// The columns of granule_stress.csv, also the keys of summary.json's blocks.
const char* const kGranuleStressKeys[] = {
    "h_m", "F_N", "volume_m3", "height_m", "sigma1_max_Pa", "sigma1_r_m", "sigma1_z_m", "sigma_rr_mean_Pa",
    "sigma_tt_mean_Pa", "sigma_zz_mean_Pa", "love_weber_zz_Pa", "love_weber_xx_Pa"};
std::vector<double> granule_stress_values(const GranuleStress& g) {
  return {g.h,       g.F,       g.volume,  g.height,  g.sigma1_max,    g.sigma1_r,     g.sigma1_z,
          g.mean_rr, g.mean_tt, g.mean_zz, g.love_weber_zz, g.love_weber_xx};
}
void json_block(std::ostringstream& s, const char* name, const GranuleStress& g, const char* end) {
  s << "  \"" << name << "\": {\"phase\": \"" << g.phase << "\"";
  const auto v = granule_stress_values(g);
  for (std::size_t i = 0; i < v.size(); ++i) s << ", \"" << kGranuleStressKeys[i] << "\": " << v[i];
  s << '}' << end;
}
}  // namespace

void write_granule_stress_csv(const std::string& path, const std::vector<GranuleStress>& rows) {
  std::ostringstream s;
  s.precision(10);
  for (const char* k : kGranuleStressKeys) s << k << ',';
  s << "phase\n";
  for (const auto& g : rows) {
    for (double v : granule_stress_values(g)) s << v << ',';
    s << g.phase << '\n';
  }
  write_file_atomically(path, s.str());
}

void write_summary_json(const std::string& path, const Parameters& p, const RunSummary& r,
                        const std::vector<GranuleStress>& stress) {
  std::ostringstream s;
  s.precision(10);
  s << "{\n"
    << "  \"tool\": \"greenbody-fem\",\n"
    << "  \"version\": " << io::json_quote(greenbody::version) << ",\n"
    << "  \"git_revision\": " << io::json_quote(greenbody::git_revision) << ",\n"
    << "  \"case_sha256\": " << io::json_quote(p.output.case_sha256) << ",\n"
    << "  \"radius_m\": " << p.geometry.radius << ",\n"
    << "  \"material_model\": \"" << p.material.model << "\",\n"
    << "  \"refinement\": \"" << p.geometry.refinement << "\",\n"
    << "  \"h_max_m\": " << r.h_max << ",\n"
    << "  \"F_max_N\": " << r.F_max << ",\n"
    << "  \"a_max_m\": " << r.a_max << ",\n"
    << "  \"residual_approach_m\": " << r.h_residual << ",\n"
    << "  \"max_penetration_m\": " << r.max_penetration << ",\n"
    << "  \"max_penetration_over_a\": " << r.max_penetration_over_a << ",\n"
    << "  \"steps\": " << r.steps << ",\n"
    << "  \"newton_iterations\": " << r.newton_iterations << ",\n"
    << "  \"cutbacks\": " << r.cutbacks << ",\n"
    << "  \"release_solves\": " << r.release_solves << ",\n"
    << "  \"n_dofs\": " << r.n_dofs << ",\n"
    << "  \"n_cells\": " << r.n_cells << ",\n"
    << "  \"pull_off_force_N\": " << r.pull_off_force << ",\n"          // bond (issue 4 part 1)
    << "  \"work_of_separation_J\": " << r.work_of_separation << ",\n"
    << "  \"bonded_radius_m\": " << r.bonded_radius << ",\n"
    // largest |x_r - x_r at bonding| of an intact bonded point: on the plate
    // the slip the tangential bond resists; on a pair the slide of the bonded
    // surface along the mirror plane (alike for both granules, no relative
    // slip); 0 without a bond
    << "  \"max_bond_slip_m\": " << r.max_bond_slip << ",\n"
    << "  \"wall_time_s\": " << r.wall_time_s;
  if (!stress.empty()) {
    // Fracture quantities (issue 4 part 4): at the largest force of the run
    // (the state a measured fracture force is related to) and at the step
    // with the largest principal stress.
    const auto by_F = std::max_element(stress.begin(), stress.end(),
                                       [](const GranuleStress& a, const GranuleStress& b) { return a.F < b.F; });
    const auto by_s1 = std::max_element(stress.begin(), stress.end(), [](const GranuleStress& a, const GranuleStress& b) {
      return a.sigma1_max < b.sigma1_max;
    });
    s << ",\n";
    json_block(s, "granule_stress_at_F_max", *by_F, ",\n");
    json_block(s, "granule_stress_at_sigma1_max", *by_s1, "");
  }
  s << "\n}\n";
  write_file_atomically(path, s.str());
}

Vector<double> vtu_point_displacement(const Mapping<2>& mapping, const DoFHandler<2>& dof, const Vector<double>& u) {
  // MappingQEulerian places a support point at X_Q1 + shift, X_Q1 its
  // position under the bilinear map of the cell's vertices (deal.II 9.4
  // mapping_q_eulerian.cc: the FEValues it evaluates the shift with have no
  // mapping, so the default MappingQ1): a Q2 edge midpoint on the arc then
  // sits on the chord, l^2 / (8 R) inside the sphere. Adding X_mapping - X_Q1
  // at every support point (zero at the vertices, so those stay bit-identical)
  // puts the VTU points at X + u on the geometry the solver integrates on
  // (its MappingQ(2) with the arc and transfinite manifolds of fem/mesh.h).
  const FiniteElement<2>& fe = dof.get_fe();
  const Quadrature<2> support(fe.get_unit_support_points());
  const MappingQ<2> chords(1);
  FEValues<2> on_geometry(mapping, fe, support, update_quadrature_points);
  FEValues<2> on_chords(chords, fe, support, update_quadrature_points);
  Vector<double> shift(u);
  std::vector<types::global_dof_index> dofs(fe.n_dofs_per_cell());
  std::vector<bool> done(dof.n_dofs(), false);
  for (const auto& cell : dof.active_cell_iterators()) {
    on_geometry.reinit(cell);
    on_chords.reinit(cell);
    cell->get_dof_indices(dofs);
    for (unsigned int i = 0; i < dofs.size(); ++i) {
      if (done[dofs[i]]) continue;  // a shared dof: the same point from either cell
      done[dofs[i]] = true;
      const unsigned int k = fe.system_to_component_index(i).first;
      shift[dofs[i]] += on_geometry.quadrature_point(i)[k] - on_chords.quadrature_point(i)[k];
    }
  }
  return shift;
}

void AxisymmetricSolver::write_vtu(const std::string& dir, unsigned int index, double h) {
  const unsigned int nc = tria_.n_active_cells();
  Vector<double> s_rr(nc), s_zz(nc), s_tt(nc), s_rz(nc), s_vm(nc), s_1(nc), eps_p(nc), p_c(nc), density(nc);
  // The porous model's current relative density of the granule material (D0 exp(-ln J_p)).
  const auto* porous = dynamic_cast<const DeshpandeFleck*>(material_.get());
  const QGauss<2> qc(3);
  FEValues<2> fv(mapping_, fe_, qc, update_values | update_gradients | update_quadrature_points | update_JxW_values);
  const QGauss<1> qf(4);
  FEFaceValues<2> ffv(mapping_, fe_, qf, update_values | update_quadrature_points);
  std::vector<Vector<double>> fvals(qf.size(), Vector<double>(2));
  CellKinematics kin;
  const double E = 9.0 * material_->bulk_modulus() * material_->shear_modulus() /
                   (3.0 * material_->bulk_modulus() + material_->shear_modulus());
  for (const auto& cell : dof_.active_cell_iterators()) {
    const unsigned int c = cell->active_cell_index();
    fv.reinit(cell);
    cell_kinematics(fv, u_, prm_.fbar && !material_->small_strain(), kin);
    for (unsigned int q = 0; q < qc.size(); ++q) {
      const AxiF& F = kin.F_bar[q];
      const double J = det_axi(F);
      History tmp;
      Response r;
      material_->update(F, hist_old_[c * qc.size() + q], tmp, r);
      const double w = 1.0 / qc.size();
      const double sr = r.tau[Trr] / J, sz = r.tau[Tzz] / J, st = r.tau[Ttt] / J, srz = r.tau[Trz] / J;
      s_rr[c] += w * sr;
      s_zz[c] += w * sz;
      s_tt[c] += w * st;
      s_rz[c] += w * srz;
      s_1[c] += w * max_principal_stress(sr, srz, sz, st);
      s_vm[c] += w * std::sqrt(0.5 * ((sr - sz) * (sr - sz) + (sz - st) * (sz - st) + (st - sr) * (st - sr)) +
                               3.0 * srz * srz);
      eps_p[c] += w * hist_old_[c * qc.size() + q].eps_p;
      if (porous) density[c] += w * porous->relative_density(hist_old_[c * qc.size() + q]);
    }
    for_each_contact_face(cell, ffv, u_, fvals, [&](unsigned int f) {
      const double eps_n = prm_.contact.penalty * E / cell->face(f)->diameter();
      for (unsigned int q = 0; q < qf.size(); ++q)
        p_c[c] = std::max(p_c[c], penalty_contact(ffv.quadrature_point(q)[1] + fvals[q][1], eps_n).pressure);
    });
  }
  const Vector<double> shift = vtu_point_displacement(mapping_, dof_, u_);
  MappingQEulerian<2, Vector<double>> moved(2, dof_, shift);
  DataOut<2> out;
  out.attach_dof_handler(dof_);
  std::vector<DataComponentInterpretation::DataComponentInterpretation> interp(
      2, DataComponentInterpretation::component_is_part_of_vector);
  out.add_data_vector(u_, std::vector<std::string>{"displacement_m", "displacement_m"},
                      DataOut<2>::type_dof_data, interp);
  out.add_data_vector(s_rr, "sigma_rr_Pa");
  out.add_data_vector(s_zz, "sigma_zz_Pa");
  out.add_data_vector(s_tt, "sigma_tt_Pa");
  out.add_data_vector(s_rz, "sigma_rz_Pa");
  out.add_data_vector(s_vm, "von_mises_Pa");
  out.add_data_vector(s_1, "max_principal_stress_Pa");
  out.add_data_vector(eps_p, "equivalent_plastic_strain");
  out.add_data_vector(p_c, "contact_pressure_nominal_Pa");
  if (porous) out.add_data_vector(density, "relative_density");
  out.build_patches(moved, 2, DataOut<2>::curved_inner_cells);
  char name[64];
  std::snprintf(name, sizeof name, "solution-%04u.vtu", index);
  std::ostringstream vtu;
  out.write_vtu(vtu);
  write_file_atomically(dir + "/" + name, vtu.str());
  vtu_records_.emplace_back(h / prm_.geometry.radius, name);
  std::ostringstream pvd;
  DataOutBase::write_pvd_record(pvd, vtu_records_);
  write_file_atomically(dir + "/solution.pvd", pvd.str());
}

}  // namespace greenbody::fem
