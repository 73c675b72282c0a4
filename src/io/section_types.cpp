// The section types of a config, one entry each (section_types.hpp, docs/config.md).
#include "section_types.hpp"

#include <cmath>
#include <numbers>

#include "beamsense/core/error.hpp"
#include "beamsense/io/text.hpp"

namespace beamsense::io_detail {
namespace {

std::shared_ptr<const Section> parse_circle(const Value& v) {
  static constexpr std::string_view keys[] = {"type", "diameter"};
  v.check_keys(keys, "a circle {type: circle, diameter: d}");
  const double diameter = v.positive("diameter", "the diameter in m (a number > 0)");
  return v.located("a circle", [&] { return std::make_shared<const CircleSection>(diameter); });
}

std::shared_ptr<const Section> parse_rectangle(const Value& v) {
  static constexpr std::string_view keys[] = {"type", "width", "thickness"};
  v.check_keys(keys, "a rectangle {type: rectangle, width: W, thickness: T}");
  const double width = v.positive("width", "the width (along eta) in m (a number > 0)");
  const double thickness = v.positive("thickness", "the thickness (along zeta) in m (a number > 0)");
  return v.located("a rectangle", [&] { return std::make_shared<const RectangleSection>(width, thickness); });
}

std::shared_ptr<const Section> parse_naca(const Value& v) {
  static constexpr std::string_view keys[] = {"type", "code", "chord", "elastic_axis"};
  v.check_keys(keys, "a NACA section {type: naca, code: \"23012\", chord: c, elastic_axis: 0.25}");
  constexpr std::string_view code_form = "a NACA 4-digit code such as \"0012\" or 5-digit code such as \"23012\"";
  const Value code_value = v.require("code", code_form);
  const std::string code = code_value.text(code_form);  // NacaSection checks the digits
  const double chord = v.positive("chord", "the chord in m (a number > 0)");
  const Value ea = v.get("elastic_axis");
  const double elastic_axis =
      ea.present() ? ea.number_where(unit_interval, "a chord fraction from the leading edge in [0, 1]") : 0.25;
  return code_value.located(code_form,
                            [&] { return std::make_shared<const NacaSection>(code, chord, elastic_axis); });
}

SectionPoint place_on_circle(const Value& v, const Section& section, bool& placed) {
  const auto& circle = static_cast<const CircleSection&>(section);
  const Value angle = v.get("angle_deg");
  if (!angle.present()) return {};
  placed = true;
  // A non-finite angle (.nan, .inf, or 1e308 degrees, infinite in radians) would give a NaN
  // position with no location: name the file, line and sensor.
  constexpr std::string_view form = "a finite angle in degrees";
  const std::string text = angle.text(form);
  double deg = 0.0;
  const bool number = parse_decimal(text, deg) == std::errc() && std::isfinite(deg);
  const double rad = deg * std::numbers::pi / 180.0;
  if (!number || !std::isfinite(rad)) {
    const Value id = v.get("id");
    const std::string who =
        id.present() && id.is_scalar() ? fmt::format("sensor '{}': ", quoted_excerpt(id.text(""))) : std::string();
    angle.fail(fmt::format("{}angle '{}' is not {}", who, quoted_excerpt(text), number ? "finite in radians" : "a finite number"),
               form);
  }
  return circle.at_angle(rad);
}

SectionPoint place_on_rectangle(const Value& v, const Section& section, bool& placed) {
  const auto& rect = static_cast<const RectangleSection&>(section);
  if (!v.has("side") && !v.has("offset")) return {};
  placed = true;
  const auto side = v.require("side", one_of(enum_names(kRectangleSideNames))).choice(kRectangleSideNames, "side");
  constexpr std::string_view expected = "an offset in m from the middle of the side, within half the side";
  const Value offset_value = v.get("offset");
  const double offset = offset_value.present() ? offset_value.number(expected) : 0.0;
  return offset_value.located(expected, [&] { return rect.on_side(side, offset); });
}

SectionPoint place_on_airfoil(const Value& v, const Section& section, bool& placed) {
  const auto& naca = static_cast<const NacaSection&>(section);
  if (!v.has("chord_fraction") && !v.has("surface")) return {};
  placed = true;
  constexpr std::string_view fraction_form = "a chord fraction in [0, 1] (0 = leading edge)";
  const Value x = v.require("chord_fraction", fraction_form);
  const double fraction = x.number(fraction_form);
  const auto surface =
      v.require("surface", one_of(enum_names(kNacaSurfaceNames))).choice(kNacaSurfaceNames, "surface");
  return x.located(fraction_form, [&] { return naca.on_surface(fraction, surface); });
}


std::optional<std::pair<double, double>> no_tangent(const Section&, double, double) { return std::nullopt; }

}  // namespace

// The casts in the entries are safe: section_type_of finds the entry by the section's type(),
// and only the entry's own parse makes sections of that type.
const std::vector<SectionType>& section_types() {
  static const std::vector<SectionType> types{
      {"circle", parse_circle, {"angle_deg"}, "angle_deg (from +eta toward +zeta)", place_on_circle,
       [](const Section& s, double eta, double zeta) -> std::optional<std::pair<double, double>> {
         if (eta == 0.0 && zeta == 0.0) return std::nullopt;
         // The tangent of the circle through the point (radial normal).
         const SectionPoint p = static_cast<const CircleSection&>(s).at_angle(std::atan2(zeta, eta));
         return std::pair{p.t_eta, p.t_zeta};
       }},
      {"rectangle", parse_rectangle, {"side", "offset"},
       "side (top|bottom|left|right) and offset (m from the side's middle)", place_on_rectangle, no_tangent},
      {"naca", parse_naca, {"chord_fraction", "surface"},
       "chord_fraction (0 = leading edge) and surface (upper|lower)", place_on_airfoil, no_tangent},
  };
  return types;
}

const SectionType& section_type_of(const Section& section) {
  for (const SectionType& t : section_types())
    if (t.name == section.type()) return t;
  throw InvariantError(fmt::format("section type '{}' has no entry in src/io/section_types.cpp", section.type()));
}

std::shared_ptr<const Section> parse_section(const Value& v) {
  std::vector<std::string_view> names;
  for (const SectionType& t : section_types()) names.push_back(t.name);
  const std::string form = fmt::format("a map {{type: {}, ...}}", fmt::join(names, "|"));
  v.expect_map(form);
  const Value type = v.require("type", one_of(names));
  const std::string name = type.text(one_of(names));
  for (const SectionType& t : section_types())
    if (t.name == name) return t.parse(v);
  type.fail(fmt::format("unknown section type '{}'{}", quoted_excerpt(name), suggestion(name, names)), one_of(names));
}

}  // namespace beamsense::io_detail
