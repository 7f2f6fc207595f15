#include <gmsh.h>

#include <omp.h>
#include <unistd.h>
#include <catch2/catch.hpp>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <numbers>

#include "rans/gmsh_io.hpp"
#include "rans/structured_meshes.hpp"
#include "support/box_mesh.hpp"
#include "support/scratch_directory.hpp"

namespace fs = std::filesystem;
using Catch::Matchers::Contains;
using Catch::Matchers::WithinAbs;
using Catch::Matchers::WithinRel;

namespace {

// A 4 x 4 square around a circle of radius 0.5 (gmsh built-in kernel), meshed in 2D with the
// given names on the outer square and the circle, written in MSH `version`.
void write_cylinder_mesh(const fs::path& file, double version, const std::string& outer,
                         const std::string& inner, bool name_inner = true) {
  rans::GmshSession session;
  gmsh::model::add("cylinder");
  namespace geo = gmsh::model::geo;
  const double h = 0.25;
  const int p1 = geo::addPoint(-2, -2, 0, h), p2 = geo::addPoint(2, -2, 0, h);
  const int p3 = geo::addPoint(2, 2, 0, h), p4 = geo::addPoint(-2, 2, 0, h);
  const int l1 = geo::addLine(p1, p2), l2 = geo::addLine(p2, p3), l3 = geo::addLine(p3, p4),
            l4 = geo::addLine(p4, p1);
  const int c = geo::addPoint(0, 0, 0, h);
  const int q1 = geo::addPoint(0.5, 0, 0, 0.05), q2 = geo::addPoint(0, 0.5, 0, 0.05);
  const int q3 = geo::addPoint(-0.5, 0, 0, 0.05), q4 = geo::addPoint(0, -0.5, 0, 0.05);
  const int a1 = geo::addCircleArc(q1, c, q2), a2 = geo::addCircleArc(q2, c, q3);
  const int a3 = geo::addCircleArc(q3, c, q4), a4 = geo::addCircleArc(q4, c, q1);
  const int outer_loop = geo::addCurveLoop({l1, l2, l3, l4});
  const int inner_loop = geo::addCurveLoop({a1, a2, a3, a4});
  geo::addPlaneSurface({outer_loop, inner_loop});
  geo::synchronize();
  const int g1 = gmsh::model::addPhysicalGroup(1, {l1, l2, l3, l4});
  gmsh::model::setPhysicalName(1, g1, outer);
  if (name_inner) {
    const int g2 = gmsh::model::addPhysicalGroup(1, {a1, a2, a3, a4});
    gmsh::model::setPhysicalName(1, g2, inner);
  }
  const int s = gmsh::model::addPhysicalGroup(2, {1});
  gmsh::model::setPhysicalName(2, s, "fluid");
  gmsh::model::mesh::generate(2);
  gmsh::option::setNumber("Mesh.MshFileVersion", version);
  gmsh::write(file.string());
}

void write_box_3d(const fs::path& file) {
  rans::GmshSession session;
  gmsh::model::add("box");
  gmsh::model::occ::addBox(0, 0, 0, 1, 1, 1);
  gmsh::model::occ::synchronize();
  gmsh::option::setNumber("Mesh.MeshSizeMax", 0.5);
  gmsh::model::mesh::generate(3);
  gmsh::write(file.string());
}

std::string mesh_error(const fs::path& file) {
  try {
    rans::read_gmsh(file);
  } catch (const rans::MeshError& e) {
    CHECK(std::string(e.what()).find('\n') == std::string::npos);
    CHECK_THAT(e.what(), Contains(file.filename().string()));
    return e.what();
  }
  FAIL("the mesh was read but should not have been");
  return {};
}

// Sum over the faces of a cell of n * length (outward): zero for a closed cell.
void check_closed_cells(const rans::Mesh& m) {
  std::vector<double> sx(m.cell_count(), 0.0), sy(m.cell_count(), 0.0);
  for (int f = 0; f < m.face_count(); ++f) {
    const double ax = m.face_nx()[f] * m.face_length()[f], ay = m.face_ny()[f] * m.face_length()[f];
    sx[m.face_left()[f]] += ax;
    sy[m.face_left()[f]] += ay;
    if (m.face_right()[f] >= 0) {
      sx[m.face_right()[f]] -= ax;
      sy[m.face_right()[f]] -= ay;
    }
  }
  double worst = 0.0;
  for (int c = 0; c < m.cell_count(); ++c)
    worst = std::max({worst, std::abs(sx[c]), std::abs(sy[c])});
  CHECK(worst < 1e-13);
}

}  // namespace

TEST_CASE("A structured box mesh has closed cells, outward normals and the right area") {
  for (bool triangles : {false, true}) {
    const auto m = support::box_mesh(8, 5, triangles, 0.3, 0.0, 2.0, 0.0, 1.0);
    const auto s = m.statistics();
    CHECK_THAT(s.total_area, WithinRel(2.0, 1e-13));
    CHECK(s.cells == (triangles ? 80 : 40));
    CHECK(m.face_count() - m.interior_face_count() == 2 * (8 + 5));
    check_closed_cells(m);
    for (int f = 0; f < m.interior_face_count(); ++f) {
      const int l = m.face_left()[f], r = m.face_right()[f];
      const double dx = m.cell_x()[r] - m.cell_x()[l], dy = m.cell_y()[r] - m.cell_y()[l];
      CHECK(dx * m.face_nx()[f] + dy * m.face_ny()[f] > 0.0);
    }
    for (int f = m.interior_face_count(); f < m.face_count(); ++f) {
      REQUIRE(m.face_right()[f] == -1);
      REQUIRE(m.face_patch()[f] >= 0);
      const int l = m.face_left()[f];
      const double dx = m.face_x()[f] - m.cell_x()[l], dy = m.face_y()[f] - m.cell_y()[l];
      CHECK(dx * m.face_nx()[f] + dy * m.face_ny()[f] > 0.0);
    }
  }
}

TEST_CASE("An inverted or degenerate cell and an unnamed boundary edge are mesh errors") {
  rans::MeshDescription d;
  d.source = "two-cells";
  d.node_x = {0, 1, 1, 0, 2, 2};
  d.node_y = {0, 0, 1, 1, 0, 1};
  d.cells = {{0, 1, 2, 3}, {1, 5, 4, -1}};  // the second turns clockwise
  d.patches = {{"farfield", rans::PatchKind::farfield}};
  CHECK_THROWS_WITH(rans::Mesh::build(d), Contains("inverted"));
  d.cells = {{0, 1, 2, 3}, {1, 4, 1, -1}};
  CHECK_THROWS_WITH(rans::Mesh::build(d), Contains("zero area"));
  d.cells = {{0, 1, 2, 3}};
  d.boundary_edges = {{0, 1}, {1, 2}, {2, 3}};  // edge 3-0 has no patch
  d.boundary_patch = {0, 0, 0};
  CHECK_THROWS_WITH(rans::Mesh::build(d), Contains("belongs to no physical curve"));
}

TEST_CASE("gmsh meshes in format 2.2 and 4.1 read into the same finite-volume mesh") {
  const support::ScratchDirectory dir("mesh-formats");
  write_cylinder_mesh(dir / "v22.msh", 2.2, "farfield", "wall");
  write_cylinder_mesh(dir / "v41.msh", 4.1, "farfield", "wall");
  const auto a = rans::read_gmsh(dir / "v22.msh");
  const auto b = rans::read_gmsh(dir / "v41.msh");
  CHECK(a.cell_count() == b.cell_count());
  CHECK(a.face_count() == b.face_count());
  CHECK(a.patches().size() == 2);
  check_closed_cells(a);
  check_closed_cells(b);
  // Area: the square less the inscribed polygon of the circle (r = 0.5, about 63 edges of 0.05).
  const int wall_faces = static_cast<int>(std::count(a.face_patch().begin(), a.face_patch().end(),
                                                     *a.find_patch(rans::PatchKind::wall)));
  const double n = wall_faces;
  const double polygon = 0.5 * n * 0.25 * std::sin(2.0 * std::numbers::pi / n);
  CHECK_THAT(a.statistics().total_area, WithinRel(16.0 - polygon, 1e-12));
  CHECK_THAT(b.statistics().total_area, WithinRel(a.statistics().total_area, 1e-14));
}

TEST_CASE("Stretched boundary-layer cells are numbered consecutively along wall-normal lines") {
  // The line ordering makes ILU(0) solve along each line almost exactly; on the flat plate every
  // wall cell's cell above must follow or precede it, up to where the cells stop being stretched.
  rans::FlatPlateGeometry geometry;
  geometry.nx_front = 4;
  geometry.nx_plate = 28;
  geometry.ny = 24;
  const rans::Mesh mesh = rans::flat_plate_mesh(geometry);
  const auto& x = mesh.cell_x();
  const auto& y = mesh.cell_y();
  int wall_cells = 0, in_line = 0;
  for (int f = mesh.interior_face_count(); f < mesh.face_count(); ++f) {
    if (mesh.patches()[mesh.face_patch()[f]].kind != rans::PatchKind::wall) continue;
    const int c = mesh.face_left()[f];
    ++wall_cells;
    bool above = false;  // the columns have vertical sides: equal centroid x to round-off
    for (int other : {c - 1, c + 1}) {
      if (other < 0 || other >= mesh.cell_count()) continue;
      above = above || (std::abs(x[other] - x[c]) < 1e-12 && y[other] > y[c]);
    }
    in_line += above ? 1 : 0;
  }
  CHECK(wall_cells == geometry.nx_plate);
  CHECK(in_line == wall_cells);
}

TEST_CASE("Reading a gmsh mesh leaves OpenMP's thread count as it was") {
  // gmsh sets the thread count from its own option (1 by default) and the solver ran on one
  // thread after reading a mesh until the session restored it.
  const support::ScratchDirectory dir("mesh-threads");
  write_cylinder_mesh(dir / "mesh.msh", 4.1, "farfield", "wall");
  const int before = omp_get_max_threads();
  omp_set_num_threads(3);
  (void)rans::read_gmsh(dir / "mesh.msh");
  CHECK(omp_get_max_threads() == 3);
  omp_set_num_threads(before);
}

TEST_CASE("A gmsh mesh with unknown, missing or 3D content gets a one-line error") {
  const support::ScratchDirectory dir("mesh-bad");
  write_cylinder_mesh(dir / "inlet.msh", 4.1, "inlet", "wall");
  CHECK_THAT(mesh_error(dir / "inlet.msh"), Contains("'inlet'"));
  write_cylinder_mesh(dir / "nowall.msh", 4.1, "farfield", "", false);
  CHECK_THAT(mesh_error(dir / "nowall.msh"), Contains("no physical curve named wall"));
  write_box_3d(dir / "box.msh");
  CHECK_THAT(mesh_error(dir / "box.msh"), Contains("3D elements"));
  std::ofstream(dir / "garbage.msh") << "$MeshFormat\nthis is not a mesh\n";
  CHECK_THAT(mesh_error(dir / "garbage.msh"), Contains("garbage.msh"));
  CHECK_THAT(mesh_error(dir / "missing.msh"), Contains("no such mesh file"));
}
