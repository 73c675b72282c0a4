// Layer 5b: meshes for the CalculiX truth (fe_truth.hpp). Cross-sections are meshed with
// 8-node quadrilaterals (structured blocks for the circle, rectangle, tube and box, gmsh for
// NACA airfoils and polygons) and extruded along the span into 20-node hexahedra (C3D20 node order, ccx manual
// sec. 6.2.1 "Three-dimensional solid element C3D20"). Also: strains of a displacement field
// at a point and the tip load as nodal forces.
#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <map>
#include <numbers>
#include <sstream>
#include <string>

#include <Eigen/Dense>
#include <fmt/format.h>

#include "beamsense/core/error.hpp"
#include "beamsense/io/text.hpp"
#include "beamsense/io/process.hpp"
#include "beamsense/fe_truth/fe_truth.hpp"
#include "fe_shape.hpp"

namespace beamsense {
namespace {

using detail::kGauss3Points;
using detail::kGauss3Weights;

/// Calls f(x, w) at the 3 x 3 Gauss points of an 8-node quadrilateral with nodes `n`: the
/// point and its weight times the Jacobian determinant (negative for a clockwise quad).
template <class F>
void quad8_gauss_points(const std::array<Eigen::Vector2d, 8>& n, F&& f) {
  Eigen::Matrix<double, 8, 1> N;
  Eigen::Matrix<double, 8, 2> dN;
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      detail::quad8_shape(kGauss3Points[a], kGauss3Points[b], N, dN);
      Eigen::Vector2d x = Eigen::Vector2d::Zero();
      Eigen::Matrix2d J = Eigen::Matrix2d::Zero();
      for (int i = 0; i < 8; ++i) {
        x += N[i] * n[static_cast<std::size_t>(i)];
        J += n[static_cast<std::size_t>(i)] * dN.row(i);
      }
      f(x, kGauss3Weights[a] * kGauss3Weights[b] * J.determinant());
    }
}

/// Builds a section mesh block by block; nodes shared by blocks are merged by position.
class SectionBuilder {
 public:
  explicit SectionBuilder(double scale) : tolerance_(1e-9 * scale) {}

  /// A block mapped from (s, t) in [0, 1]^2 with ns x nt quadrilaterals.
  void block(int ns, int nt, const std::function<Eigen::Vector2d(double, double)>& map) {
    std::vector<std::vector<int>> id(static_cast<std::size_t>(2 * ns + 1), std::vector<int>(2 * nt + 1, -1));
    for (int i = 0; i <= 2 * ns; ++i)
      for (int j = 0; j <= 2 * nt; ++j)
        if (i % 2 == 0 || j % 2 == 0) id[i][j] = node(map(0.5 * i / ns, 0.5 * j / nt));
    for (int i = 0; i < ns; ++i)
      for (int j = 0; j < nt; ++j) {
        const int a = 2 * i, b = 2 * j;
        add_quad({id[a][b], id[a + 2][b], id[a + 2][b + 2], id[a][b + 2], id[a + 1][b], id[a + 2][b + 1],
                  id[a + 1][b + 2], id[a][b + 1]});
      }
  }

  /// Adds a quadrilateral, turning it counter-clockwise if it is not.
  void add_quad(std::array<int, 8> q) {
    if (signed_area(q) < 0.0) q = {q[0], q[3], q[2], q[1], q[7], q[6], q[5], q[4]};
    mesh_.quads.push_back(q);
  }

  int node(const Eigen::Vector2d& p) {
    const auto key = std::make_pair(std::llround(p.x() / tolerance_), std::llround(p.y() / tolerance_));
    const auto it = index_.find(key);
    if (it != index_.end()) return it->second;
    const int i = static_cast<int>(mesh_.nodes.size());
    mesh_.nodes.push_back(p);
    index_.emplace(key, i);
    return i;
  }

  QuadSectionMesh finish() {
    mesh_.corner.assign(mesh_.nodes.size(), false);
    for (const auto& q : mesh_.quads)
      for (int k = 0; k < 4; ++k) mesh_.corner[static_cast<std::size_t>(q[k])] = true;
    return std::move(mesh_);
  }

 private:
  double signed_area(const std::array<int, 8>& q) const {
    double a = 0.0;
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector2d& p = mesh_.nodes[static_cast<std::size_t>(q[k])];
      const Eigen::Vector2d& n = mesh_.nodes[static_cast<std::size_t>(q[(k + 1) % 4])];
      a += p.x() * n.y() - n.x() * p.y();
    }
    return 0.5 * a;
  }

  double tolerance_;
  QuadSectionMesh mesh_;
  std::map<std::pair<long long, long long>, int> index_;
};

void require_count(int value, int minimum, const char* what) {
  if (value < minimum)
    throw InputError(fmt::format("mesh: {} = {}: expected at least {}", what, value, minimum));
}

QuadSectionMesh mesh_rectangle(const RectangleSection& rect, const MeshSpec& spec) {
  require_count(spec.across_a, 1, "elements across the width");
  require_count(spec.across_b, 1, "elements through the thickness");
  const double a = 0.5 * rect.width(), b = 0.5 * rect.thickness();
  SectionBuilder builder(std::max(a, b));
  builder.block(spec.across_a, spec.across_b,
                [&](double s, double t) { return Eigen::Vector2d(-a + 2 * a * s, -b + 2 * b * t); });
  return builder.finish();
}

/// O-grid: a square core (corners at 0.45 R ... see below) with across_a/... elements per side
/// and four blocks between its sides and the circle, across_b layers each.
QuadSectionMesh mesh_circle(const CircleSection& circle, const MeshSpec& spec) {
  require_count(spec.across_a, 2, "elements per quarter circumference");
  require_count(spec.across_b, 1, "radial layers");
  const double R = 0.5 * circle.diameter();
  const double h = 0.42 * R;  // half side of the core square
  const int n = spec.across_a;
  SectionBuilder builder(R);
  builder.block(n, n, [&](double s, double t) { return Eigen::Vector2d(-h + 2 * h * s, -h + 2 * h * t); });
  for (int k = 0; k < 4; ++k) {
    const double c = std::cos(k * std::numbers::pi / 2), sn = std::sin(k * std::numbers::pi / 2);
    builder.block(n, spec.across_b, [&, c, sn](double s, double t) {
      // Block k = 0 faces +eta; the others are it rotated by k * 90 deg.
      const Eigen::Vector2d inner(h, -h + 2 * h * s);
      const double angle = -std::numbers::pi / 4 + s * std::numbers::pi / 2;
      const Eigen::Vector2d outer(R * std::cos(angle), R * std::sin(angle));
      const Eigen::Vector2d p = (1 - t) * inner + t * outer;
      return Eigen::Vector2d(c * p.x() - sn * p.y(), sn * p.x() + c * p.y());
    });
  }
  return builder.finish();
}

/// Annulus: four quarter blocks, across_a elements along each quarter, across_b through the wall.
QuadSectionMesh mesh_hollow_circle(const HollowCircleSection& tube, const MeshSpec& spec) {
  require_count(spec.across_a, 2, "elements per quarter circumference");
  require_count(spec.across_b, 1, "layers through the wall");
  const double R = 0.5 * tube.outer_diameter(), r = 0.5 * tube.inner_diameter();
  SectionBuilder builder(R);
  for (int k = 0; k < 4; ++k)
    builder.block(spec.across_a, spec.across_b, [&, k](double s, double t) {
      const double angle = (k - 0.5 + s) * std::numbers::pi / 2;
      const double radius = r + t * (R - r);
      return Eigen::Vector2d(radius * std::cos(angle), radius * std::sin(angle));
    });
  return builder.finish();
}

/// Closed box: the eight blocks of a 3 x 3 grid without its centre (four corners, two side
/// walls, two flanges); across_b elements through each wall, across_a along the longer inner
/// side (the other in proportion), so that blocks meet node to node.
QuadSectionMesh mesh_box(const BoxSection& box, const MeshSpec& spec) {
  require_count(spec.across_a, 1, "elements along the longer wall");
  require_count(spec.across_b, 1, "elements through each wall");
  const double W = box.width(), H = box.height(), ts = box.side_wall(), tf = box.flange_wall();
  const std::array<double, 4> eta{-W / 2, -W / 2 + ts, W / 2 - ts, W / 2};
  const std::array<double, 4> zeta{-H / 2, -H / 2 + tf, H / 2 - tf, H / 2};
  const double inner_w = W - 2 * ts, inner_h = H - 2 * tf, longer = std::max(inner_w, inner_h);
  const auto along = [&](double length) {
    return std::max(1, static_cast<int>(std::lround(spec.across_a * length / longer)));
  };
  const std::array<int, 3> n_eta{spec.across_b, along(inner_w), spec.across_b};
  const std::array<int, 3> n_zeta{spec.across_b, along(inner_h), spec.across_b};
  SectionBuilder builder(std::max(W, H));
  for (std::size_t i = 0; i < 3; ++i)
    for (std::size_t j = 0; j < 3; ++j) {
      if (i == 1 && j == 1) continue;  // the hollow
      builder.block(n_eta[i], n_zeta[j], [&, i, j](double s, double t) {
        return Eigen::Vector2d(eta[i] + s * (eta[i + 1] - eta[i]), zeta[j] + t * (zeta[j + 1] - zeta[j]));
      });
    }
  return builder.finish();
}

/// gmsh meshes the plane surface 1 of `geo` (its points, curves and `Plane Surface(1)`) into
/// second-order incomplete quadrilaterals (Recombine, Mesh.ElementOrder 2,
/// Mesh.SecondOrderIncomplete, Mesh.SubdivisionAlgorithm 1 = all quadrilaterals; gmsh
/// reference manual, "Mesh options"), written as MSH 2.2 ASCII ($Nodes, $Elements; element
/// type 16 = 8-node quadrangle) in `scratch`. `scale`: the section's size, for merging nodes.
QuadSectionMesh mesh_with_gmsh(std::string geo, double scale, const std::filesystem::path& scratch) {
  if (scratch.empty()) throw InputError("mesh: this section type is meshed by gmsh, which needs a scratch directory");
  std::filesystem::create_directories(scratch);
  geo += "Recombine Surface{1};\n";
  geo += "Mesh.RecombinationAlgorithm = 1;\nMesh.SubdivisionAlgorithm = 1;\nMesh.ElementOrder = 2;\n";
  geo += "Mesh.SecondOrderIncomplete = 1;\nMesh.MshFileVersion = 2.2;\n";
  const auto geo_path = scratch / "section.geo";
  const auto msh_path = scratch / "section.msh";
  const auto log_path = scratch / "gmsh.log";
  std::ofstream(geo_path) << geo;
  std::filesystem::remove(msh_path);
  const std::string cmd = fmt::format("cd {} && gmsh -2 section.geo -o section.msh -format msh2 > gmsh.log 2>&1",
                                      detail::shell_quote(scratch.string()));
  const int rc = detail::exit_status(std::system(cmd.c_str()));
  if (rc != 0 || !std::filesystem::exists(msh_path)) {
    std::string text = try_read_file(log_path).value_or("");
    if (text.size() > 2000) text = "..." + text.substr(text.size() - 2000);
    throw InputError(fmt::format("gmsh failed on {} (exit status {}; is the Debian package 'gmsh' installed?): {}",
                                 geo_path.string(), rc, text));
  }
  std::ifstream in(msh_path);
  std::string line;
  std::map<long, Eigen::Vector2d> nodes;
  std::vector<std::array<long, 8>> quads;
  const auto bad = [&](const std::string& what) {
    throw InputError(fmt::format("{}: {}; expected a gmsh MSH 2.2 ASCII mesh", msh_path.string(), what));
  };
  while (std::getline(in, line)) {
    if (line.rfind("$Nodes", 0) == 0) {
      long count = 0;
      if (!(in >> count)) bad("bad $Nodes count");
      for (long i = 0; i < count; ++i) {
        long id;
        double x, y, z;
        if (!(in >> id >> x >> y >> z)) bad("truncated $Nodes");
        nodes[id] = Eigen::Vector2d(x, y);
      }
    } else if (line.rfind("$Elements", 0) == 0) {
      long count = 0;
      if (!(in >> count)) bad("bad $Elements count");
      std::getline(in, line);
      for (long i = 0; i < count; ++i) {
        if (!std::getline(in, line)) bad("truncated $Elements");
        std::istringstream ls(line);
        long id, type, ntags;
        ls >> id >> type >> ntags;
        for (long k = 0; k < ntags; ++k) ls >> id;
        if (type == 16) {
          std::array<long, 8> q{};
          for (auto& v : q) ls >> v;
          if (!ls) bad("short 8-node quadrangle");
          quads.push_back(q);
        } else if (type == 2 || type == 9) {
          bad("gmsh left a triangle in the section mesh");
        }
      }
    }
  }
  if (quads.empty()) bad("no 8-node quadrangles");
  SectionBuilder builder(scale);
  std::map<long, int> index;
  for (const auto& [id, p] : nodes) index[id] = builder.node(p);
  for (const auto& q : quads) {
    std::array<int, 8> local{};
    for (int k = 0; k < 8; ++k) {
      const auto it = index.find(q[static_cast<std::size_t>(k)]);
      if (it == index.end()) bad(fmt::format("element node {} is not a node", q[static_cast<std::size_t>(k)]));
      local[static_cast<std::size_t>(k)] = it->second;
    }
    builder.add_quad(local);
  }
  QuadSectionMesh mesh = builder.finish();
  // Drop nodes no quad uses (gmsh's geometry points).
  std::vector<int> used(mesh.nodes.size(), -1);
  QuadSectionMesh out;
  for (auto& q : mesh.quads)
    for (int& v : q) {
      if (used[static_cast<std::size_t>(v)] < 0) {
        used[static_cast<std::size_t>(v)] = static_cast<int>(out.nodes.size());
        out.nodes.push_back(mesh.nodes[static_cast<std::size_t>(v)]);
        out.corner.push_back(mesh.corner[static_cast<std::size_t>(v)]);
      }
      v = used[static_cast<std::size_t>(v)];
    }
  out.quads = std::move(mesh.quads);
  return out;
}


/// NACA airfoil: gmsh meshes the outline, a closed spline through NacaSection::outline.
QuadSectionMesh mesh_naca(const NacaSection& naca, const MeshSpec& spec, const std::filesystem::path& scratch) {
  require_count(spec.across_a, 4, "elements along each surface");
  const auto outline = naca.outline(std::max(80, 4 * spec.across_a));
  const double size = 2.0 * naca.chord() / (2.0 * spec.across_a);  // subdivision halves it
  std::string geo = "// written by beamsense (fe_mesh.cpp)\n";
  for (std::size_t i = 0; i < outline.size(); ++i)
    geo += fmt::format("Point({}) = {{{:.17g}, {:.17g}, 0, {:.17g}}};\n", i + 1, outline[i].first,
                       outline[i].second, size);
  // Two splines meeting at the leading and trailing edge keep the sharp trailing edge.
  std::size_t te = 0, le = 0;
  for (std::size_t i = 0; i < outline.size(); ++i) {
    if (outline[i].first < outline[te].first) te = i;
    if (outline[i].first > outline[le].first) le = i;
  }
  auto spline = [&](std::size_t from, std::size_t to) {
    std::string s;
    for (std::size_t i = from;; i = (i + 1) % outline.size()) {
      s += (s.empty() ? "" : ", ") + std::to_string(i + 1);
      if (i == to) break;
    }
    return s;
  };
  geo += fmt::format("Spline(1) = {{{}}};\nSpline(2) = {{{}}};\n", spline(te, le), spline(le, te));
  geo += "Curve Loop(1) = {1, 2};\nPlane Surface(1) = {1};\n";
  return mesh_with_gmsh(geo, naca.chord(), scratch);
}

/// Polygon with holes: gmsh meshes the straight-sided loops (outer, then each hole), with
/// elements of about the polygon's largest extent / across_a.
QuadSectionMesh mesh_polygon(const PolygonSection& polygon, const MeshSpec& spec, const std::filesystem::path& scratch) {
  require_count(spec.across_a, 2, "elements across the polygon");
  double lo_y = 1e300, hi_y = -1e300, lo_z = 1e300, hi_z = -1e300;
  for (const auto& [y, z] : polygon.outer()) {
    lo_y = std::min(lo_y, y), hi_y = std::max(hi_y, y);
    lo_z = std::min(lo_z, z), hi_z = std::max(hi_z, z);
  }
  const double extent = std::max(hi_y - lo_y, hi_z - lo_z);
  const double size = 2.0 * extent / (2.0 * spec.across_a);  // subdivision halves it
  std::string geo = "// written by beamsense (fe_mesh.cpp)\n";
  int point = 0, line = 0;
  std::vector<int> loops;
  const auto add_loop = [&](PolygonSection::Loop loop) {
    // A loop written closed (last vertex = first) would give gmsh a zero-length line and
    // collapsed quads; the section analysis drops that vertex too (section_mesh.cpp clean_loop).
    if (loop.size() >= 2 && loop.front() == loop.back()) loop.pop_back();
    const int first_point = point + 1, first_line = line + 1;
    for (const auto& [y, z] : loop) geo += fmt::format("Point({}) = {{{:.17g}, {:.17g}, 0, {:.17g}}};\n", ++point, y, z, size);
    const int n = static_cast<int>(loop.size());
    std::string ids;
    for (int i = 0; i < n; ++i) {
      geo += fmt::format("Line({}) = {{{}, {}}};\n", ++line, first_point + i, first_point + (i + 1) % n);
      ids += (i ? ", " : "") + std::to_string(first_line + i);
    }
    loops.push_back(static_cast<int>(loops.size()) + 1);
    geo += fmt::format("Curve Loop({}) = {{{}}};\n", loops.back(), ids);
  };
  add_loop(polygon.outer());
  for (const auto& hole : polygon.holes()) add_loop(hole);
  std::string surface;
  for (const int l : loops) surface += (surface.empty() ? "" : ", ") + std::to_string(l);
  geo += fmt::format("Plane Surface(1) = {{{}}};\n", surface);
  return mesh_with_gmsh(geo, extent, scratch);
}

/// Jacobian matrix dX/d(r, s, t) (3 x 3, columns) of element e at (r, s, t).
Eigen::Matrix3d jacobian(const SolidMesh& mesh, int e, const Eigen::Matrix<double, 20, 3>& dN) {
  Eigen::Matrix3d J = Eigen::Matrix3d::Zero();
  const auto& el = mesh.elements[static_cast<std::size_t>(e)];
  for (int i = 0; i < 20; ++i) J += mesh.nodes[static_cast<std::size_t>(el[i])] * dN.row(i);
  return J;
}

}  // namespace

namespace {

// ---- the meshers, one entry per section type ------------------------------------------------
// Adding a section type to `beamsense fe`: a preset and a mesh function here (a section
// whose outline is smooth can reuse mesh_smooth_outline, as NACA does).

MeshSpec rectangle_preset(const Section& section, int level) {
  const auto& rect = static_cast<const RectangleSection&>(section.geometry());
  MeshSpec spec;
  // The thin direction gets 2, 2, 4: an even count, so that a sensor at mid-height of a side
  // sits on a corner node (ccx sets a mid-side node to the mean of its corners: with 3 a
  // side rosette read 11 % low under torsion). Coarse and medium elements are 1.5 times wider
  // than thick, fine ones square and even in both directions (the side rosette's ccx strain
  // then within 1 % under torsion, against 2 % low on the medium mesh; docs/fe-truth.md).
  const int thin = std::array{2, 2, 4}[level];
  const double ratio = std::max(rect.width(), rect.thickness()) / std::min(rect.width(), rect.thickness());
  const double aspect = std::array{1.5, 1.5, 1.0}[level];
  const double across = thin * std::min(ratio, 6.0) / aspect;
  const int wide = std::max(thin, static_cast<int>(level == 2 ? 2 * std::lround(across / 2) : std::lround(across)));
  spec.across_a = rect.width() >= rect.thickness() ? wide : thin;
  spec.across_b = rect.width() >= rect.thickness() ? thin : wide;
  spec.axial = std::array{24, 40, 64}[level];
  return spec;
}

/// A preset from its three levels (coarse, medium, fine) of across_a, across_b and axial.
MeshSpec preset_of(int level, std::array<int, 3> across_a, std::array<int, 3> across_b, std::array<int, 3> axial) {
  MeshSpec spec;
  spec.across_a = across_a[static_cast<std::size_t>(level)];
  spec.across_b = across_b[static_cast<std::size_t>(level)];
  spec.axial = axial[static_cast<std::size_t>(level)];
  return spec;
}
constexpr std::array<int, 3> kAxialLevels{16, 30, 48};

MeshSpec circle_preset(const Section&, int level) { return preset_of(level, {2, 3, 4}, {1, 2, 2}, kAxialLevels); }
MeshSpec naca_preset(const Section&, int level) { return preset_of(level, {8, 12, 18}, {1, 1, 1}, kAxialLevels); }
MeshSpec hollow_circle_preset(const Section&, int level) {
  return preset_of(level, {4, 6, 8}, {1, 2, 2}, kAxialLevels);
}
MeshSpec box_preset(const Section&, int level) { return preset_of(level, {6, 10, 16}, {1, 2, 2}, kAxialLevels); }
// across_b is unused: gmsh sizes the elements.
MeshSpec polygon_preset(const Section&, int level) { return preset_of(level, {8, 12, 18}, {1, 1, 1}, kAxialLevels); }

struct Mesher {
  std::string_view type;  ///< Section::type()
  MeshSpec (*preset)(const Section&, int level);  ///< level 0, 1, 2: coarse, medium, fine
  QuadSectionMesh (*mesh)(const Section&, const MeshSpec&, const std::filesystem::path& scratch);
};

const Mesher& mesher_of(const Section& section) {
  static const Mesher meshers[] = {
      {"rectangle", rectangle_preset,
       [](const Section& s, const MeshSpec& spec, const std::filesystem::path&) {
         return mesh_rectangle(static_cast<const RectangleSection&>(s.geometry()), spec);
       }},
      {"circle", circle_preset,
       [](const Section& s, const MeshSpec& spec, const std::filesystem::path&) {
         return mesh_circle(static_cast<const CircleSection&>(s.geometry()), spec);
       }},
      {"naca", naca_preset,
       [](const Section& s, const MeshSpec& spec, const std::filesystem::path& scratch) {
         return mesh_naca(static_cast<const NacaSection&>(s.geometry()), spec, scratch);
       }},
      {"hollow_circle", hollow_circle_preset,
       [](const Section& s, const MeshSpec& spec, const std::filesystem::path&) {
         return mesh_hollow_circle(static_cast<const HollowCircleSection&>(s.geometry()), spec);
       }},
      {"box", box_preset,
       [](const Section& s, const MeshSpec& spec, const std::filesystem::path&) {
         return mesh_box(static_cast<const BoxSection&>(s.geometry()), spec);
       }},
      {"polygon", polygon_preset,
       [](const Section& s, const MeshSpec& spec, const std::filesystem::path& scratch) {
         return mesh_polygon(static_cast<const PolygonSection&>(s.geometry()), spec, scratch);
       }},
  };
  for (const Mesher& m : meshers)
    if (m.type == section.type()) return m;
  std::string known;
  for (const Mesher& m : meshers) known += (known.empty() ? "" : ", ") + std::string(m.type);
  throw InputError(fmt::format("mesh: section type '{}' has no FE mesher; expected one of {} (a mesher is "
                               "registered in src/fe_truth/fe_mesh.cpp)",
                               section.type(), known));
}

}  // namespace

MeshSpec mesh_preset(const Section& section, MeshDensity density) {
  const int level = density == MeshDensity::coarse ? 0 : density == MeshDensity::medium ? 1 : 2;
  return mesher_of(section).preset(section, level);
}

QuadSectionMesh mesh_section(const Section& section, const MeshSpec& spec, const std::filesystem::path& scratch) {
  return mesher_of(section).mesh(section, spec, scratch);
}

SolidMesh extrude_section(const QuadSectionMesh& section, const Beam& beam, int axial_elements,
                          const std::vector<double>& breaks) {
  require_count(axial_elements, 1, "elements along the span");
  const double L = beam.length;
  std::vector<double> cuts{0.0, L};
  for (const double x : breaks) {
    if (!(x > 0.0 && x <= L * (1 + 1e-12)))
      throw InputError(fmt::format("mesh: span position {} m is outside (0, {}] m", x, L));
    cuts.push_back(std::min(x, L));
  }
  std::sort(cuts.begin(), cuts.end());
  SolidMesh mesh;
  mesh.section = section;
  mesh.levels.push_back(0.0);
  const double target = L / axial_elements;
  for (std::size_t k = 1; k < cuts.size(); ++k) {
    const double a = cuts[k - 1], b = cuts[k];
    if (b - a <= 1e-9 * L) continue;  // repeated break
    const int n = std::max(1, static_cast<int>(std::lround((b - a) / target)));
    for (int i = 1; i <= n; ++i) mesh.levels.push_back(i == n ? b : a + (b - a) * i / n);
  }

  const int n2 = static_cast<int>(section.nodes.size());
  std::vector<int> corner_index(section.nodes.size(), -1);
  int nc = 0;
  for (std::size_t i = 0; i < section.nodes.size(); ++i)
    if (section.corner[i]) corner_index[i] = nc++;
  mesh.per_level_ = n2 + nc;
  mesh.per_layer_ = static_cast<int>(section.quads.size());
  const int nlev = static_cast<int>(mesh.levels.size());
  mesh.nodes.resize(static_cast<std::size_t>((nlev - 1) * mesh.per_level_ + n2));
  auto place = [&](double x, const Eigen::Vector2d& p) {
    const double th = beam.twist.theta(x), c = std::cos(th), s = std::sin(th);
    return Eigen::Vector3d(x, c * p.x() - s * p.y(), s * p.x() + c * p.y());
  };
  for (int j = 0; j < nlev; ++j) {
    for (int i = 0; i < n2; ++i)
      mesh.nodes[static_cast<std::size_t>(mesh.node_at(j, i))] = place(mesh.levels[j], section.nodes[i]);
    if (j + 1 < nlev) {
      const double xm = 0.5 * (mesh.levels[j] + mesh.levels[j + 1]);
      for (int i = 0; i < n2; ++i)
        if (corner_index[i] >= 0)
          mesh.nodes[static_cast<std::size_t>(j * mesh.per_level_ + n2 + corner_index[i])] =
              place(xm, section.nodes[i]);
    }
  }
  for (int j = 0; j + 1 < nlev; ++j)
    for (const auto& q : section.quads) {
      std::array<int, 20> el{};
      for (int k = 0; k < 4; ++k) {
        el[k] = mesh.node_at(j, q[k]);
        el[4 + k] = mesh.node_at(j + 1, q[k]);
        el[8 + k] = mesh.node_at(j, q[4 + k]);
        el[12 + k] = mesh.node_at(j + 1, q[4 + k]);
        el[16 + k] = j * mesh.per_level_ + n2 + corner_index[q[k]];
      }
      mesh.elements.push_back(el);
    }
  return mesh;
}

double min_jacobian(const SolidMesh& mesh) {
  double worst = INFINITY;
  Eigen::Matrix<double, 20, 1> N;
  Eigen::Matrix<double, 20, 3> dN;
  for (std::size_t e = 0; e < mesh.elements.size(); ++e)
    for (const double r : kGauss3Points)
      for (const double s : kGauss3Points)
        for (const double t : kGauss3Points) {
          detail::hex20_shape(r, s, t, N, dN);
          worst = std::min(worst, jacobian(mesh, static_cast<int>(e), dN).determinant());
        }
  return worst;
}

SectionProperties section_mesh_properties(const QuadSectionMesh& mesh) {
  SectionProperties p;
  double sy = 0.0, sz = 0.0;
  for (const auto& q : mesh.quads) {
    std::array<Eigen::Vector2d, 8> corners;
    for (int i = 0; i < 8; ++i) corners[static_cast<std::size_t>(i)] = mesh.nodes[static_cast<std::size_t>(q[i])];
    quad8_gauss_points(corners, [&](const Eigen::Vector2d& x, double w) {
      p.area += w;
      sy += w * x.x();
      sz += w * x.y();
      p.second_moment_eta += w * x.x() * x.x();
      p.second_moment_zeta += w * x.y() * x.y();
      p.product_moment += w * x.x() * x.y();
    });
  }
  p.centroid_eta = sy / p.area;
  p.centroid_zeta = sz / p.area;
  return p;
}

std::vector<double> slice_torque_density(const SolidMesh& mesh, int slice) {
  const int n = mesh.per_layer();
  if (slice < 0 || slice + 1 >= static_cast<int>(mesh.levels.size()))
    throw InvariantError(fmt::format("slice_torque_density: slice {} of {}", slice, mesh.levels.size() - 1));
  // Each element's area A_e and first moment S_e = int y dA in the slice's mid-plane (the
  // mean of its two faces, in the FE frame's y, z: the built-in twist included).
  std::vector<double> area(static_cast<std::size_t>(n)), first(static_cast<std::size_t>(n));
  double total = 0.0, sum = 0.0;
  for (int q = 0; q < n; ++q) {
    const auto& quad = mesh.section.quads[static_cast<std::size_t>(q)];
    std::array<Eigen::Vector2d, 8> yz;
    for (int i = 0; i < 8; ++i) {
      const Eigen::Vector3d a = mesh.nodes[static_cast<std::size_t>(mesh.node_at(slice, quad[static_cast<std::size_t>(i)]))];
      const Eigen::Vector3d b =
          mesh.nodes[static_cast<std::size_t>(mesh.node_at(slice + 1, quad[static_cast<std::size_t>(i)]))];
      yz[static_cast<std::size_t>(i)] = 0.5 * (a.tail<2>() + b.tail<2>());
    }
    quad8_gauss_points(yz, [&](const Eigen::Vector2d& x, double w) {
      area[static_cast<std::size_t>(q)] += std::abs(w);
      first[static_cast<std::size_t>(q)] += std::abs(w) * x.x();
    });
    total += area[static_cast<std::size_t>(q)];
    sum += first[static_cast<std::size_t>(q)];
  }
  // f_e = (ybar_e - ybar) / I with I = sum A_e (ybar_e - ybar)^2: no net force, unit torque.
  const double ybar = sum / total;
  std::vector<double> arm(static_cast<std::size_t>(n));
  double I = 0.0;
  for (std::size_t q = 0; q < arm.size(); ++q) {
    arm[q] = first[q] / area[q] - ybar;
    I += area[q] * arm[q] * arm[q];
  }
  if (!(I > 0.0))
    throw InvariantError(fmt::format("slice_torque_density: slice {} has no extent in y", slice));
  for (double& a : arm) a /= I;
  return arm;
}

std::vector<std::pair<int, Eigen::Vector3d>> tip_nodal_forces(const SolidMesh& mesh, const TipLoad& load) {
  const int tip = static_cast<int>(mesh.levels.size()) - 1;
  Eigen::Matrix<double, 8, 1> N;
  Eigen::Matrix<double, 8, 2> dN;
  // Pass 1: area, centroid and polar moment of the (possibly twisted) tip face in (y, z).
  struct Gp {
    std::array<int, 8> nodes;
    Eigen::Matrix<double, 8, 1> N;
    Eigen::Vector2d x;
    double w;
  };
  std::vector<Gp> points;
  double area = 0.0;
  Eigen::Vector2d first = Eigen::Vector2d::Zero();
  for (const auto& q : mesh.section.quads)
    for (int a = 0; a < 3; ++a)
      for (int b = 0; b < 3; ++b) {
        detail::quad8_shape(kGauss3Points[a], kGauss3Points[b], N, dN);
        Gp g{};
        Eigen::Matrix2d J = Eigen::Matrix2d::Zero();
        g.x.setZero();
        for (int i = 0; i < 8; ++i) {
          g.nodes[i] = mesh.node_at(tip, q[i]);
          const Eigen::Vector2d yz = mesh.nodes[static_cast<std::size_t>(g.nodes[i])].tail<2>();
          g.x += N[i] * yz;
          J += yz * dN.row(i);
        }
        g.N = N;
        g.w = kGauss3Weights[a] * kGauss3Weights[b] * J.determinant();
        area += g.w;
        first += g.w * g.x;
        points.push_back(g);
      }
  const Eigen::Vector2d c = first / area;
  double polar = 0.0;
  for (const Gp& g : points) polar += g.w * (g.x - c).squaredNorm();
  // Forces act at the elastic axis (y, z) = (0, 0); uniform traction puts them at the centroid,
  // so the torque gets the difference: M_x += -(c_y F_z - c_z F_y).
  const double torque = load.Mt - (c.x() * load.Fz - c.y() * load.Fy);
  std::map<int, Eigen::Vector3d> forces;
  for (const Gp& g : points) {
    const Eigen::Vector2d r = g.x - c;
    const Eigen::Vector3d traction(0.0, load.Fy / area - torque / polar * r.y(), load.Fz / area + torque / polar * r.x());
    for (int i = 0; i < 8; ++i) {
      auto [it, inserted] = forces.try_emplace(g.nodes[i], Eigen::Vector3d::Zero());
      it->second += g.w * g.N[i] * traction;
    }
  }
  return {forces.begin(), forces.end()};
}

int level_at(const SolidMesh& mesh, double xi) {
  const double L = mesh.levels.back();
  for (std::size_t j = 0; j < mesh.levels.size(); ++j)
    if (std::abs(mesh.levels[j] - xi) <= 1e-9 * L) return static_cast<int>(j);
  throw InputError(fmt::format("span position {} m is not a section of the mesh (stations and output points "
                               "are element boundaries; was the mesh built for this config?)",
                               xi));
}

namespace {

/// The elements that contain p, with p's local coordinates in each (two or more on shared
/// faces). A point on the true curved surface (circle, airfoil) may lie a little outside the
/// quadratic element edges: then the nearest element, up to 5 % of an element outside.
/// @throws InputError if no element contains p
std::vector<std::pair<int, Eigen::Vector3d>> locate(const SolidMesh& mesh, const Eigen::Vector3d& p) {
  const double L = mesh.levels.back();
  const double tol = 1e-7;
  // Candidate slices: those whose span interval holds p.x (two when p is on a boundary).
  std::vector<int> slices;
  for (std::size_t j = 0; j + 1 < mesh.levels.size(); ++j)
    if (p.x() >= mesh.levels[j] - 1e-9 * L && p.x() <= mesh.levels[j + 1] + 1e-9 * L)
      slices.push_back(static_cast<int>(j));
  std::vector<std::pair<int, Eigen::Vector3d>> found;
  Eigen::Matrix<double, 20, 1> N;
  Eigen::Matrix<double, 20, 3> dN;
  double nearest_excess = INFINITY;
  std::pair<int, Eigen::Vector3d> nearest{-1, Eigen::Vector3d::Zero()};
  for (const int j : slices)
    for (int q = 0; q < mesh.per_layer(); ++q) {
      const int e = j * mesh.per_layer() + q;
      const auto& el = mesh.elements[static_cast<std::size_t>(e)];
      // Quick reject: bounding box of the element in (y, z), slightly enlarged.
      Eigen::Vector3d lo = mesh.nodes[static_cast<std::size_t>(el[0])], hi = lo;
      for (int i = 1; i < 20; ++i) {
        lo = lo.cwiseMin(mesh.nodes[static_cast<std::size_t>(el[i])]);
        hi = hi.cwiseMax(mesh.nodes[static_cast<std::size_t>(el[i])]);
      }
      const Eigen::Vector3d pad = 0.05 * (hi - lo) + Eigen::Vector3d::Constant(1e-12);  // curved edges bulge
      if ((p.array() < (lo - pad).array()).any() || (p.array() > (hi + pad).array()).any()) continue;
      // Newton on X(r, s, t) = p from the element centre.
      Eigen::Vector3d xi = Eigen::Vector3d::Zero();
      bool converged = false;
      for (int it = 0; it < 30; ++it) {
        detail::hex20_shape(xi[0], xi[1], xi[2], N, dN);
        Eigen::Vector3d x = Eigen::Vector3d::Zero();
        for (int i = 0; i < 20; ++i) x += N[i] * mesh.nodes[static_cast<std::size_t>(el[i])];
        const Eigen::Vector3d step = jacobian(mesh, e, dN).lu().solve(p - x);
        xi += step;
        if (step.norm() < 1e-12) {
          converged = true;
          break;
        }
        if (xi.cwiseAbs().maxCoeff() > 3.0) break;
      }
      if (!converged) continue;
      const double excess = xi.cwiseAbs().maxCoeff() - 1.0;
      if (excess > tol) {
        if (excess < nearest_excess) nearest_excess = excess, nearest = {e, xi};
        continue;
      }
      found.emplace_back(e, xi);
    }
  if (found.empty() && nearest_excess < 0.05) found.push_back(nearest);
  if (found.empty())
    throw InputError(fmt::format("point ({}, {}, {}) m is not inside the FE mesh (a sensor off the section's "
                                 "surface?)",
                                 p.x(), p.y(), p.z()));
  return found;
}

}  // namespace

Eigen::Matrix3d strain_at(const SolidMesh& mesh, const Eigen::MatrixX3d& displacement, const Eigen::Vector3d& p,
                          bool green_lagrange) {
  Eigen::Matrix<double, 20, 1> N;
  Eigen::Matrix<double, 20, 3> dN;
  Eigen::Matrix3d sum = Eigen::Matrix3d::Zero();
  const auto at = locate(mesh, p);
  for (const auto& [e, xi] : at) {
    const auto& el = mesh.elements[static_cast<std::size_t>(e)];
    detail::hex20_shape(xi[0], xi[1], xi[2], N, dN);
    const Eigen::Matrix3d J = jacobian(mesh, e, dN);
    const Eigen::Matrix<double, 20, 3> dNdX = dN * J.inverse();  // rows: dN_i/dX
    Eigen::Matrix3d H = Eigen::Matrix3d::Zero();                 // H_ab = du_a/dX_b
    for (int i = 0; i < 20; ++i) H += displacement.row(el[i]).transpose() * dNdX.row(i);
    Eigen::Matrix3d E = 0.5 * (H + H.transpose());
    if (green_lagrange) E += 0.5 * H.transpose() * H;
    sum += E;
  }
  return sum / static_cast<double>(at.size());
}

Eigen::Matrix3d nodal_strain_at(const SolidMesh& mesh, const Eigen::MatrixXd& nodal, const Eigen::Vector3d& p) {
  Eigen::Matrix<double, 20, 1> N;
  Eigen::Matrix<double, 20, 3> dN;
  Eigen::Matrix<double, 1, 6> t = Eigen::Matrix<double, 1, 6>::Zero();
  const auto at = locate(mesh, p);
  for (const auto& [e, xi] : at) {
    const auto& el = mesh.elements[static_cast<std::size_t>(e)];
    detail::hex20_shape(xi[0], xi[1], xi[2], N, dN);
    for (int i = 0; i < 20; ++i) t += N[i] * nodal.row(el[i]);
  }
  t /= static_cast<double>(at.size());
  Eigen::Matrix3d E;  // columns xx yy zz xy yz zx, tensor shear
  E << t[0], t[3], t[5], t[3], t[1], t[4], t[5], t[4], t[2];
  return E;
}

}  // namespace beamsense
