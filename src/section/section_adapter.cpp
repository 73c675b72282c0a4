// Adapter from the sections of geometry.hpp to the shapes of the section analysis.
#include <cmath>
#include <memory>
#include <string>
#include <utility>

#include "beamsense/core/error.hpp"
#include "beamsense/core/geometry.hpp"
#include "beamsense/section/section_analysis.hpp"

namespace beamsense {

SectionShape shape_of(const Section& any, int outline_points) {
  const Section& section = any.geometry();
  if (const auto* c = dynamic_cast<const CircleSection*>(&section)) return CircleShape{c->diameter()};
  if (const auto* r = dynamic_cast<const RectangleSection*>(&section)) {
    return RectangleShape{r->width(), r->thickness()};
  }
  if (const auto* n = dynamic_cast<const NacaSection*>(&section)) {
    return NacaShape{n->code(), n->chord(), n->elastic_axis()};
  }
  if (const auto* h = dynamic_cast<const HollowCircleSection*>(&section)) {
    return HollowCircleShape{h->outer_diameter(), h->inner_diameter()};
  }
  if (const auto* b = dynamic_cast<const BoxSection*>(&section)) {
    return BoxShape{b->width(), b->height(), b->side_wall(), b->flange_wall()};
  }
  if (const auto* p = dynamic_cast<const PolygonSection*>(&section)) {
    PolygonShape polygon;
    for (const auto& [eta, zeta] : p->outer()) polygon.outer.emplace_back(eta, zeta);
    for (const auto& hole : p->holes()) {
      auto& h = polygon.holes.emplace_back();
      for (const auto& [eta, zeta] : hole) h.emplace_back(eta, zeta);
    }
    validate_polygon(polygon);
    return polygon;
  }
  if (outline_points < 3) {
    throw InputError("section outline points = " + std::to_string(outline_points) + ": expected at least 3");
  }
  PolygonShape polygon;
  for (const auto& [eta, zeta] : section.outline(outline_points)) polygon.outer.emplace_back(eta, zeta);
  validate_polygon(polygon);
  return polygon;
}

SectionAnalysis analyse_section(const Section& section, const SectionAnalysisOptions& options) {
  return SectionAnalysis(shape_of(section), options);
}

namespace {
const Section& require_geometry(const std::shared_ptr<const Section>& geometry) {
  if (!geometry) throw InputError("analysed section: no geometry: expected a section");
  return *geometry;
}
}  // namespace

AnalysedSection::AnalysedSection(std::shared_ptr<const Section> geometry, const SectionAnalysisOptions& options)
    : geometry_(std::move(geometry)),
      options_(options),
      analysis_(analyse_section(require_geometry(geometry_), options)) {}

SectionProperties AnalysedSection::properties(double poisson_ratio) const {
  if (!(std::isfinite(poisson_ratio) && poisson_ratio > -1.0 && poisson_ratio <= 0.5)) {
    throw InputError("Poisson ratio nu = " + std::to_string(poisson_ratio) + ": expected -1 < nu <= 0.5");
  }
  // Area, moments and centroid: the geometry's exact integrals (the FE's are exact only on
  // straight-sided elements, e.g. 1e-6 off for a circle at the default mesh); a polygon has
  // only the FE's, exact there. J and k: the analysis.
  SectionProperties p = analysis_.properties();
  if (dynamic_cast<const PolygonSection*>(geometry_.get()) == nullptr) {
    const SectionProperties exact = geometry_->properties(poisson_ratio);
    p.area = exact.area;
    p.second_moment_eta = exact.second_moment_eta;
    p.second_moment_zeta = exact.second_moment_zeta;
    p.product_moment = exact.product_moment;
    p.centroid_eta = exact.centroid_eta;
    p.centroid_zeta = exact.centroid_zeta;
  }
  const Eigen::Vector2d k = analysis_.classical_shear_coefficients();
  p.shear_coefficient_eta = k.x();
  p.shear_coefficient_zeta = k.y();
  return p;
}

double AnalysedSection::torsion_coefficient(double eta, double zeta, double t_eta, double t_zeta) const {
  return analysis_.surface_coefficients(eta, zeta, t_eta, t_zeta, 1.0).g;
}

std::pair<double, double> AnalysedSection::shear_force_coefficients(double eta, double zeta, double t_eta,
                                                                    double t_zeta, double G) const {
  const SurfaceCoefficients c = analysis_.surface_coefficients(eta, zeta, t_eta, t_zeta, G);
  return {c.h_eta, c.h_zeta};
}

}  // namespace beamsense
