// beamsense fe princeton: the Princeton beam cases of thesis ch. 6 (docs/fe-truth.md).
#include "fe_common.hpp"

namespace beamsense::cli {
namespace {

using namespace fe_cmd;

// ---- fe princeton -------------------------------------------------------------------------

struct PrincetonOptions {
  FeCommon common;
  std::vector<double> forces{4.448, 8.896, 13.345};
  double angle_step = 15.0;
  int increments = 10;
  std::string out = "princeton";
  FeModesRows fe_modes;
};

void setup_princeton(CLI::App& sub, PrincetonOptions& o) {
  add_common(sub, o.common);
  add_list_option(sub, "--forces", o.forces, "tip force magnitudes P [N] (default 4.448,8.896,13.345)");
  sub.add_option("--angle-step", o.angle_step, "load angle step [deg] from 0 to 90 (default 15)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--increments", o.increments, "initial increments of each NLGEOM step (default 10)")
      ->check(CLI::PositiveNumber);
  sub.add_option("--out-dir", o.out,
                 "directory for princeton.csv, the strain/truth CSVs and fe-modes.yaml (default princeton)");
  add_fe_modes_options(sub, o.fe_modes);
}

int run_princeton(const PrincetonOptions& o) {
  const Setup s = prepare(o.common, "princeton");
  WorkNote note(s);
  const FeCantilever fe = make_cantilever(o.common, s);
  const std::filesystem::path dir = o.out;
  std::filesystem::create_directories(dir);
  const int n_st = static_cast<int>(s.config.layout.stations.size());
  auto combos = combinations(s, fe, o.fe_modes, o.common.at, dir / "fe-modes.yaml");
  for (const auto& c : combos)
    if (c->model.n_points() != static_cast<int>(s.points.size()))
      throw InvariantError("princeton: model points and FE points differ");

  AtomicOutputFile table(dir / "princeton.csv");
  table.write("force,angle_deg,modes,kinematics,point,xi,u_fe,v_fe,w_fe,phi_fe,u_rec,v_rec,w_rec,phi_rec,ccx_seconds\n");
  fmt::print("| P [N] | angle | modes | kinematics | point | v FE [mm] | v rec | w FE [mm] | w rec | phi FE [deg] | "
             "phi rec | err v | err w | err phi |\n");
  fmt::print("| --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- | --- |\n");
  double total = 0.0;
  const int angles_after_zero = static_cast<int>(std::floor(90.0 / o.angle_step + 1e-9));
  for (const double P : o.forces)
    for (int k = 0; k <= angles_after_zero; ++k) {
      const double a = std::min(90.0, k * o.angle_step);  // k * step: no accumulated rounding
      FeCase c;
      c.kind = FeCaseKind::static_load;
      c.load = TipLoad{P * std::cos(a * std::numbers::pi / 180), P * std::sin(a * std::numbers::pi / 180), 0.0};
      c.increments = o.increments;
      const FeRun run = fe.run(c, "princeton");
      total += run.seconds;
      const Eigen::VectorXd strains = fe.strains(run, 0, true);
      const auto truth = fe.truth(run.displacement.front());
      // Whole-degree angles keep the short tag; others carry their decimals (no collisions).
      const std::string tag = a == std::round(a) ? fmt::format("P{:.3f}_a{:02.0f}", P, a) : fmt::format("P{:.3f}_a{:g}", P, a);
      StrainCsvWriter sw(dir / (tag + "-strains.csv"), s.config.layout.channel_names());
      sw.write(0.0, strains);
      sw.commit();
      ShapeCsvWriter tw(dir / (tag + "-truth.csv"), true);
      write_truth(tw, 0.0, truth);
      tw.commit();
      for (auto& combo : combos) {
        solve(combo->model, combo->ws, strains, 0.0);
        const Shape& sh = combo->ws.shape;
        for (int i = 0; i < combo->model.n_points(); ++i) {
          const SectionMotion& t = truth[static_cast<std::size_t>(i)];
          const double u_rec = sh.u.size() > i ? sh.u[i] : 0.0;
          std::string line = fmt::format("{},{},{},{},{},{}", P, a, combo->modes, enum_name(kKinematicsNames, combo->kinematics), i + 1, t.xi);
          for (const double v : {t.displacement.x(), t.displacement.y(), t.displacement.z(), t.phi, u_rec, sh.v[i],
                                 sh.w[i], sh.phi[i], run.seconds}) {
            line += ',';
            append_number(line, v);
          }
          table.write(line + "\n");
          if (i != n_st - 1 && i != combo->model.n_points() - 1) continue;
          const double d = std::hypot(t.displacement.y(), t.displacement.z());
          fmt::print("| {} | {:.0f} | {} | {} | {} | {:.3f} | {:.3f} | {:.3f} | {:.3f} | {:.4f} | {:.4f} | {:.2f} % | "
                     "{:.2f} % | {} |\n",
                     P, a, combo->modes, enum_name(kKinematicsNames, combo->kinematics),
                     i < n_st ? fmt::format("station {}", i + 1) : std::string("tip"), 1e3 * t.displacement.y(),
                     1e3 * sh.v[i], 1e3 * t.displacement.z(), 1e3 * sh.w[i], t.phi * 180 / std::numbers::pi,
                     sh.phi[i] * 180 / std::numbers::pi, 100 * std::abs(sh.v[i] - t.displacement.y()) / d,
                     100 * std::abs(sh.w[i] - t.displacement.z()) / d, phi_error(sh.phi[i], t.phi));
        }
      }
    }
  table.commit();
  fmt::print(stderr, "beamsense: {} ccx runs, {:.1f} s in ccx; table {}\n",
             o.forces.size() * static_cast<std::size_t>(angles_after_zero + 1), total,
             (dir / "princeton.csv").string());
  finish(s, note);
  return exit_ok;
}

}  // namespace

void add_fe_princeton(CLI::App& fe, Runner& runner) {
  add_command<PrincetonOptions>(fe, runner, "princeton",
                                "The Princeton beam cases (thesis ch. 6): every force and load angle, reconstructed "
                                "from the FE strains with both kinematics, vs the FE truth",
                                setup_princeton, run_princeton);
}

}  // namespace beamsense::cli
