// Meshes of section_mesh.hpp: areas, orientation, boundary, element quality, mesh-size control.
#include <cmath>
#include <numbers>
#include <string>
#include <utility>
#include <vector>

#include <gtest/gtest.h>

#include "beamsense/core/error.hpp"
#include "beamsense/section/section_mesh.hpp"

using namespace beamsense;

namespace {
constexpr double kPi = std::numbers::pi;

double boundary_length(const SectionMesh& m) {
  double l = 0.0;
  for (const auto& e : m.boundary_edges) l += (m.nodes.col(e[1]) - m.nodes.col(e[0])).norm();
  return l;
}

/// Every element counter-clockwise with a positive Jacobian at its corners.
void expect_valid(const SectionMesh& m) {
  for (const auto& e : m.elements) {
    const Eigen::Vector2d a = m.nodes.col(e[0]), b = m.nodes.col(e[1]), c = m.nodes.col(e[2]);
    const Eigen::Vector2d ab = b - a, ac = c - a;
    EXPECT_GT(ab.x() * ac.y() - ab.y() * ac.x(), 0.0);
  }
}
}  // namespace

TEST(SectionMesh, MappedShapesHaveTheirExactAreas) {
  MeshOptions o;
  o.size = 0.004;
  const SectionMesh c = mesh_section(CircleShape{0.1}, o);
  expect_valid(c);
  EXPECT_NEAR(c.area(), kPi * 0.0025, 1e-6 * kPi * 0.0025);  // curved sides: error ~ h^4
  EXPECT_NEAR(boundary_length(c), kPi * 0.1, 1e-3 * kPi * 0.1);
  EXPECT_GT(c.min_quality(), 0.3);
  const SectionMesh r = mesh_section(RectangleShape{0.1, 0.02}, o);
  expect_valid(r);
  EXPECT_NEAR(r.area(), 0.002, 1e-15);
  EXPECT_NEAR(boundary_length(r), 0.24, 1e-12);
  const SectionMesh b = mesh_section(BoxShape{0.1, 0.06, 0.002, 0.003}, o);
  expect_valid(b);
  EXPECT_NEAR(b.area(), 0.006 - 0.096 * 0.054, 1e-15);
  EXPECT_NEAR(boundary_length(b), 0.32 + 2 * (0.096 + 0.054), 1e-12);  // outer and hole
  const SectionMesh h = mesh_section(HollowCircleShape{0.1, 0.08}, o);
  expect_valid(h);
  EXPECT_NEAR(h.area(), kPi * (0.0025 - 0.0016), 1e-6 * kPi * 0.0009);
}

TEST(SectionMesh, WallsGetTheLeastNumberOfLayers) {
  MeshOptions o;
  o.size = 0.05;  // much larger than the walls
  o.min_layers = 3;
  const SectionMesh b = mesh_section(BoxShape{0.1, 0.06, 0.002, 0.002}, o);
  expect_valid(b);
  // Nodes on the line eta = 0 in the lower flange: 2 * layers + 1 (with mid-side nodes).
  int count = 0;
  for (Eigen::Index i = 0; i < b.nodes.cols(); ++i) {
    if (std::abs(b.nodes(0, i)) < 1e-12 && b.nodes(1, i) < -0.028 + 1e-12) ++count;
  }
  EXPECT_EQ(count, 7);
}

TEST(SectionMesh, PolygonWithHoleByDelaunay) {
  PolygonShape p;
  p.outer = {{0, 0}, {0.1, 0}, {0.1, 0.05}, {0.06, 0.05}, {0.06, 0.02}, {0.0, 0.02}};  // an L, any orientation
  p.holes = {{{0.07, 0.01}, {0.09, 0.01}, {0.09, 0.03}, {0.07, 0.03}}};
  MeshOptions o;
  o.size = 0.003;
  const SectionMesh m = mesh_section(p, o);
  expect_valid(m);
  EXPECT_NEAR(m.area(), 0.1 * 0.02 + 0.04 * 0.03 - 0.02 * 0.02, 1e-15);
  EXPECT_NEAR(boundary_length(m), 2 * (0.1 + 0.05) + 4 * 0.02, 1e-12);
  EXPECT_GT(m.min_quality(), 0.25);
  // Refining the size raises the element count about as 1/size^2.
  o.size = 0.0015;
  const SectionMesh f = mesh_section(p, o);
  EXPECT_GT(f.elements.size(), 3 * m.elements.size());
}

TEST(SectionMesh, NacaAirfoilMeshIsValid) {
  MeshOptions o;
  o.size = 0.01;
  const SectionMesh m = mesh_section(NacaShape{"4412", 0.5, 0.3}, o);
  expect_valid(m);
  EXPECT_GT(m.elements.size(), 100u);
  EXPECT_THROW(mesh_section(NacaShape{"4412", -1.0, 0.3}, o), InputError);
}

TEST(SectionMesh, DefaultSize) {
  EXPECT_DOUBLE_EQ(default_mesh_size(CircleShape{0.24}), 0.01);
  const SectionMesh m = mesh_section(RectangleShape{0.08, 0.08});
  EXPECT_EQ(m.elements.size(), 2u * 16 * 16);  // min side / 16
  EXPECT_DOUBLE_EQ(default_mesh_size(RectangleShape{0.0127, 0.003175}), 0.003175 / 16);
  // A 200:1 shim: min side / 16 would be about 100 000 triangles, past the limit; the default
  // is capped so that it meshes.
  const SectionMesh shim = mesh_section(RectangleShape{0.05, 0.00025});
  EXPECT_LE(shim.elements.size(), 45000u);
  EXPECT_GE(shim.elements.size(), 30000u);
}

namespace beamsense {
namespace {

TEST(SectionMesh, ElementLimitRefusesTinySizesAndHugePolygonsBeforeMeshing) {
  // The estimate is checked against the meshes actually made (within a factor 3 either way),
  // then the limit: a size that would give too many elements is refused, the message says why.
  const std::vector<std::pair<SectionShape, double>> cases{
      {CircleShape{0.05}, 0.002},
      {HollowCircleShape{0.1, 0.09}, 0.002},
      {RectangleShape{0.05, 0.01}, 0.001},
      {BoxShape{0.1, 0.06, 0.002, 0.002}, 0.002},
      {NacaShape{"0012", 0.3, 0.25}, 0.005},
      {PolygonShape{{{0, 0}, {0.04, 0}, {0.04, 0.02}, {0, 0.02}}, {}}, 0.002}};
  for (const auto& [shape, size] : cases) {
    MeshOptions o;
    o.size = size;
    const auto made = static_cast<double>(mesh_section(shape, o).elements.size());
    o.max_elements = static_cast<int>(made / 3);  // the estimate is above a third of the mesh
    EXPECT_THROW(mesh_section(shape, o), InputError) << made;
    o.max_elements = static_cast<int>(3 * made);  // and below three times it
    EXPECT_NO_THROW(mesh_section(shape, o)) << made;
  }
  MeshOptions tiny;
  tiny.size = 1e-7;
  try {
    mesh_section(CircleShape{0.05}, tiny);
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("more than the limit of 100000"), std::string::npos) << e.what();
  }
  // A polygon of 60000 vertices is refused whatever the size (two elements per vertex at least).
  PolygonShape many;
  for (int i = 0; i < 60000; ++i) {
    const double a = 2 * std::numbers::pi * i / 60000;
    many.outer.emplace_back(std::cos(a), std::sin(a));
  }
  MeshOptions coarse;
  coarse.size = 0.5;
  EXPECT_THROW(mesh_section(many, coarse), InputError);
}

}  // namespace
}  // namespace beamsense
