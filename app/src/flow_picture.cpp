#include "flow_picture.hpp"

#include <fmt/format.h>
#include <fmt/ostream.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>

namespace app {
namespace fs = std::filesystem;

std::optional<std::string> write_mach_picture(const fs::path& png, const rans::Discretisation& disc,
                                              const rans::FlowState& state,
                                              const std::string& title) {
  if (std::system("command -v gnuplot > /dev/null 2>&1") != 0) {
    return "no gnuplot on PATH (Debian package gnuplot-nox)";
  }
  const rans::Mesh& m = disc.mesh();
  // Window: the walls' bounding box, one body size ahead and to the sides, two behind.
  double x0 = std::numeric_limits<double>::infinity(), x1 = -x0, y0 = x0, y1 = -x0;
  for (int f = m.interior_face_count(); f < m.face_count(); ++f) {
    if (m.patches()[m.face_patch()[f]].kind != rans::PatchKind::wall) continue;
    for (int node : m.face_nodes()[f]) {
      x0 = std::min(x0, m.node_x()[node]);
      x1 = std::max(x1, m.node_x()[node]);
      y0 = std::min(y0, m.node_y()[node]);
      y1 = std::max(y1, m.node_y()[node]);
    }
  }
  if (!(x1 > x0)) return "no wall to frame";
  const double size = std::max(x1 - x0, y1 - y0);
  const double wx0 = x0 - size, wx1 = x1 + 2.0 * size;
  const double wy0 =
      std::max(y0 - 1.2 * size, *std::min_element(m.node_y().begin(), m.node_y().end()));
  const double wy1 = y1 + 1.2 * size;

  const fs::path data = png.string() + ".cells.tmp", walls = png.string() + ".walls.tmp",
                 script = png.string() + ".gp.tmp";
  {
    std::ofstream out(data);
    const auto& offsets = m.cell_node_offsets();
    for (int c = 0; c < m.cell_count(); ++c) {
      const double xc = m.cell_x()[c], yc = m.cell_y()[c];
      if (xc < wx0 - size || xc > wx1 + size || yc < wy0 - size || yc > wy1 + size) continue;
      const rans::Primitive w = disc.gas().primitive(state.at(c));
      const double mach = std::hypot(w.u, w.v) / disc.gas().sound_speed(w);
      for (int k = offsets[c]; k < offsets[c + 1]; ++k) {
        const int node = m.cell_nodes()[k];
        fmt::print(out, "{:.6g} {:.6g} {:.5g}\n", m.node_x()[node], m.node_y()[node], mach);
      }
      out << "\n\n";
    }
  }
  {
    std::ofstream out(walls);
    for (int f = m.interior_face_count(); f < m.face_count(); ++f) {
      if (m.patches()[m.face_patch()[f]].kind != rans::PatchKind::wall) continue;
      const auto [a, b] = m.face_nodes()[f];
      fmt::print(out, "{:.6g} {:.6g}\n{:.6g} {:.6g}\n\n", m.node_x()[a], m.node_y()[a],
                 m.node_x()[b], m.node_y()[b]);
    }
  }
  {
    std::ofstream out(script);
    fmt::print(out,
               "set terminal pngcairo noenhanced size 1400,900 font ',14'\n"
               "set output '{}'\n"
               "set title '{}'\n"
               "set size ratio -1\n"
               "set xrange [{}:{}]\nset yrange [{}:{}]\n"
               "set xlabel 'x (mesh units)'\nset ylabel 'y'\n"
               "set cblabel 'Mach number'\n"
               "set palette defined (0 '#30123b', 0.25 '#4686fb', 0.5 '#1be5b5', 0.75 '#fb8022', "
               "1 '#7a0403')\n"
               "set style fill solid 1.0 noborder\n"
               "plot '{}' using 1:2:3 with polygons fillcolor palette notitle, \\\n"
               "     '{}' using 1:2 with lines lc rgb 'black' lw 2 notitle\n",
               png.string(), title, wx0, wx1, wy0, wy1, data.string(), walls.string());
  }
  const int status =
      std::system(fmt::format("gnuplot '{}' > /dev/null 2>&1", script.string()).c_str());
  std::error_code ignored;
  fs::remove(data, ignored);
  fs::remove(walls, ignored);
  fs::remove(script, ignored);
  if (status != 0) return "gnuplot failed";
  return std::nullopt;
}

}  // namespace app
