#pragma once
/// @file geometry.hpp
/// Layer core: the beam (length, built-in twist) and its cross-sections.
/// Frames (CONVENTIONS.md): section frame (eta, zeta) with origin on the elastic axis,
/// rotated from the global (Y chordwise toward the leading edge, Z flapwise) by the
/// built-in twist theta(xi) about +xi. Surface tangents are t = xi_hat x n (n the
/// outward normal): counter-clockwise in the (eta, zeta) plane seen from the tip.
#include <memory>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

#include "beamsense/core/enum_names.hpp"

namespace beamsense {

namespace detail {
class CubicSpline;  // src/spline.hpp
}

/// A point of a cross-section where a sensor sits, with what the inverse needs of it.
struct SectionPoint {
  double eta = 0.0;     ///< [m] position along eta from the elastic axis
  double zeta = 0.0;    ///< [m] position along zeta from the elastic axis
  double t_eta = 0.0;   ///< unit surface tangent, eta component (counter-clockwise)
  double t_zeta = 0.0;  ///< unit surface tangent, zeta component
  /// [m] torsion coefficient: engineering shear strain along the tangent per unit
  /// elastic twist rate, gamma = g * phi' (CONVENTIONS.md; circle: g = R).
  double g = 0.0;
  /// [1/N] engineering shear strain along the tangent per newton of transverse shear force
  /// along +eta (+zeta) through the flexural centre: gamma = g phi' + h_eta V_eta + h_zeta V_zeta
  /// (docs/method.md "Transverse shear"). From the section analysis and G; 0: the thesis's model.
  double h_eta = 0.0;
  double h_zeta = 0.0;  ///< [1/N]
};

/// Geometric and stiffness-related properties of a homogeneous section, in the section frame.
struct SectionProperties {
  double area = 0.0;               ///< [m^2]
  double second_moment_eta = 0.0;  ///< [m^4] integral of eta^2 dA (chordwise bending: E * this)
  double second_moment_zeta = 0.0; ///< [m^4] integral of zeta^2 dA (flapwise bending)
  double product_moment = 0.0;     ///< [m^4] integral of eta*zeta dA about the elastic axis
  double centroid_eta = 0.0;       ///< [m] centroid offset from the elastic axis
  double centroid_zeta = 0.0;      ///< [m]
  double torsion_constant = 0.0;   ///< [m^4] Saint-Venant J (G*J = torsional stiffness)
  double shear_coefficient_eta = 0.0;   ///< Timoshenko k for shear along eta (A_s = k A)
  double shear_coefficient_zeta = 0.0;  ///< Timoshenko k for shear along zeta
};

/// A cross-section: places sensors and gives its torsion coefficient and properties.
class Section {
 public:
  virtual ~Section() = default;
  /// The config's name of the type: "circle", "rectangle", "naca", "hollow_circle", "box" or
  /// "polygon".
  virtual std::string_view type() const = 0;
  /// The section that defines the shape and the sensor placement: this one, or, for a section
  /// whose coefficients come from elsewhere (the section layer's `AnalysedSection`), the one it
  /// wraps. Code that needs the concrete type casts `geometry()`, never the section itself.
  virtual const Section& geometry() const { return *this; }
  /// Properties about the elastic axis (Poisson ratio nu enters the shear coefficients).
  virtual SectionProperties properties(double poisson_ratio) const = 0;
  /// Torsion coefficient g at a point (eta, zeta) for shear along the unit tangent
  /// (t_eta, t_zeta): from the section's warping (Prandtl stress function), or the
  /// documented estimate of the section type.
  virtual double torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const = 0;
  /// [1/N] (h_eta, h_zeta) of SectionPoint at a surface point with unit tangent, for the shear
  /// modulus G [Pa]. The closed-form sections have none: (0, 0), the thesis's gamma = g phi';
  /// the section analysis (AnalysedSection) gives them.
  virtual std::pair<double, double> shear_force_coefficients(double /*eta*/, double /*zeta*/, double /*t_eta*/,
                                                             double /*t_zeta*/, double /*G*/) const {
    return {0.0, 0.0};
  }
  /// Closed outline of the section, counter-clockwise, in the section frame [m]
  /// (`count` points; used by plots and meshers).
  virtual std::vector<std::pair<double, double>> outline(int count) const = 0;
  /// [m] length of the outline (default: of the polygon of outline(2000)).
  virtual double perimeter() const;
  /// The surface point at arc length s [m] from the outline's first point, counter-clockwise
  /// (s wraps around), with its tangent and g: surface_at_arc(s) with torsion_coefficient's g.
  SectionPoint at_arc(double s) const;
  /// The position and tangent of that point, g left 0 (default: on the polygon of
  /// outline(2000); the circles' are exact).
  virtual SectionPoint surface_at_arc(double s) const;
  /// [m] arc length of the outline point nearest to (eta, zeta).
  virtual double arc_position(double eta, double zeta) const;
};

/// Solid circle of diameter d centred on the elastic axis (Saint-Venant: no warping, g = R).
class CircleSection final : public Section {
 public:
  /// @throws InputError if diameter <= 0
  explicit CircleSection(double diameter);
  std::string_view type() const override { return "circle"; }
  SectionProperties properties(double poisson_ratio) const override;
  double torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const override;
  std::vector<std::pair<double, double>> outline(int count) const override;
  double perimeter() const override;  ///< pi d, exactly
  SectionPoint surface_at_arc(double s) const override;
  double arc_position(double eta, double zeta) const override;
  /// Surface point at angle a [rad] from +eta toward +zeta.
  SectionPoint at_angle(double angle_rad) const;
  double diameter() const { return diameter_; }

 private:
  double diameter_;
};

/// Solid rectangle centred on the elastic axis: width along eta, thickness along zeta.
/// g from the Saint-Venant series solution of the rectangle (not the geometric formula).
class RectangleSection final : public Section {
 public:
  enum class Side { top, bottom, left, right };  ///< top: zeta = +T/2; right: eta = +W/2
  /// @throws InputError if width or thickness <= 0
  RectangleSection(double width, double thickness);
  std::string_view type() const override { return "rectangle"; }
  SectionProperties properties(double poisson_ratio) const override;
  double torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const override;
  std::vector<std::pair<double, double>> outline(int count) const override;
  /// Surface point on a side, `offset` [m] from the side's middle (along +eta for
  /// top/bottom, along +zeta for left/right).
  /// @throws InputError if |offset| exceeds the half side.
  SectionPoint on_side(Side side, double offset) const;
  double width() const { return width_; }
  double thickness() const { return thickness_; }

 private:
  double width_, thickness_;
};
inline constexpr EnumNameTable<RectangleSection::Side, 4> kRectangleSideNames{
    {{RectangleSection::Side::top, "top"},
     {RectangleSection::Side::bottom, "bottom"},
     {RectangleSection::Side::left, "left"},
     {RectangleSection::Side::right, "right"}}};

/// Solid NACA 4- or 5-digit airfoil section (closed trailing edge), chord along eta with the
/// leading edge toward +eta, elastic axis at `elastic_axis` x chord from the leading edge.
class NacaSection final : public Section {
 public:
  enum class Surface { upper, lower };
  /// @throws InputError for an unknown code, chord <= 0 or elastic_axis outside [0, 1]
  NacaSection(std::string code, double chord, double elastic_axis);
  std::string_view type() const override { return "naca"; }
  SectionProperties properties(double poisson_ratio) const override;
  double torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const override;
  std::vector<std::pair<double, double>> outline(int count) const override;
  /// Surface point at chord fraction x (0 = leading edge, 1 = trailing edge).
  /// @throws InputError if x is outside [0, 1]
  SectionPoint on_surface(double chord_fraction, Surface surface) const;
  const std::string& code() const { return code_; }
  double chord() const { return chord_; }
  double elastic_axis() const { return elastic_axis_; }

 private:
  std::string code_;
  double chord_, elastic_axis_;
  // Camber-line parameters decoded from the code (see geometry.cpp).
  double thickness_ratio_ = 0.0;
  int digits_ = 4;
  double m_ = 0.0, p_ = 0.0, k1_ = 0.0, k2_over_k1_ = 0.0;
  bool reflex_ = false;
};
inline constexpr EnumNameTable<NacaSection::Surface, 2> kNacaSurfaceNames{
    {{NacaSection::Surface::upper, "upper"}, {NacaSection::Surface::lower, "lower"}}};

/// Tube centred on the elastic axis: outer diameter D, inner diameter d < D. Saint-Venant: no
/// warping, g = eta t_zeta - zeta t_eta (outer surface: R; inner surface, whose tangent runs
/// clockwise: -r). outline() and the arc length are those of the outer circle.
class HollowCircleSection final : public Section {
 public:
  enum class Wall { outer, inner };
  /// @throws InputError unless 0 < inner_diameter < outer_diameter (both finite)
  HollowCircleSection(double outer_diameter, double inner_diameter);
  std::string_view type() const override { return "hollow_circle"; }
  /// Exact area, moments and J = pi (D^4 - d^4)/32; Cowper's (1966) shear coefficient of a tube.
  SectionProperties properties(double poisson_ratio) const override;
  /// @throws InputError for a point outside the wall
  double torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const override;
  std::vector<std::pair<double, double>> outline(int count) const override;
  double perimeter() const override;  ///< pi D
  SectionPoint surface_at_arc(double s) const override;
  double arc_position(double eta, double zeta) const override;
  /// Surface point of a wall at angle a [rad] from +eta toward +zeta.
  SectionPoint at_angle(double angle_rad, Wall wall = Wall::outer) const;
  double outer_diameter() const { return outer_; }
  double inner_diameter() const { return inner_; }

 private:
  double outer_, inner_;
};
inline constexpr EnumNameTable<HollowCircleSection::Wall, 2> kHollowCircleWallNames{
    {{HollowCircleSection::Wall::outer, "outer"}, {HollowCircleSection::Wall::inner, "inner"}}};

/// Closed rectangular box (a spar) centred on the elastic axis: outer width W along eta, outer
/// height H along zeta; side walls (at eta = +-W/2) of thickness t_s, flanges (at zeta = +-H/2)
/// of thickness t_f. Closed forms: exact area and moments; J and g by Bredt's thin-walled
/// theory (J = 4 A_m^2 / sum(s/t), g = J / (2 A_m t) along the wall's circulation), which is
/// O(t/H) off at the corners (docs/section.md); the section layer's analysis replaces them.
class BoxSection final : public Section {
 public:
  using Side = RectangleSection::Side;
  /// @throws InputError unless all sizes are finite, > 0, and 2 t_s < W, 2 t_f < H
  BoxSection(double width, double height, double side_wall, double flange_wall);
  std::string_view type() const override { return "box"; }
  SectionProperties properties(double poisson_ratio) const override;
  /// @throws InputError for a point outside the walls
  double torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const override;
  /// The outer rectangle (as RectangleSection::outline).
  std::vector<std::pair<double, double>> outline(int count) const override;
  /// Outer surface point on a side, `offset` [m] from the side's middle (as RectangleSection).
  /// @throws InputError if |offset| exceeds the half side
  SectionPoint on_side(Side side, double offset) const;
  double width() const { return width_; }
  double height() const { return height_; }
  double side_wall() const { return side_wall_; }
  double flange_wall() const { return flange_wall_; }

 private:
  double width_, height_, side_wall_, flange_wall_;
};

/// A solid closed polygon given by its vertices in the section frame [m] (a real blade section,
/// say), with optional polygonal holes. The vertices are kept as given, the outer boundary turned
/// counter-clockwise and every hole clockwise. Area and moments are exact (Green's theorem);
/// there is no closed form for J or g: properties() and torsion_coefficient() throw, and a
/// polygon is used through the section layer's `AnalysedSection` (the config does so).
class PolygonSection final : public Section {
 public:
  using Loop = std::vector<std::pair<double, double>>;
  /// @throws InputError for fewer than 3 vertices, a non-finite coordinate or a zero area
  /// (self-intersection and holes are checked by the section layer's mesher)
  explicit PolygonSection(Loop outer, std::vector<Loop> holes = {});
  std::string_view type() const override { return "polygon"; }
  /// @throws InputError always: no closed-form torsion constant (use AnalysedSection)
  SectionProperties properties(double poisson_ratio) const override;
  /// @throws InputError always: no closed-form torsion coefficient (use AnalysedSection)
  double torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const override;
  /// The outer vertices, counter-clockwise (`count` is ignored: the polygon is exact).
  std::vector<std::pair<double, double>> outline(int count) const override;
  const Loop& outer() const { return outer_; }
  const std::vector<Loop>& holes() const { return holes_; }
  /// [m^2] area, and the moments about the origin [m^3, m^4], of the polygon with its holes.
  double area() const;

 private:
  Loop outer_;
  std::vector<Loop> holes_;
};

/// Built-in twist theta(xi) [rad] about +xi and its rate theta' [rad/m].
class Twist {
 public:
  Twist() = default;  ///< zero twist
  static Twist constant(double theta);
  /// Linear from theta_root at xi = 0 to theta_tip at xi = length.
  static Twist linear(double theta_root, double theta_tip, double length);
  /// Tabulated [xi (m), theta (rad)], xi strictly increasing, at least 2 points; interpolated
  /// by a not-a-knot cubic spline (linear for 2 points, clamped to the end values outside).
  /// @throws InputError for fewer than 2 points or non-increasing xi
  static Twist table(std::vector<double> xi, std::vector<double> theta);
  double theta(double xi) const;
  double rate(double xi) const;  ///< theta'(xi)

 private:
  enum class Kind { constant, linear, table } kind_ = Kind::constant;
  double a_ = 0.0, b_ = 0.0;  // constant: theta = a; linear: theta = a + b xi
  std::shared_ptr<const detail::CubicSpline> table_;  // table: the interpolating spline
};

/// Section-frame bending stiffness about the centroid [N m^2]: E times [[int eta^2, int eta zeta],
/// [int eta zeta, int zeta^2]] dA, eta and zeta measured from the centroid. It turns curvature
/// slopes into shear forces, V = -EI a' (docs/method.md "Transverse shear"); all zero: unknown.
struct BendingStiffness {
  double eta = 0.0;      ///< E I_eta (chordwise bending)
  double zeta = 0.0;     ///< E I_zeta (flapwise bending)
  double product = 0.0;  ///< E I_eta_zeta
  bool known() const { return eta > 0.0 && zeta > 0.0; }
};

/// The beam: length and built-in twist. Root clamped at xi = 0, tip at xi = length.
struct Beam {
  double length = 1.0;  ///< [m]
  Twist twist;
  /// Uniform along the span; used only by the transverse-shear term of the shear gauges.
  BendingStiffness bending_stiffness;
};

}  // namespace beamsense
