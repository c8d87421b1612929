#include "fem/mesh.h"

#include <deal.II/grid/grid_generator.h>
#include <deal.II/grid/grid_tools.h>
#include <deal.II/grid/manifold_lib.h>
#include <deal.II/grid/tria_accessor.h>
#include <deal.II/grid/tria_iterator.h>

#include <cmath>
#include <limits>

#include "common/errors.h"

namespace greenbody::fem {

using namespace dealii;

// The named levels form one nested h-sequence for mesh-convergence studies
// (issue 3, item 5): `coarse` is the base mesh (2 global refinements of the
// 3-cell quarter disk, one local level on the cells within 0.75 R of the pole,
// i.e. the contact and plastic zone up to h/R = 0.5, a ~ 0.6 R), and each finer
// level refines that base globally once more, so it halves the element size
// everywhere: the discretisation error then falls as C h^p and the observed
// order p = log2(|F_1 - F_0| / |F_2 - F_1|) is meaningful (Roache 1998,
// "Verification and Validation in Computational Science and Engineering").
// Earlier levels mixed global and local steps (non-nested in the contact zone),
// which made F(h/R = 0.3) non-monotonic (bench/fem_pair/README.md).
RefinementLevel refinement_level(const std::string& name) {
  if (name == "uniform") return {4, 0, 0};  // no local refinement (diagnostics)
  static const char* const sequence[] = {"coarse", "medium", "fine", "very_fine", "ultra_fine"};
  for (unsigned int k = 0; k < 5; ++k)
    if (name == sequence[k]) return {2, 1, k};
  throw io::InputError("geometry.refinement: unknown level '" + name +
                       "' (choose coarse, medium, fine, very_fine, ultra_fine; or uniform)");
}

namespace {

void refine_near_pole(Triangulation<2>& tria, double zone) {
  const Point<2> pole(0.0, 0.0);
  for (auto& cell : tria.active_cell_iterators()) {
    double dmin = std::numeric_limits<double>::max();
    for (unsigned int v = 0; v < cell->n_vertices(); ++v)
      dmin = std::min(dmin, cell->vertex(v).distance(pole));
    if (dmin < zone) cell->set_refine_flag();
  }
  tria.execute_coarsening_and_refinement();
}

// Calls label(face, centre) on every boundary face of the coarse mesh: the
// boundary ids (and manifolds) are set from where the face lies.
template <class Label>
void label_boundary_faces(Triangulation<2>& tria, const Label& label) {
  for (auto& cell : tria.active_cell_iterators())
    for (unsigned int fi = 0; fi < cell->n_faces(); ++fi) {
      auto face = cell->face(fi);
      if (face->at_boundary()) label(face, face->center());
    }
}

void make_quarter_disk(const MeshSpec& s, Triangulation<2>& tria) {
  const double R = s.radius;
  const double c = 1.0 / std::sqrt(2.0);
  const double f = 0.5, fd = 0.6;
  std::vector<Point<2>> v = {
      Point<2>(0.0, R),                        // 0 centre C
      Point<2>(0.0, 0.0),                      // 1 pole P
      Point<2>(R, R),                          // 2 equator edge E
      Point<2>(R * c, R - R * c),              // 3 arc midpoint M
      Point<2>(0.0, R - f * R),                // 4 A on axis
      Point<2>(f * R, R),                      // 5 B on equator
      Point<2>(fd * R * c, R - fd * R * c)};   // 6 D inner corner
  // deal.II requires every line shared by two coarse cells to be seen with
  // the same direction from both (lexicographic vertex order: lines v0-v2,
  // v1-v3, v0-v1, v2-v3). The previous order {D M B E} of the equator-arc
  // cell ran the interface D-M opposite to the axis-arc cell's M-D; release
  // builds of deal.II do not check this, and refinement then attached the
  // wrong children of line D-M to the cells on either side (collapsed and
  // overlapping cells, detJ/mean down to -2.1 near (0.64, 0.5) R after three
  // refinement levels, independently of the manifolds; tests/fem/test_mesh.cpp).
  std::vector<CellData<2>> cells(3);
  cells[0].vertices = {4, 6, 0, 5};  // inner square A D C B: lines A-C, D-B, A-D, C-B
  cells[1].vertices = {1, 3, 4, 6};  // axis-arc     P M A D: lines P-A, M-D, P-M, A-D
  cells[2].vertices = {3, 2, 6, 5};  // equator-arc  M E D B: lines M-D, E-B, M-E, D-B
  // Guard against future edits of the table above: orders the lines
  // consistently (verified a no-op for the table as it stands).
  GridTools::consistently_order_cells(cells);
  tria.create_triangulation(v, cells, SubCellData());

  const Point<2> centre(0.0, R);
  tria.set_all_manifold_ids(1);
  label_boundary_faces(tria, [&](auto& face, const Point<2>& m) {
    if (std::abs(m[0]) < 1e-12 * R) face->set_boundary_id(0);
    else if (std::abs(m[1] - R) < 1e-12 * R) face->set_boundary_id(1);
    else {
      face->set_boundary_id(2);
      face->set_manifold_id(0);
    }
  });
  tria.set_manifold(0, PolarManifold<2>(centre));
  TransfiniteInterpolationManifold<2> tfi;
  tfi.initialize(tria);
  tria.set_manifold(1, tfi);

  const RefinementLevel lev = refinement_level(s.refinement);
  tria.refine_global(lev.global);
  double zone = 0.75 * R;
  for (unsigned int k = 0; k < lev.contact_zone; ++k, zone *= 0.6) refine_near_pole(tria, zone);
  // the finer levels refine the base mesh as a whole (nested, h halved everywhere)
  tria.refine_global(lev.halvings);
  for (unsigned int k = 0; k < s.pole_refinements; ++k) refine_near_pole(tria, s.pole_zone_over_R * R);
}

void make_cylinder(const MeshSpec& s, Triangulation<2>& tria) {
  const double R = s.radius, H2 = 0.5 * s.cylinder_height;
  GridGenerator::subdivided_hyper_rectangle(tria, {2, 2}, Point<2>(0, 0), Point<2>(R, H2), false);
  label_boundary_faces(tria, [&](auto& face, const Point<2>& m) {
    if (std::abs(m[0]) < 1e-12 * R) face->set_boundary_id(0);
    else if (std::abs(m[1] - H2) < 1e-12 * H2) face->set_boundary_id(1);
    else if (std::abs(m[1]) < 1e-12 * H2) face->set_boundary_id(3);
    else face->set_boundary_id(4);
  });
  const RefinementLevel lev = refinement_level(s.refinement);
  tria.refine_global(lev.global + lev.halvings > 3 ? 1 : 0);  // fine and finer, uniform
}

}  // namespace

void make_mesh(const MeshSpec& spec, Triangulation<2>& tria) {
  if (!(spec.radius > 0.0)) throw io::InputError("geometry.radius_m must be > 0");
  if (spec.geometry == "quarter_disk") make_quarter_disk(spec, tria);
  else if (spec.geometry == "cylinder") make_cylinder(spec, tria);
  else throw io::InputError("geometry.mesh: unknown geometry '" + spec.geometry + "' (quarter_disk | cylinder)");
}

double min_contact_face_length(const Triangulation<2>& tria) {
  double hmin = 0.0;
  for (const auto& cell : tria.active_cell_iterators())
    for (unsigned int fi = 0; fi < cell->n_faces(); ++fi)
      if (cell->face(fi)->at_boundary() && cell->face(fi)->boundary_id() == 2) {
        const double d = cell->face(fi)->diameter();
        hmin = (hmin == 0.0) ? d : std::min(hmin, d);
      }
  return hmin;
}

}  // namespace greenbody::fem
