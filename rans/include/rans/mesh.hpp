#pragma once
// The finite-volume view of a 2D mesh: cells, faces and their geometry in structure-of-arrays
// form, for face-based loops (and, later, a GPU port of the same layout). Built from any cell
// connectivity; gmsh files come in through gmsh_io.hpp. No flow physics here.

#include <array>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace rans {

/// What a boundary patch is, from its physical name: "wall", "farfield", "symmetry", optionally
/// followed by "_<label>" ("wall_canopy", "wall_capsule") to tell several apart.
enum class PatchKind { wall, farfield, symmetry };

std::string to_string(PatchKind kind);

struct Patch {
  std::string name;
  PatchKind kind = PatchKind::wall;
};

/// Bad mesh at the boundary of the program: the message names the file and the problem.
class MeshError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

/// Input to Mesh::build: nodes, cells (3 or 4 node ids, either orientation) and boundary edges
/// with the index of their patch.
struct MeshDescription {
  std::vector<double> node_x, node_y;
  std::vector<std::array<int, 4>> cells;  ///< node ids; the 4th is -1 for a triangle
  std::vector<long long> cell_tags;       ///< ids shown in messages (e.g. gmsh element tags)
  std::vector<std::array<int, 2>> boundary_edges;
  std::vector<int> boundary_patch;  ///< patch index of each boundary edge
  std::vector<Patch> patches;
  std::string source;  ///< file name for messages
};

/// Geometry statistics for reports and `pararom mesh`.
struct MeshStatistics {
  int cells = 0, triangles = 0, quadrilaterals = 0, faces = 0, boundary_faces = 0, nodes = 0;
  double total_area = 0.0, min_area = 0.0, max_area = 0.0;
  double max_aspect_ratio = 0.0;  ///< longest over shortest edge of a cell
  double min_angle_deg = 0.0;     ///< smallest interior angle of any cell
};

class Mesh {
 public:
  /// Checks and builds, renumbering the cells along lines through stretched cells and by reverse
  /// Cuthill-McKee over the lines (cell_source() maps back);
  /// throws MeshError on mixed orientation (inverted cells), degenerate cells,
  /// edges shared by more than two cells, boundary edges without a patch, or patches missing.
  static Mesh build(const MeshDescription& description);

  int cell_count() const { return static_cast<int>(cell_area_.size()); }
  int face_count() const { return static_cast<int>(face_left_.size()); }
  /// Faces [0, interior_face_count()) are interior; the rest lie on the boundary.
  int interior_face_count() const { return interior_faces_; }
  int node_count() const { return static_cast<int>(node_x_.size()); }

  // Cells: area, centroid, node list (counter-clockwise, CSR).
  const std::vector<double>& cell_area() const { return cell_area_; }
  const std::vector<double>& cell_x() const { return cell_x_; }
  const std::vector<double>& cell_y() const { return cell_y_; }
  const std::vector<int>& cell_node_offsets() const { return cell_node_offsets_; }
  const std::vector<int>& cell_nodes() const { return cell_nodes_; }
  /// The index in MeshDescription::cells of each cell (cells are renumbered for the solver).
  const std::vector<int>& cell_source() const { return cell_source_; }

  // Faces: the cell on the left and on the right (-1 on the boundary), the unit normal pointing
  // from left to right, the length and the midpoint; the patch of boundary faces (-1 inside).
  const std::vector<int>& face_left() const { return face_left_; }
  const std::vector<int>& face_right() const { return face_right_; }
  const std::vector<double>& face_nx() const { return face_nx_; }
  const std::vector<double>& face_ny() const { return face_ny_; }
  const std::vector<double>& face_length() const { return face_length_; }
  const std::vector<double>& face_x() const { return face_x_; }
  const std::vector<double>& face_y() const { return face_y_; }
  const std::vector<int>& face_patch() const { return face_patch_; }
  /// The faces of each cell (CSR: cell_faces()[cell_face_offsets()[c] ...]), for cell-parallel
  /// loops that gather from faces.
  const std::vector<int>& cell_face_offsets() const { return cell_face_offsets_; }
  const std::vector<int>& cell_faces() const { return cell_faces_; }
  const std::vector<std::array<int, 2>>& face_nodes() const { return face_nodes_; }

  const std::vector<double>& node_x() const { return node_x_; }
  const std::vector<double>& node_y() const { return node_y_; }
  const std::vector<Patch>& patches() const { return patches_; }
  /// Index of the first patch of this kind, if any.
  std::optional<int> find_patch(PatchKind kind) const;

  /// Moves the nodes (a moving or deforming mesh; the topology stays) and recomputes the cell
  /// and face geometry; throws MeshError when a cell becomes inverted or degenerate.
  void move_nodes(const std::vector<double>& x, const std::vector<double>& y);

  MeshStatistics statistics() const;
  /// Bytes held by the mesh's arrays (for memory reports).
  size_t memory_bytes() const;

 private:
  /// Cell areas and centroids, face normals, lengths and midpoints from the node positions;
  /// returns the first cell whose area is not positive, or -1.
  int compute_geometry();

  std::vector<double> node_x_, node_y_;
  std::vector<double> cell_area_, cell_x_, cell_y_;
  std::vector<int> cell_node_offsets_, cell_nodes_, cell_source_;
  std::vector<int> face_left_, face_right_, face_patch_;
  std::vector<int> cell_face_offsets_, cell_faces_;
  std::vector<double> face_nx_, face_ny_, face_length_, face_x_, face_y_;
  std::vector<std::array<int, 2>> face_nodes_;
  std::vector<Patch> patches_;
  int interior_faces_ = 0;
};

/// Distance from the point (px, py) to the segment a-b (wall distances, breathing weights).
double segment_distance(double px, double py, double ax, double ay, double bx, double by);

/// The signed area swept by a straight face whose ends move linearly from (a0, b0) to (a1, b1):
/// positive when the face moves out of the cell on its left (for which a -> b runs
/// counter-clockwise). Over a cell's faces these sum to the cell's change of area exactly (up to
/// round-off), which is the geometric conservation law of a moving mesh.
double swept_area(double ax0, double ay0, double bx0, double by0, double ax1, double ay1,
                  double bx1, double by1);

/// The kind named by a physical name, or empty when the name is none of the known ones.
std::optional<PatchKind> patch_kind_from_name(const std::string& name);

}  // namespace rans
