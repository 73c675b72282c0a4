// beamsense compare: a reconstructed shape CSV against a truth shape CSV, one frame: per point
// the error of v, w, phi relative to the largest |x_ref| of that quantity along the span, and
// the per-point relative error |x - x_ref| / |x_ref| of CONVENTIONS.md where the reference is
// not negligible (near the clamped root x_ref -> 0 and that ratio means nothing).
#include <algorithm>
#include <cmath>
#include <cstdio>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "beamsense/io/config.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/core/error.hpp"
#include "common.hpp"

namespace beamsense::cli {
namespace {

struct CompareOptions {
  std::string shape, truth, config;
  double time = 0.0;
  CLI::Option* time_option = nullptr;
};

void setup(CLI::App& sub, CompareOptions& o) {
  sub.add_option("--shape", o.shape, "shape CSV to check (time [s], xi [m], v [m], w [m], phi [rad])")->required();
  sub.add_option("--truth", o.truth, "reference shape CSV, same columns (e.g. from simulate --truth)")->required();
  o.time_option = sub.add_option("--time", o.time, "frame to compare, by its time [s] (default: the first frame)");
  add_config_option(sub, o.config, false);
  sub.get_option("--config")
      ->description("YAML configuration; when given, the summary line covers its stations only "
                    "(default: every compared point)");
}

/// Same time or span position, as written by two programs (shortest round-trip numbers).
bool same(double a, double b) { return std::abs(a - b) <= 1e-9 * std::max({1.0, std::abs(a), std::abs(b)}); }

/// Below this fraction of the span maximum a reference is negligible: the point-wise error
/// would divide by (almost) nothing, e.g. a root value of 1e-18 m, and is not printed; the
/// span-relative error still covers the point.
constexpr double kNegligible = 1e-3;

/// The span maximum of |x_ref| of v, w, phi. NaN references are left out (fmax), so that one
/// failed truth point does not hide the errors of the others; its own error is still NaN.
struct SpanMax {
  double v = 0.0, w = 0.0, phi = 0.0;
  void add(const ShapeRow& ref) {
    v = std::fmax(v, std::abs(ref.v));
    w = std::fmax(w, std::abs(ref.w));
    phi = std::fmax(phi, std::abs(ref.phi));
  }
};

/// Error [%] relative to the span maximum; empty when the quantity is zero along the span,
/// except at a failed point (NaN), which must show whatever the scale.
std::optional<double> span_error(double x, double ref, double span_max) {
  const double gap = std::abs(x - ref);
  if (std::isnan(gap)) return gap;
  if (span_max == 0.0) return std::nullopt;
  return gap / span_max * 100.0;
}

/// Point-wise relative error [%]; empty where the reference is negligible (or zero).
std::optional<double> point_error(double x, double ref, double span_max) {
  if (span_max == 0.0 || !(std::abs(ref) >= kNegligible * span_max)) return std::nullopt;
  return std::abs(x - ref) / std::abs(ref) * 100.0;
}

std::string format_error(std::optional<double> e) { return e ? fmt::format("{:.4f}", *e) : std::string("-"); }

/// The largest error seen, and where (NaN wins: a failed point must show); the quantities
/// left out because their reference is zero along the span are named.
struct Worst {
  std::optional<double> value;
  std::string where, zero;
  void add(std::optional<double> e, const char* what, double xi) {
    if (!e) return;
    const bool larger = !value || (!std::isnan(*value) && (std::isnan(*e) || *e > *value));
    if (!larger) return;
    value = e;
    where = fmt::format("{} at xi = {} m", what, xi);
  }
  void zero_reference(const char* what) { zero += fmt::format("{}{}_ref", zero.empty() ? "" : ", ", what); }
  std::string text() const {
    if (!value) return "- (reference is zero)";
    if (zero.empty()) return fmt::format("{} % ({})", format_error(value), where);
    return fmt::format("{} % ({}; {} is zero)", format_error(value), where, zero);
  }
};

const ShapeRow* find_row(const std::vector<ShapeRow>& rows, double time, double xi) {
  for (const ShapeRow& r : rows)
    if (same(r.time, time) && same(r.xi, xi)) return &r;
  return nullptr;
}

int run(const CompareOptions& o) {
  const ShapeCsv shape = read_shape_csv(o.shape);
  const ShapeCsv truth = read_shape_csv(o.truth);
  std::size_t printed = 0;
  print_new_warnings(shape.warnings, printed);
  printed = 0;
  print_new_warnings(truth.warnings, printed);
  if (shape.rows.empty()) throw InputError(fmt::format("{}: no rows to compare", o.shape), o.shape);

  const double time = o.time_option->count() > 0 ? o.time : shape.rows.front().time;
  std::vector<const ShapeRow*> frame;
  for (const ShapeRow& r : shape.rows)
    if (same(r.time, time)) frame.push_back(&r);
  if (frame.empty())
    throw InputError(fmt::format("{}: no frame at time {} s (the first frame is at {} s)", o.shape, time,
                                 shape.rows.front().time),
                     o.shape);

  std::vector<double> stations;
  if (!o.config.empty())
    for (const Station& s : load_config(o.config).layout.stations) stations.push_back(s.xi);
  const auto counted = [&](double xi) {
    return o.config.empty() || std::any_of(stations.begin(), stations.end(), [&](double s) { return same(s, xi); });
  };

  // The span maxima cover every compared point of the frame, stations or not: the scale of
  // a quantity does not depend on which points the summary counts.
  std::vector<std::pair<const ShapeRow*, const ShapeRow*>> pairs;
  SpanMax span;
  for (const ShapeRow* r : frame) {
    const ShapeRow* ref = find_row(truth.rows, time, r->xi);
    if (ref == nullptr) {
      warn(fmt::format("{}: no row at time {} s, xi = {} m; point skipped", o.truth, time, r->xi));
      continue;
    }
    pairs.emplace_back(r, ref);
    span.add(*ref);
  }
  if (pairs.empty())
    throw InputError(fmt::format("{}: no row matches the time and span positions of {} at time {} s", o.truth,
                                 o.shape, time),
                     o.truth);

  fmt::print("frame at time {} s: {} against {}\n", time, o.shape, o.truth);
  fmt::print("err % = |x - x_ref| / max over the span of |x_ref| (over the {} compared points: v {:.6g} m, "
             "w {:.6g} m, phi {:.6g} rad)\n",
             pairs.size(), span.v, span.w, span.phi);
  fmt::print("pt %  = |x - x_ref| / |x_ref|, where |x_ref| >= {:g} x that maximum (- elsewhere)\n", kNegligible);
  fmt::print("{:>8} {:>13} {:>13} {:>8} {:>8} {:>13} {:>13} {:>8} {:>8} {:>13} {:>13} {:>8} {:>8}\n", "xi [m]",
             "v [m]", "v_ref [m]", "err %", "pt %", "w [m]", "w_ref [m]", "err %", "pt %", "phi [rad]",
             "phi_ref [rad]", "err %", "pt %");
  Worst bending, twist;
  if (span.v == 0.0) bending.zero_reference("v");
  if (span.w == 0.0) bending.zero_reference("w");
  if (span.phi == 0.0) twist.zero_reference("phi");
  int summarised = 0;
  for (const auto& [r, ref] : pairs) {
    const auto ev = span_error(r->v, ref->v, span.v), ew = span_error(r->w, ref->w, span.w),
               ephi = span_error(r->phi, ref->phi, span.phi);
    fmt::print("{:>8.4g} {:>13.6g} {:>13.6g} {:>8} {:>8} {:>13.6g} {:>13.6g} {:>8} {:>8} {:>13.6g} {:>13.6g} {:>8} "
               "{:>8}\n",
               r->xi, r->v, ref->v, format_error(ev), format_error(point_error(r->v, ref->v, span.v)), r->w, ref->w,
               format_error(ew), format_error(point_error(r->w, ref->w, span.w)), r->phi, ref->phi,
               format_error(ephi), format_error(point_error(r->phi, ref->phi, span.phi)));
    if (!counted(r->xi)) continue;
    ++summarised;
    bending.add(ev, "v", r->xi);
    bending.add(ew, "w", r->xi);
    twist.add(ephi, "phi", r->xi);
  }
  const std::string scope = o.config.empty() ? fmt::format("over the {} compared points", summarised)
                                             : fmt::format("at the {} stations", summarised);
  fmt::print("largest err % (relative to the span maximum) {}: bending {}, twist {}\n", scope, bending.text(),
             twist.text());
  return exit_ok;
}

}  // namespace

void add_compare(CLI::App& app, Runner& runner) {
  add_command<CompareOptions>(app, runner, "compare",
                              "Compare a shape CSV with a truth CSV, one frame: v, w, phi, their errors [%] "
                              "relative to the span maximum of |x_ref| and point-wise where x_ref is not "
                              "negligible, and the largest errors",
                              setup, run);
}

}  // namespace beamsense::cli
