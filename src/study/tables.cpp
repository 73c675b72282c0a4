// Layer study: the studies' tables, CSV files and text rendering (tables.hpp).
#include "beamsense/study/tables.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include <fmt/format.h>

#include "beamsense/io/csv.hpp"
#include "beamsense/study/validation.hpp"

namespace beamsense {

// ---- tables ------------------------------------------------------------------------------

int Table::column(const std::string& name) const {
  const auto it = std::find(columns.begin(), columns.end(), name);
  if (it == columns.end()) throw std::out_of_range("table has no column '" + name + "'");
  return static_cast<int>(it - columns.begin());
}

namespace {

std::string point_label(const Comparison& c, std::size_t i) {
  return static_cast<int>(i) < c.n_stations ? fmt::format("s{}", i + 1) : fmt::format("x{}", c.xi[i]);
}


const std::vector<std::string> kComparisonColumns{"point", "xi [m]", "v [m]", "v_ref [m]", "err_v [%]",
                                                  "w [m]", "w_ref [m]", "err_w [%]", "phi [rad]", "phi_ref [rad]",
                                                  "err_phi [%]"};

Table with_keys(std::vector<std::string> keys, const std::vector<std::string>& rest) {
  Table t;
  t.key_columns = static_cast<int>(keys.size()) + 2;  // keys, point, xi
  t.point_column = static_cast<int>(keys.size());
  t.columns = std::move(keys);
  t.columns.insert(t.columns.end(), rest.begin(), rest.end());
  return t;
}

void add_comparison_rows(Table& t, const std::vector<Table::Cell>& keys, const Comparison& c) {
  for (std::size_t i = 0; i < c.xi.size(); ++i) {
    const auto p = static_cast<Eigen::Index>(i);
    std::vector<Table::Cell> row = keys;
    row.insert(row.end(), {point_label(c, i), c.xi[i], c.v[p], c.v_ref[p], 100 * c.err_v[p], c.w[p], c.w_ref[p],
                           100 * c.err_w[p], c.phi[p], c.phi_ref[p], 100 * c.err_phi[p]});
    t.rows.push_back(std::move(row));
  }
}

std::vector<std::string> noise_columns() {
  std::vector<std::string> cols{"point", "xi [m]"};
  for (const char* q : {"v", "w", "phi"}) {
    const char* unit = std::string_view(q) == "phi" ? "rad" : "m";
    for (const char* s : {"mean_err", "p95_err", "max_err", "rms_err"}) cols.push_back(fmt::format("{}_{} [%]", s, q));
    cols.push_back(fmt::format("mc_std_{} [{}]", q, unit));
    cols.push_back(fmt::format("predicted_std_{} [{}]", q, unit));
  }
  return cols;
}

void add_noise_rows(Table& t, const std::vector<Table::Cell>& keys, const NoiseResult& r) {
  for (std::size_t i = 0; i < r.xi.size(); ++i) {
    const auto p = static_cast<Eigen::Index>(i);
    std::vector<Table::Cell> row = keys;
    row.push_back(static_cast<int>(i) < r.n_stations ? fmt::format("s{}", i + 1) : fmt::format("x{}", r.xi[i]));
    row.push_back(r.xi[i]);
    for (const NoiseStats* s : {&r.v, &r.w, &r.phi})
      row.insert(row.end(), {100 * s->mean_error[p], 100 * s->p95_error[p], 100 * s->max_error[p],
                             100 * s->rms_error[p], s->mc_std[p], s->predicted_std[p]});
    t.rows.push_back(std::move(row));
  }
}

std::string kind_name(NoiseKind k) { return k == NoiseKind::relative ? "relative" : "absolute"; }

std::string cell_text(const Table::Cell& cell, int precision, double scale = 1.0) {
  if (const auto* s = std::get_if<std::string>(&cell)) return *s;
  const double x = std::get<double>(cell) * scale;
  return std::isnan(x) ? "-" : fmt::format("{:.{}g}", x, precision);
}

bool is_number(const std::string& s) {
  if (s == "-") return true;
  char* end = nullptr;
  std::strtod(s.c_str(), &end);
  return !s.empty() && *end == '\0';
}

/// Columns of numbers right-aligned, text left-aligned; the first row is the header.
std::string render(const std::vector<std::vector<std::string>>& cells) {
  std::vector<std::size_t> width;
  std::vector<bool> numeric;
  for (std::size_t r = 0; r < cells.size(); ++r)
    for (std::size_t c = 0; c < cells[r].size(); ++c) {
      if (width.size() <= c) width.push_back(0), numeric.push_back(true);
      width[c] = std::max(width[c], cells[r][c].size());
      if (r > 0 && !is_number(cells[r][c])) numeric[c] = false;
    }
  std::string out;
  for (const auto& row : cells) {
    std::string line;
    for (std::size_t c = 0; c < row.size(); ++c)
      line += (c ? "  " : "") + (numeric[c] ? fmt::format("{:>{}}", row[c], width[c]) : fmt::format("{:<{}}", row[c], width[c]));
    while (!line.empty() && line.back() == ' ') line.pop_back();
    out += line + "\n";
  }
  return out;
}

}  // namespace

Table to_table(const ModesStudy& study) {
  Table t = with_keys({"modes", "torsion_static", "status", "cond_torsion", "cond_chordwise", "cond_flapwise",
                       "tip_growth_v", "tip_growth_w", "tip_growth_phi"},
                      kComparisonColumns);
  for (const ModesRow& r : study.rows) {
    const Conditioning& k = r.conditioning;
    add_comparison_rows(t,
                        {static_cast<double>(r.modes), static_cast<double>(r.torsion_static),
                         std::string(r.underdetermined ? "underdetermined" : "ok"), k.torsion, k.chordwise,
                         k.flapwise, k.tip_growth_v, k.tip_growth_w, k.tip_growth_phi},
                        r.result);
  }
  return t;
}

Table to_table(const StationsStudy& study) {
  Table t = with_keys({"row", "modes", "status"}, kComparisonColumns);
  for (const StationsRow& r : study.rows)
    add_comparison_rows(t,
                        {r.label, static_cast<double>(r.modes),
                         std::string(r.underdetermined ? "underdetermined" : "ok")},
                        r.result);
  return t;
}

Table to_table(const NoiseStudy& study) {
  Table t = with_keys({"amplitude", "kind", "seeds"}, noise_columns());
  for (const NoiseResult& r : study.levels)
    add_noise_rows(t, {r.spec.amplitude, kind_name(r.spec.kind), static_cast<double>(r.spec.seeds)}, r);
  return t;
}

Table to_table(const SensorsStudy& study) {
  Table t = with_keys({"layout", "amplitude", "kind", "seeds"}, noise_columns());
  for (const NoiseResult& r : study.layouts)
    add_noise_rows(t, {r.label, r.spec.amplitude, kind_name(r.spec.kind), static_cast<double>(r.spec.seeds)}, r);
  return t;
}

Table to_table(const LinearityStudy& study) {
  Table t;
  t.columns = {"magnitude",     "Fy [N]",        "Fz [N]",      "Mt [N m]",    "xi [m]",
               "v_ref [m]",     "v_linear [m]",  "v_nonlinear [m]",  "w_ref [m]", "w_linear [m]",
               "w_nonlinear [m]", "phi_ref [rad]", "phi_linear [rad]", "phi_nonlinear [rad]"};
  t.key_columns = 5;
  for (const LinearityRow& r : study.rows)
    t.rows.push_back({r.magnitude, r.load.Fy, r.load.Fz, r.load.Mt, study.xi, r.reference.v, r.v_linear,
                      r.v_nonlinear, r.reference.w, r.w_linear, r.w_nonlinear, r.reference.phi, r.phi_linear,
                      r.phi_nonlinear});
  return t;
}

void write_csv(const Table& table, const std::filesystem::path& path) {
  auto quoted = [](const std::string& s) {
    if (s.find_first_of(",\"\n") == std::string::npos) return s;
    std::string q = "\"";
    for (char ch : s) q += ch == '"' ? std::string("\"\"") : std::string(1, ch);
    return q + "\"";
  };
  AtomicOutputFile file(path);
  std::string line;
  for (std::size_t c = 0; c < table.columns.size(); ++c) line += (c ? "," : "") + quoted(table.columns[c]);
  file.write(line + "\n");
  for (const auto& row : table.rows) {
    line.clear();
    for (std::size_t c = 0; c < row.size(); ++c) {
      if (c) line += ',';
      if (const auto* s = std::get_if<std::string>(&row[c])) {
        line += quoted(*s);
      } else if (const double x = std::get<double>(row[c]); !std::isnan(x)) {
        append_number(line, x);
      }
    }
    file.write(line + "\n");
  }
  file.commit();
}

std::string format_pivot(const Table& table, const std::string& value_column, double scale, int precision) {
  const int value = table.column(value_column);
  if (table.point_column < 0) return format_columns(table, {value_column}, precision);
  const auto pc = static_cast<std::size_t>(table.point_column);
  std::vector<std::string> points;
  std::vector<std::vector<std::string>> keys;
  std::map<std::pair<std::size_t, std::string>, std::string> cell;
  for (const auto& row : table.rows) {
    std::vector<std::string> key;
    for (std::size_t c = 0; c < pc; ++c) key.push_back(cell_text(row[c], precision));
    auto k = std::find(keys.begin(), keys.end(), key);
    if (k == keys.end()) k = keys.insert(keys.end(), key);
    const std::string point = cell_text(row[pc], precision);
    if (std::find(points.begin(), points.end(), point) == points.end()) points.push_back(point);
    cell[{static_cast<std::size_t>(k - keys.begin()), point}] =
        cell_text(row[static_cast<std::size_t>(value)], precision, scale);
  }
  std::vector<std::vector<std::string>> out;
  std::vector<std::string> header(table.columns.begin(), table.columns.begin() + static_cast<std::ptrdiff_t>(pc));
  for (const auto& p : points) header.push_back(value_column.substr(0, value_column.find(' ')) + "@" + p);
  out.push_back(header);
  for (std::size_t k = 0; k < keys.size(); ++k) {
    std::vector<std::string> line = keys[k];
    for (const auto& p : points) {
      const auto it = cell.find({k, p});
      line.push_back(it == cell.end() ? "-" : it->second);
    }
    out.push_back(line);
  }
  return render(out);
}

std::string format_columns(const Table& table, const std::vector<std::string>& columns, int precision) {
  std::vector<int> idx;
  if (columns.empty())
    for (std::size_t c = 0; c < table.columns.size(); ++c) idx.push_back(static_cast<int>(c));
  for (const auto& name : columns) idx.push_back(table.column(name));
  std::vector<std::vector<std::string>> out(1);
  for (int c : idx) out[0].push_back(table.columns[static_cast<std::size_t>(c)]);
  for (const auto& row : table.rows) {
    std::vector<std::string> line;
    for (int c : idx) line.push_back(cell_text(row[static_cast<std::size_t>(c)], precision));
    out.push_back(line);
  }
  return render(out);
}


Table to_table(const std::vector<ThesisRow>& rows) {
  Table t;
  t.columns = {"figure", "scenario", "quantity", "thesis", "ours", "unit", "note"};
  t.key_columns = 4;
  for (const ThesisRow& r : rows) t.rows.push_back({r.figure, r.scenario, r.quantity, r.thesis, r.ours, r.unit, r.note});
  return t;
}

Table to_table(const std::string& label, const Comparison& comparison) {
  Table t = with_keys({"case"}, kComparisonColumns);
  add_comparison_rows(t, {label}, comparison);
  return t;
}

}  // namespace beamsense
