#pragma once
/// @file section_mesh.hpp
/// Cross-section shapes (plain data) and their meshes of quadratic (6-node) triangles, for the
/// finite-element section analysis of section_analysis.hpp.
///
/// Frame: the section frame (eta, zeta) of CONVENTIONS.md and geometry.hpp, origin on the
/// elastic axis, seen from the tip (counter-clockwise = from +eta toward +zeta). Units: metres.
/// The shapes below are centred on the origin unless stated (polygons: as given).
///
/// Meshing is done here, without an external library (docs/section.md says why): mapped
/// (structured) meshes for the circle, hollow circle, rectangle, box and NACA airfoil, and a
/// Delaunay triangulation of boundary points plus an interior triangular lattice for general
/// polygons with holes. Curved boundaries (circles, airfoils) get their mid-side nodes on the
/// exact curve (isoparametric elements).
#include <array>
#include <string>
#include <variant>
#include <vector>

#include <Eigen/Core>

namespace beamsense {

/// Solid circle of diameter `diameter` [m] centred on the origin.
struct CircleShape {
  double diameter = 0.0;
};

/// Hollow circle (tube): outer and inner diameters [m], 0 <= inner < outer, centred on the origin.
struct HollowCircleShape {
  double outer_diameter = 0.0;
  double inner_diameter = 0.0;
};

/// Solid rectangle centred on the origin: `width` along eta, `thickness` along zeta [m]
/// (the same description as RectangleSection).
struct RectangleShape {
  double width = 0.0;
  double thickness = 0.0;
};

/// Thin- or thick-walled box (hollow rectangle) centred on the origin. Outer `width` along eta,
/// outer `height` along zeta; `side_wall` is the thickness of the two walls at eta = +-width/2,
/// `flange_wall` of the two at zeta = +-height/2 [m]. Requires 0 < 2 side_wall < width and
/// 0 < 2 flange_wall < height.
struct BoxShape {
  double width = 0.0;
  double height = 0.0;
  double side_wall = 0.0;
  double flange_wall = 0.0;
};

/// Solid NACA 4- or 5-digit airfoil (closed trailing edge), as NacaSection: chord along eta with
/// the leading edge toward +eta, the origin (elastic axis) at `elastic_axis` x chord from the
/// leading edge. Its surface comes from NacaSection::on_surface (geometry.cpp).
struct NacaShape {
  std::string code;
  double chord = 0.0;
  double elastic_axis = 0.25;
};

/// General closed polygon in the section frame [m]: an outer boundary and optional holes, each
/// a list of vertices (either orientation; the closing vertex need not be repeated). The
/// boundary must be simple (no self-intersection), holes strictly inside the outer boundary and
/// disjoint from each other.
struct PolygonShape {
  std::vector<Eigen::Vector2d> outer;
  std::vector<std::vector<Eigen::Vector2d>> holes;
};

/// Any of the cross-section descriptions above.
using SectionShape =
    std::variant<CircleShape, HollowCircleShape, RectangleShape, BoxShape, NacaShape, PolygonShape>;

/// Mesh controls.
struct MeshOptions {
  /// Target element edge length [m] (corner to corner); 0 = default_mesh_size(shape). The
  /// mapped meshes always put at least `min_layers` elements through a wall or thickness.
  double size = 0.0;
  /// Least number of element layers through a wall (box, hollow circle, airfoil thickness).
  int min_layers = 2;
  /// The largest mesh made: a shape whose estimated element count (2 area / size^2 plus the
  /// wall layers along the boundary, or two per polygon vertex) exceeds it is refused before
  /// meshing, so that a tiny `mesh_size` or a huge polygon cannot exhaust memory or time.
  /// Near the limit, a 96720-element rectangle was meshed and analysed in 2.9 s with a 318 MB
  /// peak for the whole process (docs/section.md, "Limits").
  int max_elements = 100000;
};

/// A mesh of 6-node triangles. Node order per element: corners 0, 1, 2 counter-clockwise, then
/// the mid-side nodes 3 (edge 0-1), 4 (edge 1-2), 5 (edge 2-0).
struct SectionMesh {
  Eigen::Matrix2Xd nodes;                    ///< 2 x n node coordinates (eta, zeta) [m]
  std::vector<std::array<int, 6>> elements;  ///< node indices
  /// Boundary edges (corner, corner, mid-side node), each once, with the domain on the left
  /// (outer boundary counter-clockwise, holes clockwise).
  std::vector<std::array<int, 3>> boundary_edges;
  /// Area of the meshed domain by its isoparametric geometry [m^2].
  double area() const;
  /// Smallest ratio over the elements of (area of the straight corner triangle) to (that of an
  /// equilateral triangle of the same longest edge): 1 = equilateral, -> 0 = degenerate.
  double min_quality() const;
};

/// Meshes a shape. @throws InputError for an invalid shape (non-positive or non-finite sizes,
/// an inner diameter >= the outer, box walls too thick, zero-area, self-intersecting or
/// degenerate polygons, holes not strictly inside the outer boundary, overlapping holes, an
/// unknown NACA code) or a non-positive / non-finite mesh size.
SectionMesh mesh_section(const SectionShape& shape, const MeshOptions& options = {});

/// The default target element size of `shape` (used when MeshOptions::size is 0) [m].
double default_mesh_size(const SectionShape& shape);

/// Checks a polygon as mesh_section does. @throws InputError naming the offending vertex/edge.
void validate_polygon(const PolygonShape& polygon);

}  // namespace beamsense
