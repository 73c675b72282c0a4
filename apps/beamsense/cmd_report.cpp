// beamsense report: the thesis's chapter-5 validation on the shipped examples, written as a
// self-contained HTML page (DIR/index.html, the figures beside it) and DIR/table.csv with,
// for each thesis figure, the thesis's number beside ours.
#include <cstdio>
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include <fmt/core.h>

#include "beamsense/io/config.hpp"
#include "beamsense/io/csv.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/study/validation.hpp"
#include "common.hpp"
#include "figures.hpp"

namespace beamsense::cli {
namespace {

namespace fs = std::filesystem;

struct ReportOptions {
  std::string out = "report", three, five;
  int seeds = 200, noise_seeds = 500;
};

/// examples/<name> from the source tree, or from <prefix>/share/beamsense/examples.
std::string example(const std::string& name) {
  std::vector<fs::path> dirs;
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) dirs.push_back(exe.parent_path().parent_path() / "share" / "beamsense" / "examples");
#ifdef BEAMSENSE_SOURCE_DIR
  dirs.push_back(fs::path(BEAMSENSE_SOURCE_DIR) / "examples");
#endif
  for (const fs::path& d : dirs)
    if (fs::is_regular_file(d / name, ec)) return (d / name).string();
  throw InputError(fmt::format("the shipped example {} was not found (looked in <prefix>/share/beamsense/examples and "
                               "the source tree): give it with --config / --config5",
                               name));
}

std::string escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string figure(const fs::path& dir, const std::string& png, const std::string& caption) {
  std::error_code ec;
  if (!fs::exists(dir / png, ec)) return {};
  return fmt::format("<figure><img src=\"{0}\" alt=\"{1}\"><figcaption>{1}</figcaption></figure>\n", escape(png),
                     escape(caption));
}

std::string html_table(const std::vector<ThesisRow>& rows) {
  std::string h = "<table>\n<tr><th>Figure</th><th>Scenario</th><th>Quantity</th><th>Thesis</th><th>Ours</th>"
                  "<th>Note</th></tr>\n";
  for (const ThesisRow& r : rows)
    h += fmt::format("<tr><td>{}</td><td>{}</td><td>{}</td><td>{}</td><td class=\"num\">{:.4g} {}</td><td>{}</td></tr>\n",
                     escape(r.figure), escape(r.scenario), escape(r.quantity), escape(r.thesis), r.ours,
                     escape(r.unit), escape(r.note));
  return h + "</table>\n";
}

int run(const ReportOptions& o) {
  const std::string three_path = o.three.empty() ? example("circular-beam.yaml") : o.three;
  const std::string five_path = o.five.empty() ? example("circular-beam-5-sensors.yaml") : o.five;
  // Chapter 5 as the thesis computed it: its strains and its solve have no transverse shear.
  const Config three = with_thesis_model(load_config(three_path));
  const Config five = with_thesis_model(load_config(five_path));
  ValidationOptions vo;
  vo.seeds = o.seeds;
  vo.noise_seeds = o.noise_seeds;
  const Validation val = run_validation(three, five, vo);

  const fs::path dir(o.out);
  make_output_dir(dir);
  std::vector<std::pair<std::string, fs::path>> plots;
  auto csv = [&](const std::string& kind, const std::string& stem, const Table& table) {
    const fs::path path = dir / (stem + ".csv");
    write_csv(table, path);
    plots.emplace_back(kind, path);
  };
  for (const auto& c : val.cases) csv("case", c.stem, to_table(c.label, c.result));
  csv("modes", "modes-5-stations", to_table(val.modes_5_stations));
  csv("modes", "modes-4-stations", to_table(val.modes_4_stations));
  csv("sensors", "sensors", to_table(val.sensors));
  csv("noise", "noise", to_table(val.noise));
  for (const auto& [stem, study] : val.linearity) csv("linearity", stem, to_table(study));
  const Table table = to_table(val.rows);
  write_csv(table, dir / "table.csv");
  fmt::print("beamsense report: thesis chapter 5 on {} and {}\n\n{}\n", three.source, five.source,
             format_columns(table, {"figure", "scenario", "quantity", "thesis", "ours", "unit"}));
  const FigureResult figures = draw_figures(dir, plots);

  std::string body;
  body += "<h2>The thesis's numbers beside ours</h2>\n<p>Errors are per-station relative errors |x - x<sub>ref</sub>| / "
          "|x<sub>ref</sub>| against the analytical cantilever (CONVENTIONS.md); the thesis's column quotes its "
          "text (chapter 5). Also in <a href=\"table.csv\">table.csv</a>.</p>\n" +
          html_table(val.rows);
  if (!figures.drawn)
    body += fmt::format("<p class=\"warn\">Figures skipped: {}. The CSV files beside this page hold every number.</p>\n",
                        escape(figures.skipped));
  body += "<h2>Reconstructed vs reference shape (figs. 5.2-5.25)</h2>\n";
  for (const auto& c : val.cases) {
    body += "<h3>" + escape(c.label) + "</h3>\n";
    body += figure(dir, c.stem + "_shape.png", c.label + ": v, w and phi along the span, reconstructed (circles) and "
                                                         "reference (line)");
    body += figure(dir, c.stem + "_difference.png", c.label + ": relative difference at each station and the tip");
  }
  body += "<h2>Number of modes and of stations (sec. 5.5, small load case 2)</h2>\n";
  body += figure(dir, "modes-5-stations_error.png",
                 "5 stations, 1 to 6 modes (figs. 5.37-5.42); 6 modes is underdetermined (minimum norm)");
  body += figure(dir, "modes-4-stations_error.png",
                 "4 stations (station 3 at 0.135 m removed), 1 to 5 modes (figs. 5.43-5.47)");
  body += "<h2>Sensors per station under noise (sec. 5.6, large load case 2, eq. 5.1)</h2>\n";
  body += figure(dir, "sensors_rms.png", "RMS relative error over the seeds, 3 vs 5 sensors per station (figs. 5.49-5.51)");
  body += "<h2>Predicted uncertainty vs Monte Carlo (beyond the thesis)</h2>\n";
  body += figure(dir, "noise_std.png", "standard deviation of v, w, phi: first-order prediction (lines) and Monte "
                                       "Carlo over the seeds (markers)");
  body += figure(dir, "noise_levels.png", "mean, 95th percentile and largest relative error at the tip vs noise amplitude");
  body += "<h2>Linearity (sec. 5.4, figs. 5.32-5.36)</h2>\n";
  for (const auto& [stem, study] : val.linearity)
    body += figure(dir, stem + "_linearity.png",
                   fmt::format("tip displacement and twist, load direction Fy = {}, Fz = {}, Mt = {} scaled by the "
                               "magnitude; the MBDyn strains of the thesis are not reproduced",
                               study.direction.Fy, study.direction.Fz, study.direction.Mt));
  const std::string html = fmt::format(
      "<!DOCTYPE html>\n<html lang=\"en\"><head><meta charset=\"utf-8\"><title>beamsense validation report</title>\n"
      "<style>body{{font-family:sans-serif;max-width:1250px;margin:2em auto;padding:0 1em;color:#222}}"
      "table{{border-collapse:collapse;font-size:0.9em}}td,th{{border:1px solid #ccc;padding:3px 6px;vertical-align:top}}"
      "th{{background:#eee}}td.num{{text-align:right;white-space:nowrap}}img{{max-width:100%}}"
      "figure{{margin:1em 0}}figcaption{{font-size:0.9em;color:#555}}.warn{{color:#a00}}</style></head><body>\n"
      "<h1>beamsense validation report: thesis chapter 5</h1>\n"
      "<p>Circular beam of the thesis (fig. 5.1) from <code>{}</code> (3 sensors per station) and <code>{}</code> "
      "(5 sensors, fig. 5.48); analytical Euler-Bernoulli strains unless stated; {} noise seeds for sec. 5.6, {} for "
      "the prediction.</p>\n{}</body></html>\n",
      escape(three.source), escape(five.source), o.seeds, o.noise_seeds, body);
  AtomicOutputFile index(dir / "index.html");
  index.write(html);
  index.commit();
  fmt::print("\nreport: {}\ntable: {}\n", (dir / "index.html").string(), (dir / "table.csv").string());
  if (!figures.drawn) report_figures(figures);
  return exit_ok;
}

void setup(CLI::App& sub, ReportOptions& o) {
  sub.add_option("--out", o.out, "output directory: index.html, table.csv, the CSV files and PNG figures (default report)");
  sub.add_option("--config", o.three, "3-sensor config (default: the shipped examples/circular-beam.yaml)");
  sub.add_option("--config5", o.five, "5-sensor config (default: examples/circular-beam-5-sensors.yaml)");
  sub.add_option("--seeds", o.seeds, "noise seeds of the 3 vs 5 sensors comparison (default 200)")
      ->check(CLI::Range(2, 1000000));
  sub.add_option("--noise-seeds", o.noise_seeds, "seeds of the prediction vs Monte Carlo study (default 500)")
      ->check(CLI::Range(2, 1000000));
}

}  // namespace

void add_report(CLI::App& app, Runner& runner) {
  add_command<ReportOptions>(app, runner, "report",
                             "Run the thesis's chapter-5 validation on the shipped examples and write an HTML report "
                             "with figures and a table of the thesis's numbers beside ours",
                             setup, run);
}

}  // namespace beamsense::cli
