// beamsense multiblade: the shape CSVs of N blades (one per blade, same frames and points)
// and blade 1's azimuth into multiblade (Coleman) coordinates of v, w and phi at every point,
// the tip-path plane per frame and the per-rev harmonics of each blade's tip (docs/rotor.md).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <Eigen/Core>
#include <fmt/format.h>

#include "beamsense/core/error.hpp"
#include "beamsense/io/config.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/rotor/multiblade.hpp"
#include "common.hpp"
#include "rotor_common.hpp"

namespace beamsense::cli {
namespace {

constexpr double kTwoPi = 2.0 * std::numbers::pi;

struct MultibladeCliOptions {
  std::string azimuth, out, tpp, config;
  std::vector<std::string> shapes;
  int harmonics = 4;
};

void setup(CLI::App& sub, MultibladeCliOptions& o) {
  sub.add_option("--azimuth", o.azimuth,
                 "CSV 'time,azimuth': blade 1's azimuth [rad] per frame (psi = 0 aft, in the direction of rotation; "
                 "wrapped or not), the same times as the shape CSVs")
      ->required();
  add_list_option(sub, "--shapes", o.shapes,
                 "the blades' shape CSVs (time,xi,v,w,phi), blade 1 first, comma-separated; blade k sits at "
                 "psi_1 + 2 pi (k - 1) / N")
      ->required();
  sub.add_option("--out,-o", o.out,
                 "multiblade CSV to write: time,xi,v_0,v_1c,v_1s,...,v_d,w_0,...,phi_d (docs/rotor.md); written "
                 "atomically")
      ->required();
  sub.add_option("--tpp", o.tpp,
                 "tip-path plane CSV to write (time,coning,longitudinal,lateral in rad); without it the plane is "
                 "printed on stdout");
  add_config_option(sub, o.config, false);
  sub.get_option("--config")->description(
      "YAML configuration: beam.length is the blade length and the rotor block's hub_radius and precone_deg place the "
      "tips for the tip-path plane (default: length = the largest xi, hub radius and precone 0)");
  sub.add_option("--harmonics", o.harmonics, "per-rev harmonics 1..K of each blade's tip v, w, phi")
      ->capture_default_str()
      ->check(CLI::Range(1, 1000));
}

/// A shape CSV as frames: the times, the points of a frame, and the values (frames x points).
struct BladeShapes {
  std::vector<double> time, xi;
  Eigen::MatrixXd v, w, phi;
};

// File rows: the header is row 1 and read_shape_csv returns data rows in file order (blank
// lines, which the reader skips, would shift these numbers).
std::int64_t file_row(std::size_t index) { return static_cast<std::int64_t>(index) + 2; }

BladeShapes frames_of(const std::string& path, const ShapeCsv& csv) {
  BladeShapes s;
  const auto& rows = csv.rows;
  if (rows.empty()) throw CsvError(fmt::format("{}: no rows; expected time,xi,v,w,phi rows for each frame", path), path);
  while (s.xi.size() < rows.size() && rows[s.xi.size()].time == rows.front().time) s.xi.push_back(rows[s.xi.size()].xi);
  const std::size_t points = s.xi.size();
  if (rows.size() % points != 0)
    throw CsvError(fmt::format("{}: {} rows are not whole frames of {} points (the first frame's); expected every frame "
                               "at the same points",
                               path, rows.size(), points),
                   path);
  const std::size_t frames = rows.size() / points;
  s.v.resize(static_cast<Eigen::Index>(frames), static_cast<Eigen::Index>(points));
  s.w.resizeLike(s.v);
  s.phi.resizeLike(s.v);
  for (std::size_t f = 0; f < frames; ++f) {
    s.time.push_back(rows[f * points].time);
    for (std::size_t j = 0; j < points; ++j) {
      const std::size_t i = f * points + j;
      const ShapeRow& r = rows[i];
      if (r.time != s.time[f] || !same(r.xi, s.xi[j]))
        throw CsvError(fmt::format("{}:{}: time {}, xi {}: expected time {}, xi {} (every frame has the first frame's "
                                   "{} points in order)",
                                   path, file_row(i), r.time, r.xi, s.time[f], s.xi[j], points),
                       path, static_cast<int>(file_row(i)));
      if (f > 0 && j == 0 && !(r.time > s.time[f - 1]))
        throw CsvError(fmt::format("{}:{}: time {} is not after the previous frame's {}; expected increasing times",
                                   path, file_row(i), r.time, s.time[f - 1]),
                       path, static_cast<int>(file_row(i)));
      s.v(f, j) = r.v;
      s.w(f, j) = r.w;
      s.phi(f, j) = r.phi;
    }
  }
  return s;
}

/// Blade k's rows must be blade 1's: the same times and points, row by row.
void check_same_rows(const std::string& path, const ShapeCsv& csv, const std::string& first_path, const ShapeCsv& first) {
  const std::size_t rows = first.rows.size(), own = csv.rows.size();
  for (std::size_t i = 0; i < std::min(rows, own); ++i) {
    const ShapeRow &r = csv.rows[i], &q = first.rows[i];
    if (r.time != q.time || !same(r.xi, q.xi))
      throw CsvError(fmt::format("{}:{}: time {}, xi {} differs from {}:{} (time {}, xi {}); expected every blade's "
                                 "shape CSV at the same times and points",
                                 path, file_row(i), r.time, r.xi, first_path, file_row(i), q.time, q.xi),
                     path, static_cast<int>(file_row(i)));
  }
  if (own != rows)
    throw CsvError(fmt::format("{}:{}: {} data rows where {} has {}; expected every blade's shape CSV at the same times "
                               "and points",
                               path, file_row(std::min(rows, own)), own, first_path, rows),
                   path, static_cast<int>(file_row(std::min(rows, own))));
}


int run(const MultibladeCliOptions& o) {
  const int n = static_cast<int>(o.shapes.size());
  std::optional<Config> config;
  if (!o.config.empty()) config = load_config(o.config);
  if (config && config->rotor && config->rotor->blades != 0 && config->rotor->blades != n)
    throw InputError(fmt::format("--shapes: {} shape CSVs but {} says rotor.blades: {}; expected one shape CSV per blade",
                                 n, o.config, config->rotor->blades));

  std::vector<BladeShapes> blades;
  ShapeCsv first_csv;
  for (const std::string& path : o.shapes) {
    ShapeCsv csv = read_shape_csv(path);
    for (const std::string& w : csv.warnings) warn(w);
    if (blades.empty()) {
      blades.push_back(frames_of(path, csv));
      first_csv = std::move(csv);
    } else {
      check_same_rows(path, csv, o.shapes.front(), first_csv);
      blades.push_back(frames_of(path, csv));
    }
  }
  const BladeShapes& first = blades.front();
  const Eigen::VectorXd psi = read_azimuth(o.azimuth, first.time, o.shapes.front(), true);
  const auto frames = static_cast<Eigen::Index>(first.time.size());
  const auto points = static_cast<Eigen::Index>(first.xi.size());

  // Tip = the largest xi.
  Eigen::Index tip = 0;
  for (Eigen::Index j = 1; j < points; ++j)
    if (first.xi[static_cast<std::size_t>(j)] > first.xi[static_cast<std::size_t>(tip)]) tip = j;
  const double tip_xi = first.xi[static_cast<std::size_t>(tip)];
  MultibladeOptions mo;
  mo.blades = n;
  mo.quantities = static_cast<int>(3 * points);
  mo.blade_length = config ? config->beam.length : tip_xi;
  if (config && config->rotor) {
    mo.hub_radius = config->rotor->hub_radius;
    mo.precone = config->rotor->precone;
  }
  if (config && !same(tip_xi, config->beam.length))
    warn(fmt::format("the outermost point xi = {} m is not the tip of {} (beam.length {} m): the tip-path plane uses the "
                     "flap at xi = {} m",
                     tip_xi, o.config, config->beam.length, tip_xi));
  const MultibladeConfig mb(mo);
  MultibladeWorkspace work(mb);

  // Multiblade coordinates: rows of the per-frame matrix are (point j, quantity q) at 3 j + q.
  const std::vector<std::string> names = mb.coordinate_names();
  std::string text = "time,xi";
  for (const std::string& c : multiblade_column_names(mb)) text += "," + c;
  text += '\n';
  Eigen::MatrixXd in(3 * points, n), out(3 * points, mb.coordinates());
  Eigen::VectorXd tips(n);
  std::string tpp = "time,coning,longitudinal,lateral\n";
  for (Eigen::Index f = 0; f < frames; ++f) {
    for (int k = 0; k < n; ++k) {
      const BladeShapes& b = blades[static_cast<std::size_t>(k)];
      for (Eigen::Index j = 0; j < points; ++j) {
        in(3 * j, k) = b.v(f, j);
        in(3 * j + 1, k) = b.w(f, j);
        in(3 * j + 2, k) = b.phi(f, j);
      }
      tips[k] = b.w(f, tip);
    }
    multiblade_transform(mb, work, psi[f], in, out);
    const double time = first.time[static_cast<std::size_t>(f)];
    for (Eigen::Index j = 0; j < points; ++j) {
      append_number(text, time);
      text += ',';
      append_number(text, first.xi[static_cast<std::size_t>(j)]);
      for (int q = 0; q < 3; ++q)
        for (Eigen::Index c = 0; c < out.cols(); ++c) {
          text += ',';
          append_number(text, out(3 * j + q, c));
        }
      text += '\n';
    }
    const TipPathPlane plane = tip_path_plane(mb, work, psi[f], tips);
    append_number(tpp, time);
    for (const double x : {plane.coning, plane.longitudinal, plane.lateral}) {
      tpp += ',';
      append_number(tpp, x);
    }
    tpp += '\n';
  }

  AtomicOutputFile mbc(o.out);
  mbc.write(text);
  std::optional<AtomicOutputFile> tpp_file;
  if (!o.tpp.empty()) {
    tpp_file.emplace(o.tpp);
    tpp_file->write(tpp);
  }
  mbc.commit();
  if (tpp_file) tpp_file->commit();

  fmt::print("{} blades, {} frames, {} points; coordinates {} (docs/rotor.md)\n", n, frames, points,
             fmt::join(names, ", "));
  fmt::print("wrote {}\n", o.out);
  if (tpp_file)
    fmt::print("wrote {}: tip-path plane per frame (tip xi = {} m, radius {} m + {} m hub)\n", o.tpp, tip_xi,
               mo.blade_length, mo.hub_radius);
  else
    fmt::print("tip-path plane [rad] (tip xi = {} m):\n{}", tip_xi, tpp);

  // Per-rev harmonics of each blade's tip v, w, phi over the complete revolutions.
  fmt::print("per-rev harmonics of each blade's tip (xi = {} m) over complete revolutions:\n", tip_xi);
  fmt::print("{:>5} {:>4} {:>5} {:>14}", "blade", "q", "revs", "mean");
  for (int h = 1; h <= o.harmonics; ++h) fmt::print(" {:>14} {:>9}", fmt::format("amp {}/rev", h), "phase");
  fmt::print("\n");
  for (int k = 0; k < n; ++k) {
    const Eigen::VectorXd psi_k = psi.array() + kTwoPi * k / n;
    const BladeShapes& b = blades[static_cast<std::size_t>(k)];
    const char* qn[] = {"v", "w", "phi"};
    const Eigen::MatrixXd* qm[] = {&b.v, &b.w, &b.phi};
    for (int q = 0; q < 3; ++q) {
      const Eigen::VectorXd signal = qm[q]->col(tip);
      HarmonicAnalysis a;
      try {
        a = per_rev_harmonics(psi_k, signal, o.harmonics);
      } catch (const InputError& e) {
        warn(fmt::format("no per-rev harmonics: {}", e.what()));
        return exit_ok;
      }
      fmt::print("{:>5} {:>4} {:>5} {:>14.6g}", k + 1, qn[q], a.revolutions, a.mean);
      for (const Harmonic& h : a.harmonics) fmt::print(" {:>14.6g} {:>9.4f}", h.amplitude, h.phase);
      fmt::print("\n");
    }
  }
  return exit_ok;
}

}  // namespace

void add_multiblade(CLI::App& app, Runner& runner) {
  add_command<MultibladeCliOptions>(app, runner, "multiblade",
                                    "multiblade (Coleman) coordinates of N blades' shape CSVs, the tip-path plane and "
                                    "per-rev harmonics (docs/rotor.md)",
                                    setup, run);
}

}  // namespace beamsense::cli
