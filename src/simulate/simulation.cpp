// The analytical truth of a config, frame by frame (simulation.hpp).
#include "beamsense/io/text.hpp"
#include "beamsense/simulate/simulation.hpp"

#include <charconv>
#include <cmath>
#include <numbers>

#include <fmt/format.h>

#include "beamsense/core/error.hpp"

namespace beamsense {

const Material& require_material(const Config& config, std::string_view who) {
  if (!config.material)
    throw ConfigError(fmt::format("{}: no material: {} needs the material's Young's modulus E and shear modulus G "
                                  "[Pa] (add a 'material' section, docs/config.md)",
                                  config.source, who),
                      config.source);
  return *config.material;
}

std::vector<double> report_points(const Config& config, std::span<const double> at, std::string_view option,
                                  bool root_allowed) {
  std::vector<double> points;
  for (const Station& s : config.layout.stations) points.push_back(s.xi);
  points.insert(points.end(), config.options.output_points.begin(), config.options.output_points.end());
  append_report_points(config, at, option, root_allowed, points);
  return points;
}

void append_report_points(const Config& config, std::span<const double> at, std::string_view option,
                          bool root_allowed, std::vector<double>& points) {
  const double length = config.beam.length;
  for (const double xi : at) {
    const bool inside = (root_allowed ? xi >= 0.0 : xi > 0.0) && xi <= length;
    if (!inside)
      throw InputError(fmt::format("{} {}: outside the beam; expected a span position in {}0, {}] m", option, xi,
                                   root_allowed ? "[" : "(", length));
    points.push_back(xi);
  }
}

double LoadHistory::factor(double t) const {
  return kind == Kind::step ? 1.0 : std::sin(2.0 * std::numbers::pi * t / period);
}

LoadHistory parse_load_history(std::string_view text, std::string_view option) {
  constexpr std::string_view form =
      "expected sin:period=P,duration=D or step:duration=D with P and D positive numbers of seconds, e.g. "
      "sin:period=20,duration=40";
  auto strip = [](std::string_view s) {
    while (!s.empty() && s.front() == ' ') s.remove_prefix(1);
    while (!s.empty() && s.back() == ' ') s.remove_suffix(1);
    return s;
  };
  auto fail = [&](std::string_view problem) -> LoadHistory {
    throw InputError(fmt::format("{} '{}': {}; {}", option, quoted_excerpt(text), problem, form));
  };
  const std::size_t colon = text.find(':');
  const std::string_view kind = strip(text.substr(0, colon));
  LoadHistory h;
  if (kind == "sin") h.kind = LoadHistory::Kind::sine;
  else if (kind == "step") h.kind = LoadHistory::Kind::step;
  else return fail(fmt::format("unknown history '{}'", quoted_excerpt(kind)));
  bool has_period = false, has_duration = false;
  std::string_view rest = colon == std::string_view::npos ? std::string_view{} : text.substr(colon + 1);
  while (!rest.empty()) {
    const std::size_t comma = rest.find(',');
    const std::string_view token = strip(rest.substr(0, comma));
    rest = comma == std::string_view::npos ? std::string_view{} : rest.substr(comma + 1);
    const std::size_t eq = token.find('=');
    if (eq == std::string_view::npos) return fail(fmt::format("'{}' has no '='", quoted_excerpt(token)));
    const std::string_view key = strip(token.substr(0, eq)), number = strip(token.substr(eq + 1));
    double value = 0.0;
    const auto [ptr, ec] = std::from_chars(number.data(), number.data() + number.size(), value);
    if (ec != std::errc() || ptr != number.data() + number.size() || number.empty() || !std::isfinite(value) ||
        value <= 0.0)
      return fail(fmt::format("'{}' is not a positive number", quoted_excerpt(number)));
    if (key == "period") h.period = value, has_period = true;
    else if (key == "duration") h.duration = value, has_duration = true;
    else return fail(fmt::format("unknown key '{}'", quoted_excerpt(key)));
  }
  if (!has_duration) return fail("duration is required");
  if (h.kind == LoadHistory::Kind::sine && !has_period) return fail("period and duration are both required");
  return h;
}

ConfigSimulation::ConfigSimulation(const Config& config, SimulationOptions options, std::vector<double> points)
    : config_(&config),
      options_(std::move(options)),
      points_(std::move(points)),
      names_(config.layout.channel_names()),
      cantilever_(config.beam, *config.section, require_material(config, "simulate"), options_.load,
                  options_.theory),
      noise_(options_.seed) {
  if (!(options_.noise_sigma >= 0.0) || !std::isfinite(options_.noise_sigma))
    throw InputError(fmt::format("noise sigma: {}; expected a strain >= 0", options_.noise_sigma));
  if (!(options_.noise >= 0.0))
    throw InputError(fmt::format("noise: {}; expected an amplitude >= 0", options_.noise));
  if (options_.history) {
    if (!(options_.dt > 0.0)) throw InputError("a load history needs a time step dt > 0 [s]");
    frames_ = static_cast<std::int64_t>(std::floor(options_.history->duration / options_.dt + 1e-9)) + 1;
  } else {
    if (options_.frames < 1) throw InputError(fmt::format("frames: {}; expected at least 1", options_.frames));
    frames_ = options_.frames;
  }
  truth_.reserve(points_.size());
  for (const double xi : points_) truth_.push_back(cantilever_.truth(xi));
  clean_.resize(static_cast<Eigen::Index>(names_.size()));
  cantilever_.strains(config.layout, options_.strain_model, clean_);
}

double ConfigSimulation::time(std::int64_t frame) const {
  return options_.history ? static_cast<double>(frame) * options_.dt : static_cast<double>(frame);
}

void ConfigSimulation::strains(std::int64_t frame, Eigen::Ref<Eigen::VectorXd> out) {
  if (!options_.history) {
    out = clean_;
  } else if (options_.strain_model == StrainModel::linear) {
    // Linear elasticity: linear strains scale with the load.
    out = options_.history->factor(time(frame)) * clean_;
  } else {
    // The nonlinear strain model does not scale: each frame is solved for its own load.
    const double f = options_.history->factor(time(frame));
    const TipLoad& l = options_.load;
    AnalyticalCantilever(config_->beam, *config_->section, *config_->material, TipLoad{f * l.Fy, f * l.Fz, f * l.Mt},
                         options_.theory)
        .strains(config_->layout, options_.strain_model, out);
  }
  if (options_.noise > 0.0) noise_.apply(options_.noise, out);
  if (options_.noise_sigma > 0.0) noise_.apply_additive(options_.noise_sigma, out);
}

TruthPoint ConfigSimulation::truth(std::int64_t frame, std::size_t point) const {
  TruthPoint p = truth_[point];
  if (options_.history) {
    const double f = options_.history->factor(time(frame));
    p.v *= f;
    p.w *= f;
    p.phi *= f;
  }
  return p;
}

}  // namespace beamsense
