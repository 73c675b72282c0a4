// Bindings of section/section_mesh.hpp and section/section_analysis.hpp (docs/section.md): the
// cross-section shapes, the mesher (nodes and elements as NumPy arrays, for plotting), the
// finite-element section analysis, the adapter from the sections of geometry.hpp, and
// SectionAnalysis.fields, which evaluates the warping and shear fields at many points at once.
#include <array>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "beamsense/core/geometry.hpp"
#include "beamsense/section/section_analysis.hpp"
#include "beamsense/section/section_mesh.hpp"
#include "bindings.hpp"

namespace beamsense::python {

namespace {

using InputArray = py::array_t<double, py::array::c_style | py::array::forcecast>;
using IndexArray = py::array_t<int, py::array::c_style | py::array::forcecast>;

static_assert(sizeof(std::array<int, 6>) == 6 * sizeof(int), "elements are read as an (M x 6) int32 array");
static_assert(sizeof(std::array<int, 3>) == 3 * sizeof(int), "boundary edges are read as a (K x 3) int32 array");

/// Python's repr of a float (shortest round-trip), for the shapes' reprs.
std::string num(double x) { return py::repr(py::float_(x)).cast<std::string>(); }

std::string shape_text(const py::array& a) {
  std::string s = "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s += (i ? ", " : "") + std::to_string(a.shape(i));
  return s + (a.ndim() == 1 ? ",)" : ")");
}

/// An (n x 2) array-like of (eta, zeta) [m] as vertices. @throws InputError naming `what`
std::vector<Eigen::Vector2d> vertices_of(const py::handle& obj, const std::string& what) {
  const InputArray a = InputArray::ensure(obj);
  if (!a) throw InputError(what + ": expected an (n x 2) array of (eta, zeta) [m]");
  if (a.size() == 0) return {};  // the library says how many vertices it needs
  if (a.ndim() != 2 || a.shape(1) != 2) {
    throw InputError(what + ": shape " + shape_text(a) + ": expected an (n x 2) array of (eta, zeta) [m]");
  }
  const auto v = a.unchecked<2>();
  std::vector<Eigen::Vector2d> out;
  out.reserve(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) out.emplace_back(v(i, 0), v(i, 1));
  return out;
}

py::array_t<double> vertices_array(const std::vector<Eigen::Vector2d>& points) {
  py::array_t<double> out({static_cast<py::ssize_t>(points.size()), py::ssize_t{2}});
  auto o = out.mutable_unchecked<2>();
  for (std::size_t i = 0; i < points.size(); ++i) {
    o(static_cast<py::ssize_t>(i), 0) = points[i].x();
    o(static_cast<py::ssize_t>(i), 1) = points[i].y();
  }
  return out;
}

std::vector<std::vector<Eigen::Vector2d>> holes_of(const py::handle& obj) {
  std::vector<std::vector<Eigen::Vector2d>> holes;
  if (obj.is_none()) return holes;
  std::size_t h = 0;
  for (const auto& item : obj) holes.push_back(vertices_of(item, "PolygonShape hole " + std::to_string(h++)));
  return holes;
}

/// A read-only (rows x cols) view of `data`, kept alive by `owner`.
template <class T>
py::array_t<T> read_only_view(const T* data, std::size_t rows, py::ssize_t cols, const py::handle& owner) {
  py::array_t<T> a({static_cast<py::ssize_t>(rows), cols},
                   {static_cast<py::ssize_t>(cols * sizeof(T)), static_cast<py::ssize_t>(sizeof(T))}, data, owner);
  a.attr("flags").attr("writeable") = false;
  return a;
}

/// Rows of an (m x cols) index array-like as fixed-size index tuples. @throws InputError naming `what`
template <std::size_t Cols>
std::vector<std::array<int, Cols>> index_rows(const py::handle& obj, const std::string& what) {
  const IndexArray a = IndexArray::ensure(obj);
  const std::string expected = "expected an (m x " + std::to_string(Cols) + ") array of node indices";
  if (!a) throw InputError(what + ": " + expected);
  if (a.ndim() != 2 || a.shape(1) != static_cast<py::ssize_t>(Cols)) {
    throw InputError(what + ": shape " + shape_text(a) + ": " + expected);
  }
  const auto v = a.unchecked<2>();
  std::vector<std::array<int, Cols>> out(static_cast<std::size_t>(a.shape(0)));
  for (py::ssize_t i = 0; i < a.shape(0); ++i) {
    for (std::size_t k = 0; k < Cols; ++k) out[static_cast<std::size_t>(i)][k] = v(i, static_cast<py::ssize_t>(k));
  }
  return out;
}

SectionMesh mesh_of_arrays(const py::handle& nodes, const py::handle& elements, const py::handle& boundary_edges) {
  SectionMesh mesh;
  const auto points = vertices_of(nodes, "SectionMesh nodes");
  mesh.nodes.resize(2, static_cast<Eigen::Index>(points.size()));
  for (std::size_t i = 0; i < points.size(); ++i) mesh.nodes.col(static_cast<Eigen::Index>(i)) = points[i];
  mesh.elements = index_rows<6>(elements, "SectionMesh elements");
  if (!boundary_edges.is_none()) mesh.boundary_edges = index_rows<3>(boundary_edges, "SectionMesh boundary_edges");
  const auto n = static_cast<int>(points.size());
  auto check = [n](const auto& rows, const char* what) {
    for (std::size_t r = 0; r < rows.size(); ++r) {
      for (int id : rows[r]) {
        if (id < 0 || id >= n) {
          throw InputError(std::string("SectionMesh ") + what + ": row " + std::to_string(r) + " node " +
                           std::to_string(id) + ": expected an index in [0, " + std::to_string(n) + ")");
        }
      }
    }
  };
  check(mesh.elements, "elements");
  check(mesh.boundary_edges, "boundary_edges");
  return mesh;
}

/// `options` (or the defaults), then the keyword overrides.
SectionAnalysisOptions options_of(const std::optional<SectionAnalysisOptions>& options,
                                  std::optional<double> poisson_ratio, std::optional<double> mesh_size,
                                  std::optional<int> min_layers) {
  SectionAnalysisOptions o = options.value_or(SectionAnalysisOptions{});
  if (poisson_ratio) o.poisson_ratio = *poisson_ratio;
  if (mesh_size) o.mesh.size = *mesh_size;
  if (min_layers) o.mesh.min_layers = *min_layers;
  return o;
}

MeshOptions mesh_options_of(const std::optional<MeshOptions>& options, std::optional<double> size,
                            std::optional<int> min_layers) {
  MeshOptions o = options.value_or(MeshOptions{});
  if (size) o.size = *size;
  if (min_layers) o.min_layers = *min_layers;
  return o;
}

const char* const kShapeTypes =
    "CircleShape, HollowCircleShape, RectangleShape, BoxShape, NacaShape or PolygonShape";

/// A shape argument: one of the shape classes, or a Section of geometry.hpp (shape_of).
/// @throws TypeError otherwise
SectionShape shape_arg(const py::handle& obj, const char* what) {
  if (py::isinstance<Section>(obj)) return shape_of(obj.cast<const Section&>());
  try {
    return obj.cast<SectionShape>();
  } catch (const py::cast_error&) {
    throw py::type_error(std::string(what) + ": expected a " + kShapeTypes + " (or a Section), got " +
                         py::str(py::type::of(obj).attr("__name__")).cast<std::string>());
  }
}

/// SectionAnalysis of a shape, a Section of geometry.hpp (shape_of) or a SectionMesh.
std::unique_ptr<SectionAnalysis> make_analysis(const py::object& what, const std::optional<SectionAnalysisOptions>& options,
                                               std::optional<double> poisson_ratio, std::optional<double> mesh_size,
                                               std::optional<int> min_layers) {
  const SectionAnalysisOptions o = options_of(options, poisson_ratio, mesh_size, min_layers);
  if (py::isinstance<SectionMesh>(what)) {
    if (mesh_size || min_layers || (options && (options->mesh.size != 0.0 || options->mesh.min_layers != 2))) {
      throw InputError("SectionAnalysis: mesh options (mesh_size, min_layers, options.mesh) control the mesher: "
                       "expected none with a given SectionMesh");
    }
    SectionMesh mesh = what.cast<const SectionMesh&>();
    py::gil_scoped_release release;
    return std::make_unique<SectionAnalysis>(std::move(mesh), o.poisson_ratio);
  }
  const SectionShape shape = shape_arg(what, "SectionAnalysis: shape");
  py::gil_scoped_release release;
  return std::make_unique<SectionAnalysis>(shape, o);
}

/// The four fields of SectionAnalysis.fields at the points (eta, zeta), broadcast like NumPy.
py::dict fields(const py::object& self, const py::object& eta_in, const py::object& zeta_in, const std::string& outside) {
  bool nan_outside = false;
  if (outside == "nan") {
    nan_outside = true;
  } else if (outside != "raise") {
    throw InputError("SectionAnalysis.fields: outside = '" + outside + "': expected 'raise' or 'nan'");
  }
  const auto& s = self.cast<const SectionAnalysis&>();
  // A list (NumPy 1) or a tuple (NumPy 2) of two read-only broadcast views.
  const auto both = py::module_::import("numpy").attr("broadcast_arrays")(eta_in, zeta_in).cast<py::sequence>();
  const InputArray eta = InputArray::ensure(both[0]), zeta = InputArray::ensure(both[1]);
  if (!eta || !zeta) throw InputError("SectionAnalysis.fields: eta, zeta: expected arrays of numbers [m]");
  std::vector<py::ssize_t> shape(eta.shape(), eta.shape() + eta.ndim()), shape2 = shape;
  shape2.push_back(2);
  py::array_t<double> warping(shape), torsion(shape2), tau_eta(shape2), tau_zeta(shape2);
  py::array_t<bool> inside(shape);
  const auto n = static_cast<std::size_t>(eta.size());
  const double* y = eta.data();
  const double* z = zeta.data();
  double* w = warping.mutable_data();
  double* t = torsion.mutable_data();
  double* a = tau_eta.mutable_data();
  double* b = tau_zeta.mutable_data();
  bool* in = inside.mutable_data();
  {
    py::gil_scoped_release release;
    const double nan = std::numeric_limits<double>::quiet_NaN();
    for (std::size_t i = 0; i < n; ++i) {
      try {
        w[i] = s.warping(y[i], z[i]);
        const Eigen::Vector2d g = s.torsion_shear_strain(y[i], z[i]);
        const Eigen::Vector2d te = s.shear_stress(y[i], z[i], false);
        const Eigen::Vector2d tz = s.shear_stress(y[i], z[i], true);
        t[2 * i] = g.x();
        t[2 * i + 1] = g.y();
        a[2 * i] = te.x();
        a[2 * i + 1] = te.y();
        b[2 * i] = tz.x();
        b[2 * i + 1] = tz.y();
        in[i] = true;
      } catch (const InputError& e) {
        if (!nan_outside) {
          throw InputError("SectionAnalysis.fields: point " + std::to_string(i) + ": " + e.what() +
                           " (outside='nan' gives NaN there)");
        }
        w[i] = t[2 * i] = t[2 * i + 1] = a[2 * i] = a[2 * i + 1] = b[2 * i] = b[2 * i + 1] = nan;
        in[i] = false;
      }
    }
  }
  py::dict d;
  d["warping"] = warping;
  d["torsion_shear_strain"] = torsion;
  d["shear_stress_eta"] = tau_eta;
  d["shear_stress_zeta"] = tau_zeta;
  d["inside"] = inside;
  return d;
}

std::string coefficients_repr(const SurfaceCoefficients& c) {
  return "SurfaceCoefficients(g=" + num(c.g) + ", h_eta=" + num(c.h_eta) + ", h_zeta=" + num(c.h_zeta) +
         ", eta_centroid=" + num(c.eta_centroid) + ", zeta_centroid=" + num(c.zeta_centroid) +
         ", principal_1=" + num(c.principal_1) + ", principal_2=" + num(c.principal_2) + ")";
}

}  // namespace

void init_section(py::module_& m) {
  constexpr const char* kChecked =
      " Plain data, as in C++: the values are checked when the shape is meshed (mesh_section, SectionAnalysis), "
      "which raises InputError naming the quantity.";

  // ---- shapes ---------------------------------------------------------------------------------
  py::class_<CircleShape>(m, "CircleShape",
                          (std::string("Solid circle of diameter `diameter` [m] centred on the origin (the elastic axis) "
                                       "of the section frame (eta, zeta).") + kChecked).c_str())
      .def(py::init([](double diameter) { return CircleShape{diameter}; }), py::arg("diameter"))
      .def_readwrite("diameter", &CircleShape::diameter, "[m]")
      .def("__repr__", [](const CircleShape& s) { return "CircleShape(diameter=" + num(s.diameter) + ")"; });

  py::class_<HollowCircleShape>(m, "HollowCircleShape",
                                (std::string("Hollow circle (tube) centred on the origin: outer and inner diameters [m], "
                                             "0 <= inner < outer.") + kChecked).c_str())
      .def(py::init([](double outer, double inner) { return HollowCircleShape{outer, inner}; }),
           py::arg("outer_diameter"), py::arg("inner_diameter"))
      .def_readwrite("outer_diameter", &HollowCircleShape::outer_diameter, "[m]")
      .def_readwrite("inner_diameter", &HollowCircleShape::inner_diameter, "[m]")
      .def("__repr__", [](const HollowCircleShape& s) {
        return "HollowCircleShape(outer_diameter=" + num(s.outer_diameter) + ", inner_diameter=" +
               num(s.inner_diameter) + ")";
      });

  py::class_<RectangleShape>(m, "RectangleShape",
                             (std::string("Solid rectangle centred on the origin: `width` [m] along eta, `thickness` "
                                          "[m] along zeta (the same description as RectangleSection).") + kChecked)
                                 .c_str())
      .def(py::init([](double width, double thickness) { return RectangleShape{width, thickness}; }),
           py::arg("width"), py::arg("thickness"))
      .def_readwrite("width", &RectangleShape::width, "[m] along eta")
      .def_readwrite("thickness", &RectangleShape::thickness, "[m] along zeta")
      .def("__repr__", [](const RectangleShape& s) {
        return "RectangleShape(width=" + num(s.width) + ", thickness=" + num(s.thickness) + ")";
      });

  py::class_<BoxShape>(m, "BoxShape",
                       (std::string("Thin- or thick-walled box (hollow rectangle) centred on the origin: outer `width` "
                                    "[m] along eta, outer `height` [m] along zeta; `side_wall` [m] is the thickness of "
                                    "the two walls at eta = +-width/2, `flange_wall` [m] of the two at zeta = "
                                    "+-height/2. Requires 0 < 2 side_wall < width and 0 < 2 flange_wall < height.") +
                        kChecked)
                           .c_str())
      .def(py::init([](double width, double height, double side_wall, double flange_wall) {
             return BoxShape{width, height, side_wall, flange_wall};
           }),
           py::arg("width"), py::arg("height"), py::arg("side_wall"), py::arg("flange_wall"))
      .def_readwrite("width", &BoxShape::width, "[m] outer, along eta")
      .def_readwrite("height", &BoxShape::height, "[m] outer, along zeta")
      .def_readwrite("side_wall", &BoxShape::side_wall, "[m] thickness of the walls at eta = +-width/2")
      .def_readwrite("flange_wall", &BoxShape::flange_wall, "[m] thickness of the walls at zeta = +-height/2")
      .def("__repr__", [](const BoxShape& s) {
        return "BoxShape(width=" + num(s.width) + ", height=" + num(s.height) + ", side_wall=" + num(s.side_wall) +
               ", flange_wall=" + num(s.flange_wall) + ")";
      });

  py::class_<NacaShape>(m, "NacaShape",
                        (std::string("Solid NACA 4- or 5-digit airfoil (closed trailing edge), as NacaSection: `chord` "
                                     "[m] along eta with the leading edge toward +eta, the origin (elastic axis) at "
                                     "`elastic_axis` x chord (a fraction) behind the leading edge.") + kChecked)
                            .c_str())
      .def(py::init([](std::string code, double chord, double elastic_axis) {
             return NacaShape{std::move(code), chord, elastic_axis};
           }),
           py::arg("code"), py::arg("chord"), py::arg("elastic_axis") = 0.25)
      .def_readwrite("code", &NacaShape::code, "e.g. '0012', '2412', '23012'")
      .def_readwrite("chord", &NacaShape::chord, "[m]")
      .def_readwrite("elastic_axis", &NacaShape::elastic_axis, "chord fraction behind the leading edge")
      .def("__repr__", [](const NacaShape& s) {
        return "NacaShape(code=" + py::repr(py::str(s.code)).cast<std::string>() + ", chord=" + num(s.chord) +
               ", elastic_axis=" + num(s.elastic_axis) + ")";
      });

  py::class_<PolygonShape>(
      m, "PolygonShape",
      (std::string("General closed polygon in the section frame [m], not moved: an outer boundary and optional "
                   "holes, each an (n x 2) array-like of vertices (eta, zeta), either orientation, the closing vertex "
                   "need not be repeated. The boundary must be simple (no self-intersection), the holes strictly "
                   "inside the outer boundary and disjoint from each other.") + kChecked + " validate_polygon checks "
                   "it without meshing.")
          .c_str())
      .def(py::init([](const py::object& outer, const py::object& holes) {
             return PolygonShape{vertices_of(outer, "PolygonShape outer"), holes_of(holes)};
           }),
           py::arg("outer"), py::arg("holes") = py::none())
      .def_property(
          "outer", [](const PolygonShape& p) { return vertices_array(p.outer); },
          [](PolygonShape& p, const py::object& outer) { p.outer = vertices_of(outer, "PolygonShape outer"); },
          "(n x 2) array of the outer boundary's vertices (eta, zeta) [m] (a copy; assign to change it)")
      .def_property(
          "holes",
          [](const PolygonShape& p) {
            py::list out;
            for (const auto& h : p.holes) out.append(vertices_array(h));
            return out;
          },
          [](PolygonShape& p, const py::object& holes) { p.holes = holes_of(holes); },
          "list of (n x 2) arrays, one per hole (copies; assign to change them)")
      .def("__repr__", [](const PolygonShape& p) {
        return "PolygonShape(" + std::to_string(p.outer.size()) + " outer vertices, " +
               std::to_string(p.holes.size()) + " holes)";
      });

  // ---- mesh -----------------------------------------------------------------------------------
  py::class_<MeshOptions>(m, "MeshOptions", "Mesh controls.")
      .def(py::init([](double size, int min_layers) { return MeshOptions{size, min_layers}; }),
           py::arg("size") = 0.0, py::arg("min_layers") = 2)
      .def_readwrite("size", &MeshOptions::size,
                     "[m] target element edge length (corner to corner); 0 = default_mesh_size(shape). The mapped "
                     "meshes always put at least `min_layers` elements through a wall or thickness.")
      .def_readwrite("min_layers", &MeshOptions::min_layers,
                     "least number of element layers through a wall (box, hollow circle, airfoil thickness)")
      .def("__repr__", [](const MeshOptions& o) {
        return "MeshOptions(size=" + num(o.size) + ", min_layers=" + std::to_string(o.min_layers) + ")";
      });

  py::class_<SectionMesh>(
      m, "SectionMesh",
      "A mesh of 6-node triangles in the section frame (eta, zeta) [m]. Node order per element: corners 0, 1, 2 "
      "counter-clockwise, then the mid-side nodes 3 (edge 0-1), 4 (edge 1-2), 5 (edge 2-0). `nodes`, `elements` "
      "and `boundary_edges` are read-only NumPy views into the mesh. To plot it with matplotlib: "
      "Triangulation(nodes[:, 0], nodes[:, 1], linear_triangles()) (or elements[:, :3] for the corner "
      "triangles only).")
      .def(py::init([](const py::object& nodes, const py::object& elements, const py::object& boundary_edges) {
             return mesh_of_arrays(nodes, elements, boundary_edges);
           }),
           py::arg("nodes"), py::arg("elements"), py::arg("boundary_edges") = py::none(),
           "A mesh of your own (copied): nodes (N x 2) [m], elements (M x 6) node indices in the order above, "
           "counter-clockwise; boundary_edges (K x 3) optional (the analysis does not use them). "
           "SectionAnalysis(mesh, poisson_ratio) checks the elements' Jacobians.")
      .def_property_readonly(
          "nodes",
          [](const py::object& self) {
            const auto& mesh = self.cast<const SectionMesh&>();
            return read_only_view(mesh.nodes.data(), static_cast<std::size_t>(mesh.nodes.cols()), 2, self);
          },
          "(N x 2) float64 node coordinates (eta, zeta) [m]")
      .def_property_readonly(
          "elements",
          [](const py::object& self) {
            const auto& mesh = self.cast<const SectionMesh&>();
            return read_only_view(reinterpret_cast<const int*>(mesh.elements.data()), mesh.elements.size(), 6, self);
          },
          "(M x 6) int32 node indices (rows of `nodes`) per element: corners 0, 1, 2 counter-clockwise, then the "
          "mid-side nodes of edges 0-1, 1-2, 2-0")
      .def_property_readonly(
          "boundary_edges",
          [](const py::object& self) {
            const auto& mesh = self.cast<const SectionMesh&>();
            return read_only_view(reinterpret_cast<const int*>(mesh.boundary_edges.data()),
                                  mesh.boundary_edges.size(), 3, self);
          },
          "(K x 3) int32 boundary edges (corner, corner, mid-side node), each once, with the domain on the left "
          "(outer boundary counter-clockwise, holes clockwise)")
      .def_property_readonly("n_nodes", [](const SectionMesh& mesh) { return mesh.nodes.cols(); })
      .def_property_readonly("n_elements", [](const SectionMesh& mesh) { return mesh.elements.size(); })
      .def("area", &SectionMesh::area, "[m^2] area of the meshed domain by its isoparametric geometry")
      .def("min_quality", &SectionMesh::min_quality,
           "Smallest ratio over the elements of (area of the straight corner triangle) to (that of an equilateral "
           "triangle of the same longest edge): 1 = equilateral, -> 0 = degenerate.")
      .def(
          "linear_triangles",
          [](const SectionMesh& mesh) {
            py::array_t<int> out({static_cast<py::ssize_t>(4 * mesh.elements.size()), py::ssize_t{3}});
            auto o = out.mutable_unchecked<2>();
            py::ssize_t r = 0;
            for (const auto& e : mesh.elements) {
              for (const auto& tri : {std::array{e[0], e[3], e[5]}, std::array{e[3], e[1], e[4]},
                                      std::array{e[5], e[4], e[2]}, std::array{e[3], e[4], e[5]}}) {
                for (py::ssize_t k = 0; k < 3; ++k) o(r, k) = tri[static_cast<std::size_t>(k)];
                ++r;
              }
            }
            return out;
          },
          "(4 M x 3) int32: each 6-node element split into 4 straight 3-node triangles over all its nodes, "
          "counter-clockwise (for matplotlib's Triangulation, tripcolor, tricontourf of nodal values).")
      .def("__repr__", [](const SectionMesh& mesh) {
        return "SectionMesh(n_nodes=" + std::to_string(mesh.nodes.cols()) + ", n_elements=" +
               std::to_string(mesh.elements.size()) + ", area=" + num(mesh.area()) + ")";
      });

  m.def(
      "mesh_section",
      [](const py::object& shape, const std::optional<MeshOptions>& options, std::optional<double> size,
         std::optional<int> min_layers) {
        const SectionShape s = shape_arg(shape, "mesh_section: shape");
        const MeshOptions o = mesh_options_of(options, size, min_layers);
        py::gil_scoped_release release;
        return mesh_section(s, o);
      },
      py::arg("shape"), py::arg("options") = py::none(), py::kw_only(), py::arg("size") = py::none(),
      py::arg("min_layers") = py::none(),
      "Meshes a shape (or a Section of the beam model, via shape_of) into 6-node triangles (SectionMesh): "
      "mapped meshes for the circle, hollow circle, rectangle, box and NACA airfoil (curved sides followed "
      "exactly at every node), a Delaunay triangulation for polygons. "
      "`options` a MeshOptions; `size` [m] and `min_layers` override its fields. Raises InputError for an invalid "
      "shape (non-positive or non-finite sizes, inner diameter >= outer, box walls too thick, zero-area, "
      "self-intersecting or degenerate polygons, holes not strictly inside, overlapping holes, an unknown NACA "
      "code) or a negative / non-finite mesh size.");
  m.def(
      "default_mesh_size",
      [](const py::object& shape) { return default_mesh_size(shape_arg(shape, "default_mesh_size: shape")); },
      py::arg("shape"),
      "The target element size [m] used when MeshOptions.size is 0: circle d/24, rectangle min side/16 (at least "
      "sqrt(W T / 20000): a thin strip gets 40 000-54 000 triangles), box "
      "min(W, H)/24, hollow circle wall/3, NACA chord/60, polygon sqrt(area/200) (about 200 elements).");
  m.def("validate_polygon", &validate_polygon, py::arg("polygon"),
        "Checks a PolygonShape as mesh_section does; raises InputError naming the offending vertex or edges.");

  // ---- analysis -------------------------------------------------------------------------------
  py::class_<SectionAnalysisOptions>(m, "SectionAnalysisOptions", "Analysis controls.")
      .def(py::init([](double poisson_ratio, const std::optional<MeshOptions>& mesh) {
             return SectionAnalysisOptions{poisson_ratio, mesh.value_or(MeshOptions{})};
           }),
           py::arg("poisson_ratio") = 0.3, py::arg("mesh") = py::none())
      .def_readwrite("poisson_ratio", &SectionAnalysisOptions::poisson_ratio,
                     "Poisson's ratio nu, in (-1, 0.5): enters the flexure problem only (shear stress functions, "
                     "flexural centre, shear coefficients), not the torsion problem")
      .def_readwrite("mesh", &SectionAnalysisOptions::mesh, "MeshOptions")
      .def("__repr__", [](const SectionAnalysisOptions& o) {
        return "SectionAnalysisOptions(poisson_ratio=" + num(o.poisson_ratio) + ", mesh=MeshOptions(size=" +
               num(o.mesh.size) + ", min_layers=" + std::to_string(o.mesh.min_layers) + "))";
      });

  py::class_<PrincipalAxes>(
      m, "PrincipalAxes",
      "Principal centroidal axes: the eigenvectors of second_moments_centroid(). Coordinates along them: p1 = "
      "cos(angle) (eta - eta_c) + sin(angle) (zeta - zeta_c), p2 = -sin(angle) (eta - eta_c) + cos(angle) "
      "(zeta - zeta_c); the product integral of p1 p2 vanishes.")
      .def_readonly("angle", &PrincipalAxes::angle,
                    "[rad] direction of axis 1 from +eta toward +zeta, in (-pi/2, pi/2]")
      .def_readonly("moment_1", &PrincipalAxes::moment_1,
                    "[m^4] integral of p1^2 dA, p1 the coordinate along axis 1 (the larger of the two)")
      .def_readonly("moment_2", &PrincipalAxes::moment_2, "[m^4] integral of p2^2 dA (the smaller)")
      .def("__repr__", [](const PrincipalAxes& p) {
        return "PrincipalAxes(angle=" + num(p.angle) + ", moment_1=" + num(p.moment_1) + ", moment_2=" +
               num(p.moment_2) + ")";
      });

  py::class_<SurfaceCoefficients>(
      m, "SurfaceCoefficients",
      "What the strain model needs of one surface point (eta, zeta) with unit surface tangent (t_eta, t_zeta) "
      "(CONVENTIONS.md: counter-clockwise seen from the tip).")
      .def_readonly("g", &SurfaceCoefficients::g,
                    "[m] engineering shear strain along the tangent per unit elastic twist rate, gamma = g phi' "
                    "(solid circle at its surface: g = R)")
      .def_readonly("h_eta", &SurfaceCoefficients::h_eta,
                    "[1/N] engineering shear strain along the tangent per newton of shear force along +eta (through "
                    "the flexural centre), for the shear modulus given: gamma = h_eta V_eta")
      .def_readonly("h_zeta", &SurfaceCoefficients::h_zeta, "[1/N] the same for a shear force along +zeta")
      .def_readonly("eta_centroid", &SurfaceCoefficients::eta_centroid,
                    "[m] eta - eta_c: the lever arm of the bending strain of eq. 2.1 (eps = -v'' Y - w'' Z to first "
                    "order) when the bending axes pass through the centroid")
      .def_readonly("zeta_centroid", &SurfaceCoefficients::zeta_centroid, "[m] zeta - zeta_c")
      .def_readonly("principal_1", &SurfaceCoefficients::principal_1,
                    "[m] the point's coordinate along principal axis 1 (principal_axes())")
      .def_readonly("principal_2", &SurfaceCoefficients::principal_2, "[m] along principal axis 2")
      .def("__repr__", &coefficients_repr);

  const std::string analysis_doc =
      "Finite-element analysis of a homogeneous cross-section (docs/section.md): area, centroid, second moments, "
      "principal axes, the Saint-Venant warping function, torsion constant and shear centre, the flexure (shear) "
      "stress functions of unit shear forces with Poisson's ratio, shear coefficients, and per surface point the "
      "coefficients the strain model needs.\n\n"
      "Frame: the section frame (eta, zeta) of CONVENTIONS.md, origin on the elastic axis, seen from the tip "
      "(counter-clockwise = from +eta toward +zeta). SI units: m, m^2, m^4, N, Pa. Unit twist rate means "
      "phi' = 1 rad/m; unit shear force means V = 1 N along +eta or +zeta, acting through the flexural centre "
      "(no twist). Engineering shear strains throughout. Point queries (warping, ..., fields) raise InputError for "
      "a point not in the section; they search the elements linearly.";
  py::class_<SectionAnalysis>(m, "SectionAnalysis", analysis_doc.c_str())
      .def(py::init(&make_analysis), py::arg("shape"), py::arg("options") = py::none(), py::kw_only(),
           py::arg("poisson_ratio") = py::none(), py::arg("mesh_size") = py::none(),
           py::arg("min_layers") = py::none(),
           "Analyses `shape`: a shape (CircleShape, HollowCircleShape, RectangleShape, BoxShape, NacaShape, "
           "PolygonShape; meshed here), a Section of the beam model (CircleSection, RectangleSection, NacaSection: "
           "shape_of(section)) or a SectionMesh of your own. `options` a SectionAnalysisOptions (default: "
           "poisson_ratio 0.3, default mesh); `poisson_ratio` (in (-1, 0.5)), `mesh_size` [m] (0 = "
           "default_mesh_size) and `min_layers` override its fields (a SectionMesh takes poisson_ratio only). "
           "Runs with the GIL released. Raises InputError for an invalid shape, mesh size or Poisson's ratio, or "
           "(a given mesh) a bad node index or an element with non-positive Jacobian.")
      .def_property_readonly("mesh", &SectionAnalysis::mesh, "The SectionMesh analysed (a view into the analysis).")
      .def_property_readonly("poisson_ratio", &SectionAnalysis::poisson_ratio, "nu (dimensionless)")
      // geometry
      .def("area", &SectionAnalysis::area, "[m^2]")
      .def("centroid", &SectionAnalysis::centroid, "[m] (eta_c, zeta_c), a 2-array")
      .def("second_moments_origin", &SectionAnalysis::second_moments_origin,
           "[m^4] [[int eta^2, int eta zeta], [int eta zeta, int zeta^2]] dA about the origin, a 2 x 2 array "
           "(entry [0, 0] is SectionProperties.second_moment_eta: E times it is the chordwise stiffness)")
      .def("second_moments_centroid", &SectionAnalysis::second_moments_centroid,
           "[m^4] the same about the centroid (eta - eta_c, zeta - zeta_c)")
      .def("principal_axes", &SectionAnalysis::principal_axes, "PrincipalAxes (angle [rad], moment_1, moment_2 [m^4])")
      // torsion
      .def("torsion_constant", &SectionAnalysis::torsion_constant,
           "[m^4] Saint-Venant torsion constant J = int (eta^2 + zeta^2 + eta w_,zeta - zeta w_,eta) dA "
           "(G J = torsional stiffness)")
      .def("warping_constant", &SectionAnalysis::warping_constant,
           "[m^6] warping constant Gamma = int w^2 dA of warping() (Vlasov: E Gamma resists non-uniform warping; "
           "0 for a circle, b^3 t^3 / 144 for a thin strip)")
      .def("shear_centre", &SectionAnalysis::shear_centre,
           "[m] shear centre (eta_s, zeta_s), a 2-array, in Trefftz's definition (the pole of the warping function "
           "orthogonal to eta and zeta; independent of Poisson's ratio)")
      .def("warping", &SectionAnalysis::warping, py::arg("eta"), py::arg("zeta"),
           "[m^2] warping function per unit twist rate about the shear centre at (eta, zeta) [m], normalised to "
           "int w dA = 0: axial displacement u = phi' w(eta, zeta). Raises InputError if the point is not in the "
           "section (beyond a small tolerance). For many points: fields().")
      .def("torsion_shear_strain", &SectionAnalysis::torsion_shear_strain, py::arg("eta"), py::arg("zeta"),
           "[m] engineering shear strains (gamma_xi_eta, gamma_xi_zeta) per unit twist rate at (eta, zeta) [m], "
           "a 2-array")
      // flexure
      .def("shear_stress", &SectionAnalysis::shear_stress, py::arg("eta"), py::arg("zeta"),
           py::arg("along_zeta") = false,
           "[Pa/N = 1/m^2] shear stresses (tau_xi_eta, tau_xi_zeta) at (eta, zeta) [m], a 2-array, of a unit shear "
           "force along +eta (`along_zeta` False) or +zeta, through the flexural centre; independent of the moduli")
      .def("flexural_centre", &SectionAnalysis::flexural_centre,
           "[m] flexural centre, a 2-array: where the resultant of the flexure stresses acts; equal to "
           "shear_centre() for nu = 0, close to it otherwise")
      .def("shear_compliance", &SectionAnalysis::shear_compliance,
           "[1/m^2] shear compliance matrix F (2 x 2), F_ij = int tau_i . tau_j dA (shear strain energy per length "
           "= V^T F V / (2 G)); its inverse times G is the shear stiffness matrix")
      .def("shear_coefficients", &SectionAnalysis::shear_coefficients,
           "Energy shear coefficients (k_eta, k_zeta) = ((F^-1)_00 / A, (F^-1)_11 / A), a 2-array (Timoshenko k: "
           "A_s = k A; rectangle with nu = 0: 5/6, circle with nu = 0: 6/7)")
      .def("classical_shear_coefficients", &SectionAnalysis::classical_shear_coefficients,
           "The same for the flexure field without Poisson's ratio (nu = 0, from the same solve), a 2-array: the "
           "classical Timoshenko coefficients (rectangle 5/6, circle 6/7) that AnalysedSection.properties reports")
      // surface points
      .def("surface_coefficients",
           py::overload_cast<double, double, double, double, double>(&SectionAnalysis::surface_coefficients,
                                                                     py::const_),
           py::arg("eta"), py::arg("zeta"), py::arg("t_eta"), py::arg("t_zeta"), py::arg("shear_modulus"),
           "SurfaceCoefficients at a point (eta, zeta) [m] (normally on the surface) with tangent (t_eta, t_zeta) "
           "(normalised here; counter-clockwise for g > 0 on the outer surface); `shear_modulus` [Pa] > 0 scales h. "
           "Raises InputError if the point is not in the section, the tangent is zero or G <= 0.")
      .def("surface_coefficients",
           py::overload_cast<const SectionPoint&, double>(&SectionAnalysis::surface_coefficients, py::const_),
           py::arg("point"), py::arg("shear_modulus"),
           "The same at a SectionPoint (its position and tangent; its g is not used), e.g. CircleSection.at_angle(a).")
      .def("properties", &SectionAnalysis::properties,
           "The SectionProperties record of the beam model (about the origin; shear coefficients of this nu).")
      .def("fields", &fields, py::arg("eta"), py::arg("zeta"), py::arg("outside") = "raise",
           "The fields at many points, for plotting: `eta`, `zeta` [m] array-likes broadcast against each other "
           "(e.g. a meshgrid, or mesh.nodes[:, 0], mesh.nodes[:, 1]); returns a dict of arrays of that shape S: "
           "'warping' [m^2] (S; as warping()), 'torsion_shear_strain' [m] (S + (2,); gamma_xi_eta, gamma_xi_zeta "
           "per unit twist rate), 'shear_stress_eta' and 'shear_stress_zeta' [1/m^2] (S + (2,); tau_xi_eta, "
           "tau_xi_zeta of a unit shear force along +eta, +zeta) and 'inside' (bool, S). `outside`: 'raise' "
           "(InputError naming the first point not in the section) or 'nan' (NaN there, inside False). The loop "
           "runs in C++ with the GIL released.")
      .def("__repr__", [](const SectionAnalysis& s) {
        return "SectionAnalysis(n_elements=" + std::to_string(s.mesh().elements.size()) + ", area=" + num(s.area()) +
               ", J=" + num(s.torsion_constant()) + ", poisson_ratio=" + num(s.poisson_ratio()) + ")";
      });

  m.def("shape_of", &shape_of, py::arg("section"), py::arg("outline_points") = 400,
        "The shape of a Section of the beam model: a CircleSection, RectangleSection, HollowCircleSection, "
        "BoxSection or PolygonSection becomes its exact shape, a NacaSection its NacaShape, any other Section the "
        "PolygonShape of its outline(outline_points). Raises InputError if outline_points < 3 or the outline is not a valid polygon.");
  m.def(
      "analyse_section",
      [](const Section& section, const std::optional<SectionAnalysisOptions>& options,
         std::optional<double> poisson_ratio, std::optional<double> mesh_size, std::optional<int> min_layers) {
        const SectionAnalysisOptions o = options_of(options, poisson_ratio, mesh_size, min_layers);
        py::gil_scoped_release release;
        return analyse_section(section, o);
      },
      py::arg("section"), py::arg("options") = py::none(), py::kw_only(), py::arg("poisson_ratio") = py::none(),
      py::arg("mesh_size") = py::none(), py::arg("min_layers") = py::none(),
      "Shorthand: SectionAnalysis(shape_of(section), options) for a Section of the beam model (CircleSection, "
      "RectangleSection, NacaSection); the keywords override the options' fields as in SectionAnalysis.");

  py::class_<AnalysedSection, Section, std::shared_ptr<AnalysedSection>>(
      m, "AnalysedSection",
      "A Section whose J, shear coefficients and torsion coefficients g come from the cross-section analysis "
      "(what a config's section is unless `coefficients: closed_form`); shape, outline, sensor placement, area "
      "and moments are those of its geometry (a polygon's: the FE's).")
      .def(py::init([](std::shared_ptr<const Section> geometry, const std::optional<SectionAnalysisOptions>& options,
                       std::optional<double> poisson_ratio, std::optional<double> mesh_size,
                       std::optional<int> min_layers) {
             const SectionAnalysisOptions o = options_of(options, poisson_ratio, mesh_size, min_layers);
             py::gil_scoped_release release;
             return std::make_shared<AnalysedSection>(std::move(geometry), o);
           }),
           py::arg("geometry"), py::arg("options") = py::none(), py::kw_only(), py::arg("poisson_ratio") = py::none(),
           py::arg("mesh_size") = py::none(), py::arg("min_layers") = py::none(),
           "Analyses `geometry` (a CircleSection, RectangleSection, NacaSection, HollowCircleSection, BoxSection or "
           "PolygonSection) once; the keywords as in SectionAnalysis. Raises InputError as SectionAnalysis does.")
      .def_property_readonly("analysis", &AnalysedSection::analysis, py::return_value_policy::reference_internal,
                             "The SectionAnalysis behind the coefficients.");
}

}  // namespace beamsense::python
