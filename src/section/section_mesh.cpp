// Meshes of 6-node triangles for cross-sections (section_mesh.hpp, docs/section.md).
//
// Mapped meshes: each shape is a set of patches F(s, t) on the unit square, each patch cut into
// ns x nt quads, each quad into two triangles; mid-side nodes are F at the parameter midpoints,
// so curved sides are followed exactly at the nodes. Coincident nodes of neighbouring patches
// (and of collapsed patch sides: the airfoil's nose and tail) are merged afterwards.
//
// Polygons: boundary points at spacing <= size, interior points of a triangular lattice of that
// spacing at least size/2 from the boundary, a Bowyer-Watson Delaunay triangulation of them all,
// boundary segments missing from it split until every one is an edge, then the triangles
// outside (outer boundary or a hole) removed. Mid-side nodes at the straight midpoints.
#include "beamsense/section/section_mesh.hpp"

#include <algorithm>
#include <cmath>
#include <functional>
#include <map>
#include <numbers>
#include <random>
#include <sstream>
#include <string>
#include <unordered_map>

#include <Eigen/Geometry>
#include <utility>

#include <Eigen/LU>

#include "beamsense/core/error.hpp"
#include "beamsense/core/geometry.hpp"

namespace beamsense {
namespace {

constexpr double kPi = std::numbers::pi;
using Vec2 = Eigen::Vector2d;

std::string num(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

void require_positive(double value, const char* what) {
  if (!(std::isfinite(value) && value > 0.0)) {
    throw InputError(std::string("section shape: ") + what + " = " + num(value) +
                     ": expected a finite value > 0");
  }
}

double cross(const Vec2& a, const Vec2& b) { return a.x() * b.y() - a.y() * b.x(); }

// ---- mesh assembly with node merging --------------------------------------------------------

/// Collects nodes, merging those closer than `tol`, and 6-node elements.
class MeshBuilder {
 public:
  explicit MeshBuilder(double tol) : tol_(tol), cell_(4.0 * tol) {}

  int node(const Vec2& p) {
    const long ix = static_cast<long>(std::floor(p.x() / cell_));
    const long iy = static_cast<long>(std::floor(p.y() / cell_));
    for (long dx = -1; dx <= 1; ++dx) {
      for (long dy = -1; dy <= 1; ++dy) {
        const auto it = grid_.find(key(ix + dx, iy + dy));
        if (it == grid_.end()) continue;
        for (int id : it->second) {
          if ((nodes_[static_cast<std::size_t>(id)] - p).norm() <= tol_) return id;
        }
      }
    }
    const int id = static_cast<int>(nodes_.size());
    nodes_.push_back(p);
    grid_[key(ix, iy)].push_back(id);
    return id;
  }

  /// Adds the element of corners a, b, c and mid-side points mab, mbc, mca (any orientation);
  /// drops it if two corners coincide.
  void element(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& mab, const Vec2& mbc,
               const Vec2& mca) {
    std::array<int, 6> e{node(a), node(b), node(c), node(mab), node(mbc), node(mca)};
    if (e[0] == e[1] || e[1] == e[2] || e[2] == e[0]) return;
    if (cross(b - a, c - a) < 0.0) {  // make it counter-clockwise
      std::swap(e[1], e[2]);
      std::swap(e[3], e[5]);
    }
    elements_.push_back(e);
  }

  SectionMesh finish() && {
    SectionMesh mesh;
    mesh.nodes.resize(2, static_cast<Eigen::Index>(nodes_.size()));
    for (std::size_t i = 0; i < nodes_.size(); ++i) mesh.nodes.col(static_cast<Eigen::Index>(i)) = nodes_[i];
    mesh.elements = std::move(elements_);
    // Boundary edges: corner pairs used by one element only.
    std::map<std::pair<int, int>, int> count;
    for (const auto& e : mesh.elements) {
      for (int k = 0; k < 3; ++k) {
        const int a = e[static_cast<std::size_t>(k)], b = e[static_cast<std::size_t>((k + 1) % 3)];
        ++count[{std::min(a, b), std::max(a, b)}];
      }
    }
    for (const auto& e : mesh.elements) {
      for (int k = 0; k < 3; ++k) {
        const int a = e[static_cast<std::size_t>(k)], b = e[static_cast<std::size_t>((k + 1) % 3)];
        if (count[{std::min(a, b), std::max(a, b)}] == 1) mesh.boundary_edges.push_back({a, b, e[static_cast<std::size_t>(3 + k)]});
      }
    }
    return mesh;
  }

 private:
  static long long key(long ix, long iy) { return (static_cast<long long>(ix) << 32) ^ (iy & 0xffffffffLL); }
  double tol_, cell_;
  std::vector<Vec2> nodes_;
  std::unordered_map<long long, std::vector<int>> grid_;
  std::vector<std::array<int, 6>> elements_;
};

/// One mapped patch: F(s, t) on [0,1]^2 cut into ns x nt quads. `s_grid` / `t_grid` map the
/// uniform parameter to the node parameter (grading); identity by default.
struct Patch {
  std::function<Vec2(double, double)> map;
  int ns = 1, nt = 1;
  std::function<double(double)> s_grid = [](double s) { return s; };
  std::function<double(double)> t_grid = [](double t) { return t; };
  bool symmetric_diagonals = true;  ///< diagonals mirrored about the patch's middle lines
};

void add_patch(MeshBuilder& b, const Patch& p, double tol) {
  // Fine grid (2 ns + 1) x (2 nt + 1): even indices corners, odd ones mid-side points.
  auto at = [&](int i, int j) { return p.map(p.s_grid(0.5 * i / p.ns), p.t_grid(0.5 * j / p.nt)); };
  for (int i = 0; i < p.ns; ++i) {
    for (int j = 0; j < p.nt; ++j) {
      const int I = 2 * i, J = 2 * j;
      const Vec2 A = at(I, J), B = at(I + 2, J), C = at(I + 2, J + 2), D = at(I, J + 2);
      const Vec2 mAB = at(I + 1, J), mBC = at(I + 2, J + 1), mCD = at(I + 1, J + 2), mDA = at(I, J + 1);
      const Vec2 mid = at(I + 1, J + 1);
      const bool ad = (A - D).norm() <= tol, bc = (B - C).norm() <= tol;
      const bool ab = (A - B).norm() <= tol, cd = (C - D).norm() <= tol;
      if (ad || bc || ab || cd) {  // collapsed side: one triangle of the three other sides
        if (ad) b.element(A, B, C, mAB, mBC, mCD);
        else if (bc) b.element(A, B, D, mAB, mCD, mDA);
        else if (ab) b.element(A, C, D, mBC, mCD, mDA);
        else b.element(A, B, C, mAB, mBC, mDA);
        continue;
      }
      // Diagonal A-C or B-D; mirrored across the patch's middle for symmetric meshes.
      const bool lower_half_s = 2 * i + 1 < p.ns, lower_half_t = 2 * j + 1 < p.nt;
      const bool ac = !p.symmetric_diagonals || (lower_half_s == lower_half_t);
      if (ac) {
        b.element(A, B, C, mAB, mBC, mid);
        b.element(A, C, D, mid, mCD, mDA);
      } else {
        b.element(A, B, D, mAB, mid, mDA);
        b.element(B, C, D, mBC, mCD, mid);
      }
    }
  }
}

int divisions(double length, double size, int minimum) {
  return std::max(minimum, static_cast<int>(std::ceil(length / size - 1e-9)));
}

// ---- mapped shapes ----------------------------------------------------------------------------

/// Rectangle [x0, x1] x [y0, y1] as a patch.
Patch rect_patch(double x0, double x1, double y0, double y1, int ns, int nt) {
  Patch p;
  p.map = [=](double s, double t) { return Vec2(x0 + s * (x1 - x0), y0 + t * (y1 - y0)); };
  p.ns = ns;
  p.nt = nt;
  return p;
}

SectionMesh mesh_rectangle(const RectangleShape& r, double size, int /*min_layers*/) {
  const double W = r.width, T = r.thickness;
  MeshBuilder b(1e-9 * std::max(W, T));
  // Even counts keep the mesh symmetric about both axes (with the mirrored diagonals).
  const int ns = 2 * divisions(0.5 * W, size, 1), nt = 2 * divisions(0.5 * T, size, 1);
  add_patch(b, rect_patch(-W / 2, W / 2, -T / 2, T / 2, ns, nt), 1e-9 * std::max(W, T));
  return std::move(b).finish();
}

SectionMesh mesh_box(const BoxShape& x, double size, int min_layers) {
  const double W = x.width, H = x.height, tw = x.side_wall, tf = x.flange_wall;
  const double tol = 1e-9 * std::max(W, H);
  MeshBuilder b(tol);
  const std::array<double, 4> xs{-W / 2, -W / 2 + tw, W / 2 - tw, W / 2};
  const std::array<double, 4> ys{-H / 2, -H / 2 + tf, H / 2 - tf, H / 2};
  const std::array<int, 3> nx{divisions(tw, size, min_layers), 2 * divisions(0.5 * (W - 2 * tw), size, 1),
                              divisions(tw, size, min_layers)};
  const std::array<int, 3> ny{divisions(tf, size, min_layers), 2 * divisions(0.5 * (H - 2 * tf), size, 1),
                              divisions(tf, size, min_layers)};
  for (int i = 0; i < 3; ++i) {
    for (int j = 0; j < 3; ++j) {
      if (i == 1 && j == 1) continue;
      Patch p = rect_patch(xs[static_cast<std::size_t>(i)], xs[static_cast<std::size_t>(i + 1)],
                           ys[static_cast<std::size_t>(j)], ys[static_cast<std::size_t>(j + 1)],
                           nx[static_cast<std::size_t>(i)], ny[static_cast<std::size_t>(j)]);
      p.symmetric_diagonals = true;  // each block symmetric: the box symmetric about both axes
      add_patch(b, p, tol);
    }
  }
  return std::move(b).finish();
}

/// Solid circle: an O-grid (a square core and four patches out to the circle).
SectionMesh mesh_circle(double R, double size) {
  const double tol = 1e-9 * R;
  MeshBuilder b(tol);
  const double a = 0.45 * R;  // half side of the core square
  const int n = 2 * divisions(a, size, 2);                         // along a core side (even)
  const int m = divisions(R - a, size, 2);                         // radially in the outer patches
  add_patch(b, rect_patch(-a, a, -a, a, n, n), tol);
  for (int q = 0; q < 4; ++q) {
    const double c = std::cos(q * kPi / 2), s = std::sin(q * kPi / 2);
    Patch p;
    p.ns = n;
    p.nt = m;
    p.symmetric_diagonals = true;
    p.map = [=](double u, double t) {
      // Right-hand patch (q = 0), rotated by q quarter turns.
      const Vec2 inner(a, -a + 2 * a * u);
      const double th = -kPi / 4 + u * kPi / 2;
      const Vec2 outer(R * std::cos(th), R * std::sin(th));
      const Vec2 r = (1 - t) * inner + t * outer;
      return Vec2(c * r.x() - s * r.y(), s * r.x() + c * r.y());
    };
    add_patch(b, p, tol);
  }
  return std::move(b).finish();
}

SectionMesh mesh_hollow_circle(double Ro, double Ri, double size, int min_layers) {
  const double tol = 1e-9 * Ro;
  MeshBuilder b(tol);
  // Four quarter patches, each with mirrored diagonals: the mesh is symmetric about both axes.
  const int ns = divisions(0.5 * kPi * Ro, size, 4), nt = divisions(Ro - Ri, size, min_layers);
  for (int q = 0; q < 4; ++q) {
    Patch p;
    p.ns = ns;
    p.nt = nt;
    p.map = [=](double s, double t) {
      const double th = (q + s) * kPi / 2, r = Ri + t * (Ro - Ri);
      return Vec2(r * std::cos(th), r * std::sin(th));
    };
    add_patch(b, p, tol);
  }
  return std::move(b).finish();
}

SectionMesh mesh_naca(const NacaShape& shape, double size, int min_layers) {
  const NacaSection section(shape.code, shape.chord, shape.elastic_axis);  // validates the code
  const double c = shape.chord, tol = 1e-9 * c;
  // Thickest point: sample.
  double t_max = 0.0;
  for (int k = 0; k <= 200; ++k) {
    const double x = k / 200.0;
    const SectionPoint u = section.on_surface(x, NacaSection::Surface::upper);
    const SectionPoint l = section.on_surface(x, NacaSection::Surface::lower);
    t_max = std::max(t_max, std::hypot(u.eta - l.eta, u.zeta - l.zeta));
  }
  MeshBuilder b(tol);
  Patch p;
  // Cosine spacing along the chord: its steps along the surface are about pi/2 times the mean.
  p.ns = divisions(0.5 * kPi * c, size, 8);
  p.nt = 2 * divisions(0.5 * t_max, size, (min_layers + 1) / 2);  // even: symmetric about the chord
  p.map = [&section](double s, double t) {
    const double x = 0.5 * (1.0 - std::cos(kPi * s));
    const SectionPoint u = section.on_surface(x, NacaSection::Surface::upper);
    const SectionPoint l = section.on_surface(x, NacaSection::Surface::lower);
    return Vec2((1 - t) * l.eta + t * u.eta, (1 - t) * l.zeta + t * u.zeta);
  };
  add_patch(b, p, tol);
  return std::move(b).finish();
}

// ---- polygons ---------------------------------------------------------------------------------

double signed_area(const std::vector<Vec2>& poly) {
  double a = 0.0;
  for (std::size_t i = 0; i < poly.size(); ++i) a += cross(poly[i], poly[(i + 1) % poly.size()]);
  return 0.5 * a;
}

/// Even-odd point-in-polygon test.
bool inside(const std::vector<Vec2>& poly, const Vec2& p) {
  bool in = false;
  for (std::size_t i = 0, j = poly.size() - 1; i < poly.size(); j = i++) {
    const Vec2 &a = poly[i], &b = poly[j];
    if ((a.y() > p.y()) != (b.y() > p.y()) &&
        p.x() < (b.x() - a.x()) * (p.y() - a.y()) / (b.y() - a.y()) + a.x()) {
      in = !in;
    }
  }
  return in;
}

double segment_distance(const Vec2& p, const Vec2& a, const Vec2& b) {
  const Vec2 ab = b - a;
  const double l2 = ab.squaredNorm();
  const double t = l2 > 0 ? std::clamp((p - a).dot(ab) / l2, 0.0, 1.0) : 0.0;
  return (p - (a + t * ab)).norm();
}

/// Whether closed segments [a, b] and [c, d] intersect (touching counts).
bool segments_intersect(const Vec2& a, const Vec2& b, const Vec2& c, const Vec2& d, double eps) {
  const double d1 = cross(b - a, c - a), d2 = cross(b - a, d - a);
  const double d3 = cross(d - c, a - c), d4 = cross(d - c, b - c);
  const double sa = eps * (b - a).norm(), sc = eps * (d - c).norm();
  if (((d1 > sa && d2 < -sa) || (d1 < -sa && d2 > sa)) && ((d3 > sc && d4 < -sc) || (d3 < -sc && d4 > sc))) {
    return true;
  }
  auto on = [eps](const Vec2& p, const Vec2& q, const Vec2& r) {  // r on segment p-q
    const double len = (q - p).norm();
    return segment_distance(r, p, q) <= eps * std::max(len, 1e-300);
  };
  return on(a, b, c) || on(a, b, d) || on(c, d, a) || on(c, d, b);
}

/// Drops a repeated closing vertex and checks one loop.
std::vector<Vec2> clean_loop(const std::vector<Vec2>& loop, const std::string& name) {
  std::vector<Vec2> out = loop;
  for (std::size_t i = 0; i < out.size(); ++i) {
    if (!out[i].allFinite()) {
      throw InputError("polygon " + name + ": vertex " + std::to_string(i) + " is not finite: expected finite coordinates [m]");
    }
  }
  if (out.size() >= 2 && (out.front() - out.back()).norm() == 0.0) out.pop_back();
  if (out.size() < 3) {
    throw InputError("polygon " + name + ": " + std::to_string(out.size()) +
                     " distinct vertices: expected at least 3");
  }
  double extent = 0.0;
  for (const auto& p : out) extent = std::max(extent, (p - out.front()).norm());
  const double area = signed_area(out);
  if (!(std::abs(area) > 1e-12 * extent * extent)) {
    throw InputError("polygon " + name + ": zero area (" + num(area) +
                     " m^2): expected a closed boundary enclosing a region");
  }
  const std::size_t n = out.size();
  for (std::size_t i = 0; i < n; ++i) {
    if ((out[i] - out[(i + 1) % n]).norm() <= 1e-12 * extent) {
      throw InputError("polygon " + name + ": vertices " + std::to_string(i) + " and " + std::to_string((i + 1) % n) +
                       " coincide: expected distinct consecutive vertices");
    }
  }
  for (std::size_t i = 0; i < n; ++i) {
    for (std::size_t j = i + 1; j < n; ++j) {
      if (j == i + 1 || (i == 0 && j == n - 1)) continue;  // neighbours share a vertex
      if (segments_intersect(out[i], out[(i + 1) % n], out[j], out[(j + 1) % n], 1e-12)) {
        throw InputError("polygon " + name + ": edges " + std::to_string(i) + "-" + std::to_string((i + 1) % n) +
                         " and " + std::to_string(j) + "-" + std::to_string((j + 1) % n) +
                         " intersect: expected a simple (non-self-intersecting) boundary");
      }
    }
  }
  return out;
}

bool loops_intersect(const std::vector<Vec2>& p, const std::vector<Vec2>& q) {
  for (std::size_t i = 0; i < p.size(); ++i) {
    for (std::size_t j = 0; j < q.size(); ++j) {
      if (segments_intersect(p[i], p[(i + 1) % p.size()], q[j], q[(j + 1) % q.size()], 1e-12)) return true;
    }
  }
  return false;
}

/// Validated loops: outer first (counter-clockwise), then the holes (clockwise).
std::vector<std::vector<Vec2>> polygon_loops(const PolygonShape& polygon) {
  std::vector<std::vector<Vec2>> loops;
  loops.push_back(clean_loop(polygon.outer, "outer boundary"));
  if (signed_area(loops[0]) < 0) std::reverse(loops[0].begin(), loops[0].end());
  for (std::size_t h = 0; h < polygon.holes.size(); ++h) {
    const std::string name = "hole " + std::to_string(h);
    auto loop = clean_loop(polygon.holes[h], name);
    if (signed_area(loop) > 0) std::reverse(loop.begin(), loop.end());
    if (loops_intersect(loop, loops[0])) {
      throw InputError("polygon " + name + ": its boundary touches or crosses the outer boundary: expected a hole "
                       "strictly inside the outer boundary");
    }
    for (std::size_t i = 0; i < loop.size(); ++i) {
      if (!inside(loops[0], loop[i])) {
        throw InputError("polygon " + name + ": vertex " + std::to_string(i) + " (" + num(loop[i].x()) + ", " +
                         num(loop[i].y()) + ") is outside the outer boundary: expected a hole strictly inside it");
      }
    }
    for (std::size_t g = 1; g < loops.size(); ++g) {
      if (loops_intersect(loop, loops[g]) || inside(loops[g], loop[0]) || inside(loop, loops[g][0])) {
        throw InputError("polygon " + name + " overlaps hole " + std::to_string(g - 1) +
                         ": expected disjoint holes");
      }
    }
    loops.push_back(std::move(loop));
  }
  return loops;
}

bool in_domain(const std::vector<std::vector<Vec2>>& loops, const Vec2& p) {
  if (!inside(loops[0], p)) return false;
  for (std::size_t h = 1; h < loops.size(); ++h) {
    if (inside(loops[h], p)) return false;
  }
  return true;
}

/// Bowyer-Watson Delaunay triangulation of `pts`; returns counter-clockwise triangles. Points
/// are inserted in a serpentine order over a grid; each cavity (the triangles whose circumcircle
/// strictly contains the new point) is grown from a seed through an edge-to-triangle map, so it
/// is connected, and costs about its size.
std::vector<std::array<int, 3>> delaunay(const std::vector<Vec2>& pts) {
  struct Tri {
    std::array<int, 3> v;
    Vec2 centre;
    double r2;
    bool alive;
  };
  Vec2 lo = pts[0], hi = pts[0];
  for (const auto& p : pts) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const Vec2 mid = 0.5 * (lo + hi);
  const double span = std::max((hi - lo).maxCoeff(), 1e-300);
  std::vector<Vec2> P = pts;
  const int n = static_cast<int>(pts.size());
  P.push_back(mid + Vec2(-20 * span, -20 * span));
  P.push_back(mid + Vec2(20 * span, -20 * span));
  P.push_back(mid + Vec2(0, 20 * span));
  std::vector<Tri> tris;
  std::unordered_map<long long, std::array<int, 2>> edge_tris;  // edge -> its (up to) two triangles
  const long long stride = n + 3;
  auto ekey = [stride](int a, int b) { return static_cast<long long>(std::min(a, b)) * stride + std::max(a, b); };
  auto make = [&](int a, int b, int c) {
    const Vec2 &A = P[static_cast<std::size_t>(a)], &B = P[static_cast<std::size_t>(b)], &C = P[static_cast<std::size_t>(c)];
    const double d = 2 * cross(B - A, C - A);
    const Vec2 ba = B - A, ca = C - A;
    const Vec2 off((ca.y() * ba.squaredNorm() - ba.y() * ca.squaredNorm()) / d,
                   (ba.x() * ca.squaredNorm() - ca.x() * ba.squaredNorm()) / d);
    const int id = static_cast<int>(tris.size());
    tris.push_back({{a, b, c}, A + off, off.squaredNorm(), true});
    for (int k = 0; k < 3; ++k) {
      const auto key = ekey(tris.back().v[static_cast<std::size_t>(k)], tris.back().v[static_cast<std::size_t>((k + 1) % 3)]);
      auto it = edge_tris.try_emplace(key, std::array<int, 2>{-1, -1}).first;
      (it->second[0] < 0 ? it->second[0] : it->second[1]) = id;
    }
  };
  auto kill = [&](int t) {
    tris[static_cast<std::size_t>(t)].alive = false;
    for (int k = 0; k < 3; ++k) {
      const auto& v = tris[static_cast<std::size_t>(t)].v;
      auto it = edge_tris.find(ekey(v[static_cast<std::size_t>(k)], v[static_cast<std::size_t>((k + 1) % 3)]));
      if (it == edge_tris.end()) continue;
      if (it->second[0] == t) it->second[0] = -1;
      if (it->second[1] == t) it->second[1] = -1;
      if (it->second[0] < 0 && it->second[1] < 0) edge_tris.erase(it);
    }
  };
  auto contains = [&](int t, const Vec2& p) {  // strictly (ties, e.g. co-circular points, stay)
    const Tri& T = tris[static_cast<std::size_t>(t)];
    return T.alive && (p - T.centre).squaredNorm() < T.r2 * (1 - 1e-10);
  };
  make(n, n + 1, n + 2);
  // Serpentine grid order: consecutive points are neighbours, so the seed is usually among the
  // triangles just made.
  std::vector<int> order(static_cast<std::size_t>(n));
  for (int i = 0; i < n; ++i) order[static_cast<std::size_t>(i)] = i;
  const double cell = span / std::max(1.0, std::sqrt(static_cast<double>(n)) / 2);
  auto rank = [&](int i) {
    const Vec2& p = P[static_cast<std::size_t>(i)];
    const long row = static_cast<long>((p.y() - lo.y()) / cell);
    const double x = (p.x() - lo.x()) / cell;
    return std::pair<long, double>(row, row % 2 ? -x : x);
  };
  std::sort(order.begin(), order.end(), [&](int a, int b) { return rank(a) < rank(b); });
  std::vector<int> recent{0}, cavity, stamp;
  std::vector<std::pair<int, int>> rim;
  int pass = 0;
  for (int i : order) {
    const Vec2& p = P[static_cast<std::size_t>(i)];
    int seed = -1;
    for (auto it = recent.rbegin(); it != recent.rend() && seed < 0; ++it) {
      if (contains(*it, p)) seed = *it;
    }
    for (int t = static_cast<int>(tris.size()) - 1; t >= 0 && seed < 0; --t) {
      if (contains(t, p)) seed = t;
    }
    if (seed < 0) throw InvariantError("Delaunay: no triangle contains a point (duplicate points?)");
    ++pass;
    stamp.resize(tris.size(), 0);
    cavity.assign(1, seed);
    stamp[static_cast<std::size_t>(seed)] = pass;
    rim.clear();
    for (std::size_t c = 0; c < cavity.size(); ++c) {
      const int t = cavity[c];
      for (int k = 0; k < 3; ++k) {
        const int a = tris[static_cast<std::size_t>(t)].v[static_cast<std::size_t>(k)];
        const int b = tris[static_cast<std::size_t>(t)].v[static_cast<std::size_t>((k + 1) % 3)];
        const auto& two = edge_tris.at(ekey(a, b));
        const int nb = two[0] == t ? two[1] : two[0];
        if (nb >= 0 && stamp[static_cast<std::size_t>(nb)] == pass) continue;
        if (nb >= 0 && contains(nb, p)) {
          stamp[static_cast<std::size_t>(nb)] = pass;
          cavity.push_back(nb);
        } else {
          rim.emplace_back(a, b);
        }
      }
    }
    // The rim: edges between the cavity and the rest (or the hull); the new point sees each from
    // inside the cavity, so (a, b, i) is counter-clockwise like the killed triangle (a, b, .).
    for (int t : cavity) kill(t);
    recent.clear();
    for (const auto& [a, b] : rim) {
      recent.push_back(static_cast<int>(tris.size()));
      make(a, b, i);
    }
  }
  std::vector<std::array<int, 3>> out;
  for (const auto& t : tris) {
    if (!t.alive || t.v[0] >= n || t.v[1] >= n || t.v[2] >= n) continue;
    out.push_back(t.v);
  }
  return out;
}

SectionMesh mesh_polygon(const PolygonShape& polygon, double size) {
  auto loops = polygon_loops(polygon);
  Vec2 lo = loops[0][0], hi = loops[0][0];
  for (const auto& p : loops[0]) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double extent = (hi - lo).norm();
  // Boundary points: each edge split into pieces no longer than `size`.
  std::vector<std::vector<Vec2>> bnd;
  for (const auto& loop : loops) {
    std::vector<Vec2> pts;
    for (std::size_t i = 0; i < loop.size(); ++i) {
      const Vec2 a = loop[i], b = loop[(i + 1) % loop.size()];
      const int k = divisions((b - a).norm(), size, 1);
      for (int j = 0; j < k; ++j) pts.push_back(a + (b - a) * (static_cast<double>(j) / k));
    }
    bnd.push_back(std::move(pts));
  }
  // Interior lattice (equilateral), slightly perturbed to avoid co-circular points.
  std::vector<Vec2> interior;
  std::mt19937 rng(12345);
  std::uniform_real_distribution<double> jitter(-1e-3 * size, 1e-3 * size);
  const double dy = size * std::sqrt(3.0) / 2;
  for (int row = 0; lo.y() + row * dy <= hi.y(); ++row) {
    for (int col = 0; lo.x() + (col - 0.5) * size <= hi.x(); ++col) {
      Vec2 p(lo.x() + (col + (row % 2 ? 0.5 : 0.0)) * size, lo.y() + row * dy);
      p += Vec2(jitter(rng), jitter(rng));
      if (!in_domain(loops, p)) continue;
      bool far = true;
      for (const auto& loop : loops) {
        for (std::size_t i = 0; i < loop.size() && far; ++i) {
          far = segment_distance(p, loop[i], loop[(i + 1) % loop.size()]) >= 0.55 * size;
        }
      }
      if (far) interior.push_back(p);
    }
  }
  for (int round = 0;; ++round) {
    std::vector<Vec2> pts;
    std::vector<std::pair<int, int>> segments;
    for (const auto& loop : bnd) {
      const int first = static_cast<int>(pts.size()), m = static_cast<int>(loop.size());
      for (int j = 0; j < m; ++j) {
        pts.push_back(loop[static_cast<std::size_t>(j)]);
        segments.emplace_back(first + j, first + (j + 1) % m);
      }
    }
    pts.insert(pts.end(), interior.begin(), interior.end());
    const auto tris = delaunay(pts);
    std::map<std::pair<int, int>, int> edge_set;
    for (const auto& t : tris) {
      for (int k = 0; k < 3; ++k) {
        const int a = t[static_cast<std::size_t>(k)], b = t[static_cast<std::size_t>((k + 1) % 3)];
        edge_set[{std::min(a, b), std::max(a, b)}] = 1;
      }
    }
    // Split the boundary segments missing from the triangulation; then triangulate again.
    bool all = true;
    int offset = 0;
    std::vector<std::vector<Vec2>> next;
    for (const auto& loop : bnd) {
      std::vector<Vec2> out;
      const int m = static_cast<int>(loop.size());
      for (int j = 0; j < m; ++j) {
        out.push_back(loop[static_cast<std::size_t>(j)]);
        const int a = offset + j, b = offset + (j + 1) % m;
        if (!edge_set.count({std::min(a, b), std::max(a, b)})) {
          all = false;
          out.push_back(0.5 * (loop[static_cast<std::size_t>(j)] + loop[static_cast<std::size_t>((j + 1) % m)]));
        }
      }
      offset += m;
      next.push_back(std::move(out));
    }
    if (!all) {
      if (round >= 12) {
        throw InputError("polygon: the boundary could not be recovered by the mesher after 12 refinements "
                         "(very acute corners or walls much thinner than the mesh size " + num(size) +
                         " m?): expected corners of at least about 20 degrees, or a smaller mesh size");
      }
      bnd = std::move(next);
      continue;
    }
    const double tol = 1e-10 * extent;
    MeshBuilder b(tol);
    double meshed = 0.0;
    for (const auto& t : tris) {
      const Vec2 &A = pts[static_cast<std::size_t>(t[0])], &B = pts[static_cast<std::size_t>(t[1])],
                 &C = pts[static_cast<std::size_t>(t[2])];
      if (std::abs(cross(B - A, C - A)) <= 1e-14 * extent * extent) continue;
      if (!in_domain(loops, (A + B + C) / 3.0)) continue;
      b.element(A, B, C, 0.5 * (A + B), 0.5 * (B + C), 0.5 * (C + A));
      meshed += 0.5 * std::abs(cross(B - A, C - A));
    }
    double exact = signed_area(loops[0]);
    for (std::size_t h = 1; h < loops.size(); ++h) exact += signed_area(loops[h]);  // holes: clockwise
    if (!(std::abs(meshed - exact) <= 1e-9 * exact)) {
      throw InvariantError("polygon mesher: the triangles cover " + num(meshed) + " m^2 of a polygon of " +
                           num(exact) + " m^2");
    }
    return std::move(b).finish();
  }
}

template <class... Ts>
struct Overloaded : Ts... {
  using Ts::operator()...;
};
// clang 14 has no class template argument deduction for aggregates (P1816, clang 17): the guide.
template <class... Ts>
Overloaded(Ts...) -> Overloaded<Ts...>;

}  // namespace

void validate_polygon(const PolygonShape& polygon) { (void)polygon_loops(polygon); }

double default_mesh_size(const SectionShape& shape) {
  return std::visit(
      Overloaded{
          [](const CircleShape& s) { return s.diameter / 24; },
          [](const HollowCircleShape& s) { return 0.5 * (s.outer_diameter - s.inner_diameter) / 3; },
          // min/16, not /8: g at the middle of the short side (a side rosette) is 0.7 % high at
          // /8 and 0.18 % at /16 (docs/section.md), enough to put Princeton's twist over 3 %.
          // A thin strip is capped at 2 W T / size^2 = 40 000 (40 000-54 000 triangles with the walls
          // and rounding, measured from 170:1 to 5000:1): /16 alone would pass
          // MeshOptions::max_elements from about 174:1 and refuse a size the user never set.
          [](const RectangleShape& s) {
            return std::max(std::min(s.width, s.thickness) / 16, std::sqrt(s.width * s.thickness / 20000.0));
          },
          [](const BoxShape& s) { return std::min({s.width, s.height}) / 24; },
          [](const NacaShape& s) { return s.chord / 60; },
          [](const PolygonShape& s) {
            // About 200 elements of the polygon's area (thin walls: an edge about the wall).
            double area = 0.0;
            for (std::size_t i = 0; i < s.outer.size(); ++i) area += cross(s.outer[i], s.outer[(i + 1) % s.outer.size()]);
            for (const auto& h : s.holes) {
              double a = 0.0;
              for (std::size_t i = 0; i < h.size(); ++i) a += cross(h[i], h[(i + 1) % h.size()]);
              area -= std::copysign(a, area);
            }
            return std::sqrt(std::abs(0.5 * area) / 200.0);
          },
      },
      shape);
}

namespace {
/// Refuses a mesh estimated above `max_elements` (MeshOptions::max_elements): quads of the
/// size over the area (a polygon's bounding box), the wall layers along the boundary, two
/// elements per polygon vertex. Within a factor 3 of the mesh made (section_mesh_test).
void check_mesh_estimate(const SectionShape& shape, double size, int layers, int max_elements) {
  constexpr double pi = 3.14159265358979323846;
  double area = 0.0, perimeter = 0.0, vertices = 0.0;
  std::visit(Overloaded{
                 [&](const CircleShape& s) { area = pi * s.diameter * s.diameter / 4, perimeter = pi * s.diameter; },
                 [&](const HollowCircleShape& s) {
                   area = pi * (s.outer_diameter * s.outer_diameter - s.inner_diameter * s.inner_diameter) / 4;
                   perimeter = pi * (s.outer_diameter + s.inner_diameter);
                 },
                 [&](const RectangleShape& s) { area = s.width * s.thickness, perimeter = 2 * (s.width + s.thickness); },
                 [&](const BoxShape& s) {
                   const double w = s.width - 2 * s.side_wall, h = s.height - 2 * s.flange_wall;
                   area = s.width * s.height - w * h;
                   perimeter = 2 * (s.width + s.height + w + h);
                 },
                 [&](const NacaShape& s) { area = 0.3 * s.chord * s.chord, perimeter = 2.1 * s.chord; },
                 [&](const PolygonShape& s) {
                   Eigen::AlignedBox2d box;
                   const auto add = [&](const std::vector<Vec2>& loop) {
                     for (std::size_t i = 0; i < loop.size(); ++i) {
                       box.extend(loop[i]);
                       perimeter += (loop[(i + 1) % loop.size()] - loop[i]).norm();
                     }
                     vertices += static_cast<double>(loop.size());
                   };
                   add(s.outer);
                   for (const auto& h : s.holes) add(h);
                   area = box.isEmpty() ? 0.0 : box.volume();
                 },
             },
             shape);
  // A bad shape (negative or non-finite sizes) is left to its own check, which names it.
  if (!(std::isfinite(area) && std::isfinite(perimeter) && area > 0.0 && perimeter > 0.0)) return;
  // Walls: `layers` rows of two triangles along half the boundary (a wall has two faces).
  const double estimate = std::max(2.0 * area / (size * size) + layers * perimeter / size, 2.0 * vertices);
  if (!(estimate <= max_elements)) {  // NaN (non-finite sizes) is refused too
    throw InputError("mesh size = " + num(size) + " m gives about " + num(std::round(estimate)) +
                     " elements, more than the limit of " + std::to_string(max_elements) +
                     ": expected a larger mesh size (MeshOptions::max_elements)");
  }
}
}  // namespace

SectionMesh mesh_section(const SectionShape& shape, const MeshOptions& options) {
  if (!(std::isfinite(options.size) && options.size >= 0.0)) {
    throw InputError("mesh size = " + num(options.size) + ": expected a finite value > 0 [m] (or 0 for the default)");
  }
  if (options.min_layers < 1) {
    throw InputError("mesh min_layers = " + std::to_string(options.min_layers) + ": expected at least 1");
  }
  const double size = options.size > 0.0 ? options.size : default_mesh_size(shape);
  const int layers = options.min_layers;
  check_mesh_estimate(shape, size, layers, options.max_elements);
  return std::visit(
      Overloaded{
          [&](const CircleShape& s) {
            require_positive(s.diameter, "circle diameter");
            return mesh_circle(0.5 * s.diameter, size);
          },
          [&](const HollowCircleShape& s) {
            require_positive(s.outer_diameter, "hollow circle outer diameter");
            if (!(std::isfinite(s.inner_diameter) && s.inner_diameter >= 0.0 && s.inner_diameter < s.outer_diameter)) {
              throw InputError("section shape: hollow circle inner diameter = " + num(s.inner_diameter) +
                               ": expected 0 <= inner < outer diameter (" + num(s.outer_diameter) + ")");
            }
            if (s.inner_diameter == 0.0) return mesh_circle(0.5 * s.outer_diameter, size);
            return mesh_hollow_circle(0.5 * s.outer_diameter, 0.5 * s.inner_diameter, size, layers);
          },
          [&](const RectangleShape& s) {
            require_positive(s.width, "rectangle width");
            require_positive(s.thickness, "rectangle thickness");
            return mesh_rectangle(s, size, layers);
          },
          [&](const BoxShape& s) {
            require_positive(s.width, "box width");
            require_positive(s.height, "box height");
            require_positive(s.side_wall, "box side wall");
            require_positive(s.flange_wall, "box flange wall");
            if (!(2 * s.side_wall < s.width) || !(2 * s.flange_wall < s.height)) {
              throw InputError("section shape: box walls (side " + num(s.side_wall) + ", flange " +
                               num(s.flange_wall) + ") too thick for " + num(s.width) + " x " + num(s.height) +
                               ": expected 2 side_wall < width and 2 flange_wall < height");
            }
            return mesh_box(s, size, layers);
          },
          [&](const NacaShape& s) { return mesh_naca(s, size, layers); },
          [&](const PolygonShape& s) { return mesh_polygon(s, size); },
      },
      shape);
}

double SectionMesh::area() const {
  // Isoparametric area: 3-point rule (exact for the quadratic Jacobian of a 6-node triangle).
  double a = 0.0;
  const double g[3][2] = {{1.0 / 6, 1.0 / 6}, {2.0 / 3, 1.0 / 6}, {1.0 / 6, 2.0 / 3}};
  for (const auto& e : elements) {
    for (const auto& q : g) {
      const double r = q[0], s = q[1], l = 1 - r - s;
      // dN/dr, dN/ds of the 6-node triangle.
      const double dr[6] = {-(4 * l - 1), 4 * r - 1, 0, 4 * (l - r), 4 * s, -4 * s};
      const double ds[6] = {-(4 * l - 1), 0, 4 * s - 1, -4 * r, 4 * r, 4 * (l - s)};
      Eigen::Matrix2d J = Eigen::Matrix2d::Zero();
      for (int k = 0; k < 6; ++k) {
        const Eigen::Vector2d x = nodes.col(e[static_cast<std::size_t>(k)]);
        J.col(0) += dr[k] * x;
        J.col(1) += ds[k] * x;
      }
      a += J.determinant() / 6.0;
    }
  }
  return a;
}

double SectionMesh::min_quality() const {
  double q = 1.0;
  for (const auto& e : elements) {
    const Eigen::Vector2d a = nodes.col(e[0]), b = nodes.col(e[1]), c = nodes.col(e[2]);
    const double area = 0.5 * cross(b - a, c - a);
    const double l = std::max({(b - a).norm(), (c - b).norm(), (a - c).norm()});
    q = std::min(q, area / (std::sqrt(3.0) / 4 * l * l));
  }
  return q;
}

}  // namespace beamsense
