// VTU geometry (fem/output.cpp vtu_point_displacement): the points of the VTU
// are X + u on the solver's curved geometry. A Q2 edge midpoint on the arc
// must lie on the sphere, not on the chord (l^2 / (8 R) inside it, ~1e-3 R on
// `coarse`), and the vertices must be exactly those of the plain
// MappingQEulerian of u (the VTU stays byte-compatible there). The displacement
// is a linear field (rigid translation + stretch), which the Q2 element
// interpolates exactly, so the deformed arc is known in closed form: every
// point X of the sphere |X - c| = R goes to X + u(X).
#include <gtest/gtest.h>

#include <deal.II/base/function.h>
#include <deal.II/base/quadrature_lib.h>
#include <deal.II/dofs/dof_handler.h>
#include <deal.II/fe/fe_q.h>
#include <deal.II/fe/fe_system.h>
#include <deal.II/fe/fe_values.h>
#include <deal.II/fe/mapping_q.h>
#include <deal.II/fe/mapping_q_eulerian.h>
#include <deal.II/grid/tria.h>
#include <deal.II/lac/vector.h>
#include <deal.II/numerics/data_out.h>
#include <deal.II/numerics/vector_tools.h>

#include <algorithm>
#include <cmath>
#include <cstdio>

#include "fem/mesh.h"
#include "fem/output.h"

using namespace greenbody::fem;
using namespace dealii;

namespace {

constexpr double kR = 50e-6;
constexpr unsigned int kArc = 2;  // boundary id of the arc (fem/mesh.h)

// u = (alpha r, -delta + beta z): linear, so exact in Q2.
class LinearDisplacement : public Function<2> {
 public:
  LinearDisplacement() : Function<2>(2) {}
  double value(const Point<2>& p, unsigned int c) const override {
    return c == 0 ? 0.02 * p[0] : -0.05 * kR - 0.03 * p[1];
  }
};

struct GranuleMesh {
  Triangulation<2> tria;
  FESystem<2> fe{FE_Q<2>(2), 2};
  DoFHandler<2> dof;
  MappingQ<2> mapping{2};  // the solver's mapping
  Vector<double> u;
  GranuleMesh() {
    MeshSpec spec;
    spec.radius = kR;
    spec.refinement = "coarse";
    make_mesh(spec, tria);
    dof.reinit(tria);
    dof.distribute_dofs(fe);
    u.reinit(dof.n_dofs());
    VectorTools::interpolate(mapping, dof, LinearDisplacement(), u);
  }
};

// Distance / R of x from the deformed sphere {X + u(X) : |X - c| = R}: for the
// linear u, X = (x_r / 1.02, (x_z + 0.05 R) / 0.97).
double off_deformed_sphere(const Point<2>& x) {
  const double Xr = x[0] / 1.02, Xz = (x[1] + 0.05 * kR) / 0.97;
  return std::abs(std::hypot(Xr, Xz - kR) - kR) / kR;
}

}  // namespace

TEST(Output, VtuPointsOfTheArcLieOnTheDeformedSphere) {
  GranuleMesh s;
  const Vector<double> shift = vtu_point_displacement(s.mapping, s.dof, s.u);
  const MappingQEulerian<2, Vector<double>> moved(2, s.dof, shift), chords(2, s.dof, s.u);
  // The three support points (vertices and midpoint) of each arc edge, in
  // double precision through the mapping the VTU is built with.
  const QGaussLobatto<1> edge(3);
  FEFaceValues<2> fv(moved, s.fe, edge, update_quadrature_points), fv_old(chords, s.fe, edge, update_quadrature_points);
  double worst = 0.0, worst_old = 0.0;
  unsigned int n_faces = 0;
  for (const auto& cell : s.dof.active_cell_iterators())
    for (unsigned int f = 0; f < GeometryInfo<2>::faces_per_cell; ++f)
      if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == kArc) {
        ++n_faces;
        fv.reinit(cell, f);
        fv_old.reinit(cell, f);
        for (unsigned int q = 0; q < edge.size(); ++q) {
          worst = std::max(worst, off_deformed_sphere(fv.quadrature_point(q)));
          worst_old = std::max(worst_old, off_deformed_sphere(fv_old.quadrature_point(q)));
        }
      }
  std::printf("  %u arc edges: largest distance from the deformed sphere / R = %.2e (straight-edge reference: %.2e)\n",
              n_faces, worst, worst_old);
  ASSERT_GT(n_faces, 4u);
  EXPECT_LT(worst, 1e-9);
  // The straight-edge reference (u alone) misses the sphere by ~l^2 / (8 R):
  // the check above would catch it.
  EXPECT_GT(worst_old, 1e-4);

  // The VTU patches themselves (single precision, so to 1e-6 R): the edge
  // midpoints of the arc on the deformed sphere, every corner exactly where
  // the plain MappingQEulerian of u puts it (vertices unchanged).
  DataOut<2> out, out_old;
  for (DataOut<2>* o : {&out, &out_old}) {
    o->attach_dof_handler(s.dof);
    o->add_data_vector(s.u, "displacement_m");
  }
  out.build_patches(moved, 2, DataOut<2>::curved_inner_cells);
  out_old.build_patches(chords, 2, DataOut<2>::curved_inner_cells);
  const auto& patches = out.get_patches();
  const auto& patches_old = out_old.get_patches();
  ASSERT_EQ(patches.size(), s.tria.n_active_cells());
  ASSERT_EQ(patches_old.size(), patches.size());
  // Point (i, j) of a patch with 2 subdivisions is column i + 3 j of its data;
  // the coordinates are its last two rows. Midpoint of face f (deal.II order
  // x = 0, x = 1, y = 0, y = 1):
  const unsigned int face_midpoint[4] = {3, 5, 1, 7};
  const unsigned int corner[4] = {0, 2, 6, 8};
  double worst_patch = 0.0, worst_corner = 0.0;
  unsigned int n_mid = 0, k = 0;
  for (const auto& cell : s.dof.active_cell_iterators()) {
    const auto& p = patches[k];
    const auto& p_old = patches_old[k];
    ++k;
    ASSERT_TRUE(p.points_are_available);
    const auto row = p.data.n_rows() - 2;
    auto point = [&](const auto& patch, unsigned int i) { return Point<2>(patch.data(row, i), patch.data(row + 1, i)); };
    for (unsigned int v = 0; v < 4; ++v) {
      EXPECT_EQ(p.vertices[v], p_old.vertices[v]);
      EXPECT_EQ(point(p, corner[v]), point(p_old, corner[v]));
      worst_corner = std::max(worst_corner, (point(p, corner[v]) - p.vertices[v]).norm() / kR);
    }
    for (unsigned int f = 0; f < 4; ++f)
      if (cell->face(f)->at_boundary() && cell->face(f)->boundary_id() == kArc) {
        ++n_mid;
        worst_patch = std::max(worst_patch, off_deformed_sphere(point(p, face_midpoint[f])));
      }
  }
  std::printf("  VTU patches (single precision): arc edge midpoints off the deformed sphere by %.2e R at most\n",
              worst_patch);
  EXPECT_LT(worst_corner, 1e-6);  // the patch layout assumed above
  EXPECT_EQ(n_mid, n_faces);
  EXPECT_LT(worst_patch, 1e-6);
}
