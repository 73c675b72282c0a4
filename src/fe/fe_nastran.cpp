// Nastran readers: .f06 (SOL 103 REAL EIGENVALUES + REAL EIGENVECTOR tables), .pch punch
// eigenvectors/displacements, and GRID entries of bulk data (deck or the f06 echo).
//
// f06 layout (MSC/Simcenter Nastran, printed output): pages begin with a carriage-control '1'
// title line ending in "PAGE n", then a subtitle and a label line; the eigenvalue table
// (columns MODE NO., EXTRACTION ORDER, EIGENVALUE, RADIANS, CYCLES, GENERALIZED MASS,
// GENERALIZED STIFFNESS) and each eigenvector ("EIGENVALUE = ..", "CYCLES = .. R E A L
// E I G E N V E C T O R   N O . n", "POINT ID. TYPE T1 T2 T3 R1 R2 R3", one row per point)
// continue over page breaks, repeating their titles. Punch: 80-column records, columns 73-80 a
// line counter; "$" header records; a grid's six values on a record (ID in 1-10, type in 11-18,
// T1-T3 in 19-72, 18 columns each) and its "-CONT-" record (R1-R3).
#include <algorithm>
#include <array>
#include <cmath>
#include <map>
#include <numbers>
#include <optional>
#include <set>

#include "beamsense/fe/fe.hpp"
#include "beamsense/io/text.hpp"
#include "fe_text.hpp"

namespace beamsense {
namespace {

using fe_detail::field;
using fe_detail::Lines;
using fe_detail::parse_integer;
using fe_detail::parse_real;
using fe_detail::quoted;
using fe_detail::trim;
using fe_detail::words;

constexpr double kTwoPi = 2.0 * std::numbers::pi;

bool contains(std::string_view s, std::string_view what) { return s.find(what) != std::string_view::npos; }

// ---- GRID entries ---------------------------------------------------------------------

/// Collects GRID entries from bulk data records (small, large, free field).
class GridCollector {
 public:
  explicit GridCollector(std::string source) : source_(std::move(source)) {}
  void set_source(std::string source) { source_ = std::move(source); }

  /// Offers one bulk data record (the card text, column 1 = field 1) at `line` (1-based).
  /// `next` gives the following record for the continuation of a large-field GRID*.
  void record(std::string_view card, std::size_t line, std::string_view next) {
    if (!card.empty() && card.front() == '$') return;
    const std::size_t comma = card.find(',');
    const std::string_view first = trim(comma != std::string_view::npos ? card.substr(0, comma) : field(card, 1, 8));
    std::string name(first);
    std::transform(name.begin(), name.end(), name.begin(), [](unsigned char c) { return std::toupper(c); });
    if (name != "GRID" && name != "GRID*") return;
    std::array<std::string_view, 7> f{};  // ID CP X1 X2 X3 CD PS
    std::vector<std::string_view> free;
    if (comma != std::string_view::npos) {
      std::size_t start = 0;
      for (;;) {
        const std::size_t c = card.find(',', start);
        free.push_back(card.substr(start, c == std::string_view::npos ? std::string_view::npos : c - start));
        if (c == std::string_view::npos) break;
        start = c + 1;
      }
      for (std::size_t k = 0; k < f.size() && k + 1 < free.size(); ++k) f[k] = free[k + 1];
    } else if (name == "GRID*") {
      for (std::size_t k = 0; k < 4; ++k) f[k] = field(card, 9 + 16 * k, 16);
      f[4] = field(next, 9, 16);
      f[5] = field(next, 25, 16);
    } else {
      for (std::size_t k = 0; k < f.size(); ++k) f[k] = field(card, 9 + 8 * k, 8);
    }
    FeNode n;
    long long cp = 0, cd = 0;
    if (!parse_integer(f[0], n.id) || n.id <= 0)
      fe_detail::fail(source_, line, fmt::format("GRID with a bad id {}", quoted(f[0])), "a positive grid id");
    if (!trim(f[1]).empty() && !parse_integer(f[1], cp))
      fe_detail::fail(source_, line, fmt::format("GRID {}: bad CP {}", n.id, quoted(f[1])), "an integer CP");
    if (!trim(f[5]).empty() && !parse_integer(f[5], cd))
      fe_detail::fail(source_, line, fmt::format("GRID {}: bad CD {}", n.id, quoted(f[5])), "an integer CD");
    if (cp != 0 || cd != 0)
      fe_detail::fail(source_, line, fmt::format("GRID {} uses coordinate system CP = {}, CD = {}", n.id, cp, cd),
                      "grids in the basic system (CP = CD = 0); beamsense does not transform coordinate systems");
    for (int c = 0; c < 3; ++c) {
      const std::string_view t = f[static_cast<std::size_t>(2 + c)];
      if (trim(t).empty()) {
        n.x[c] = 0.0;
      } else if (!parse_real(t, n.x[c])) {
        fe_detail::fail(source_, line, fmt::format("GRID {}: bad coordinate X{} {}", n.id, c + 1, quoted(t)),
                        "a Nastran real number (e.g. 1.5, -2.5E-3, 2.5-3)");
      }
    }
    if (!ids_.insert(n.id).second)
      fe_detail::fail(source_, line, fmt::format("GRID {} is defined twice", n.id), "unique grid ids");
    grids.push_back(n);
  }

  std::vector<FeNode> grids;

 private:
  std::string source_;
  std::set<long long> ids_;
};

void collect_bulk(const std::filesystem::path& path, const std::string& text, GridCollector& out, int depth) {
  const Lines lines(text);
  const std::string source = path.string();
  out.set_source(source);
  bool in_bulk = true;
  for (std::size_t i = 0; i < lines.size(); ++i)
    if (fe_detail::starts_with(trim(lines[i]), "BEGIN BULK") || fe_detail::starts_with(trim(lines[i]), "BEGIN SUPER")) {
      in_bulk = false;  // a full deck: only what follows BEGIN BULK is bulk data
      break;
    }
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = lines[i];
    const std::string_view t = trim(line);
    if (!in_bulk) {
      if (fe_detail::starts_with(t, "BEGIN BULK") || fe_detail::starts_with(t, "BEGIN SUPER")) in_bulk = true;
      continue;
    }
    if (fe_detail::starts_with(t, "ENDDATA")) break;
    if (fe_detail::starts_with(t, "INCLUDE")) {
      const std::size_t q1 = t.find('\''), q2 = t.rfind('\'');
      if (q1 == std::string_view::npos || q2 <= q1)
        fe_detail::fail(source, i + 1, "INCLUDE without a quoted file name", "INCLUDE 'file'");
      if (depth > 8) fe_detail::fail(source, i + 1, "INCLUDE nested too deep", "at most 8 levels of INCLUDE");
      const std::filesystem::path inc = path.parent_path() / std::string(t.substr(q1 + 1, q2 - q1 - 1));
      collect_bulk(inc, read_file(inc, "Nastran INCLUDE file", limits::max_fe_file_bytes), out, depth + 1);
      out.set_source(source);
      continue;
    }
    out.record(line, i + 1, i + 1 < lines.size() ? lines[i + 1] : std::string_view{});
  }
}

// ---- shared assembly --------------------------------------------------------------------

struct ModeData {
  int mode = 0;
  double eigenvalue = FeStep::nan, cycles = FeStep::nan, mass = FeStep::nan, stiffness = FeStep::nan;
  std::size_t line = 0;  // where its eigenvector starts (for messages)
  std::vector<std::pair<long long, std::array<double, 6>>> rows;
  std::vector<std::size_t> row_lines;
  bool has_vector = false;
  bool is_static = false;
};

/// Builds the model: nodes from the geometry (or from the eigenvector grids), one step per mode.
FeModel assemble(const std::string& source, FeFormat format, std::vector<ModeData>& modes,
                 const std::vector<FeNode>* geometry, std::vector<std::string> warnings) {
  FeModel m;
  m.source = source;
  m.format = format;
  m.warnings = std::move(warnings);
  if (geometry != nullptr && !geometry->empty()) {
    m.nodes = *geometry;
  } else {
    m.has_coordinates = false;
    std::set<long long> ids;
    for (const ModeData& d : modes)
      for (const auto& [id, v] : d.rows)
        if (ids.insert(id).second)
          m.nodes.push_back(FeNode{id, Eigen::Vector3d::Constant(FeStep::nan)});
  }
  m.index_nodes();
  for (ModeData& d : modes) {
    FeStep s;
    s.analysis = d.is_static ? FeAnalysis::static_ : FeAnalysis::frequency;
    s.number = d.mode;
    s.mode = d.is_static ? 0 : d.mode;
    if (!d.is_static) {
      s.eigenvalue = d.eigenvalue;
      s.frequency_hz = std::isfinite(d.cycles) ? d.cycles : std::sqrt(std::max(0.0, d.eigenvalue)) / kTwoPi;
      s.value = s.frequency_hz;
      s.generalized_mass = d.mass;
      s.generalized_stiffness = d.stiffness;
    }
    if (d.has_vector) {
      s.displacement = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(m.nodes.size()), 6, FeStep::nan);
      std::vector<char> seen(m.nodes.size(), 0);
      for (std::size_t r = 0; r < d.rows.size(); ++r) {
        const auto& [id, v] = d.rows[r];
        const int k = m.node_index(id);
        const std::string what = d.is_static ? std::string("the displacement table")
                                             : fmt::format("the eigenvector of mode {}", d.mode);
        if (k < 0)
          fe_detail::fail(source, d.row_lines[r], fmt::format("{} gives grid {}, which is not in the model's GRID entries", what, id),
                          "eigenvector rows for the grids of the model (check the geometry file)");
        if (seen[static_cast<std::size_t>(k)])
          fe_detail::fail(source, d.row_lines[r], fmt::format("{} gives grid {} twice", what, id), "one row per grid");
        seen[static_cast<std::size_t>(k)] = 1;
        for (int c = 0; c < 6; ++c) s.displacement(k, c) = v[static_cast<std::size_t>(c)];
      }
      // A mode shape is never zero: an all-zero eigenvector (a blanked or padded file) would
      // be classified as nothing and silently dropped from the modes.
      if (!d.is_static && !d.rows.empty() && !(s.displacement.array().isFinite() && s.displacement.array() != 0.0).any())
        fe_detail::fail(source, d.line, fmt::format("the eigenvector of mode {} is zero at every grid", d.mode),
                        "a mode shape with non-zero displacements (is the file cut or blanked?)");
    }
    m.steps.push_back(std::move(s));
  }
  return m;
}

bool is_page_header(std::string_view line) {
  return !line.empty() && line.front() == '1' && contains(line, "PAGE");
}

/// A grid-point row "id type v1 .. v6" of an f06 vector table; false if the line is not one.
bool grid_row(std::string_view line, long long& id, char& type, std::array<double, 6>& v, int& count) {
  const std::vector<std::string_view> w = words(line.size() > 1 ? line.substr(1) : std::string_view{});
  if (w.size() < 3 || w.size() > 8 || !parse_integer(w[0], id) || w[1].size() != 1 || !std::isalpha(static_cast<unsigned char>(w[1][0])))
    return false;
  type = w[1][0];
  count = static_cast<int>(w.size()) - 2;
  for (int c = 0; c < count; ++c)
    if (!parse_real(w[static_cast<std::size_t>(2 + c)], v[static_cast<std::size_t>(c)])) return false;
  return true;
}

}  // namespace

// ---- f06 ------------------------------------------------------------------------------------

FeModel parse_f06(std::string_view text, const std::string& source, const std::vector<FeNode>* geometry) {
  const Lines lines(text);
  std::vector<std::string> warnings;
  std::map<int, ModeData> table;  // mode -> eigenvalue row
  std::size_t table_line = 0;
  bool table_read = false;
  std::map<int, ModeData> vectors;
  GridCollector echo(source);
  bool in_echo = false;

  enum class State { none, eigenvalues, eigenvector } state = State::none;
  int current_mode = 0;
  int header_skip = 0;
  std::optional<double> last_eigenvalue;
  std::size_t last_eigenvalue_line = 0;
  std::set<char> warned_types;

  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::string_view line = lines[i];
    const std::size_t lineno = i + 1;
    if (is_page_header(line)) {
      header_skip = 2;  // subtitle and label lines follow the title line
      continue;
    }
    if (header_skip > 0) {
      --header_skip;
      continue;
    }
    const std::string_view body = trim(line.size() > 1 ? line.substr(1) : std::string_view{});
    if (body.empty()) continue;

    if (contains(line, "S O R T E D   B U L K   D A T A   E C H O")) {
      in_echo = true;
      continue;
    }
    if (in_echo) {
      if (fe_detail::starts_with(body, "ENDDATA") || contains(line, "TOTAL COUNT=")) {
        in_echo = false;
        continue;
      }
      // "   14-        GRID    1 ..." : the card starts 9 columns after the dash
      const std::vector<std::string_view> w = words(line);
      long long count = 0;
      if (!w.empty() && w[0].size() > 1 && w[0].back() == '-' && parse_integer(w[0].substr(0, w[0].size() - 1), count)) {
        const std::size_t dash = line.find('-');
        const std::string_view card = dash + 9 < line.size() ? line.substr(dash + 9) : std::string_view{};
        std::string_view next;
        if (i + 1 < lines.size()) {
          const std::string_view nl = lines[i + 1];
          const std::size_t nd = nl.find('-');
          if (nd != std::string_view::npos && nd + 9 < nl.size()) next = nl.substr(nd + 9);
        }
        echo.record(card, lineno, next);
      }
      continue;
    }

    if (contains(line, "R E A L   E I G E N V A L U E S")) {
      if (state == State::eigenvalues) continue;  // repeated title after a page break
      if (table_read)
        fe_detail::fail(source, lineno, "a second REAL EIGENVALUES table",
                        "one SOL 103 subcase (several eigenvalue tables are not supported)");
      state = State::eigenvalues;
      table_read = true;
      table_line = lineno;
      continue;
    }
    if (contains(line, "E I G E N V E C T O R   N O .")) {
      if (contains(line, "C O M P L E X"))
        fe_detail::fail(source, lineno, "a complex eigenvector table", "real eigenvectors (SOL 103)");
      const std::size_t at = line.find("N O .");
      long long n = 0;
      if (!parse_integer(line.substr(at + 5), n) || n <= 0)
        fe_detail::fail(source, lineno, fmt::format("bad eigenvector number in {}", quoted(line.substr(at))),
                        "'R E A L   E I G E N V E C T O R   N O .  <n>'");
      current_mode = static_cast<int>(n);
      ModeData& d = vectors[current_mode];
      if (!d.has_vector) {
        d.mode = current_mode;
        d.has_vector = true;
        d.line = lineno;
        if (last_eigenvalue && lineno - last_eigenvalue_line <= 3) d.eigenvalue = *last_eigenvalue;
      }
      state = State::eigenvector;
      last_eigenvalue.reset();
      continue;
    }
    if (fe_detail::starts_with(body, "EIGENVALUE =")) {
      double v = 0;
      const std::vector<std::string_view> w = words(body.substr(12));
      if (w.empty() || !parse_real(w[0], v))
        fe_detail::fail(source, lineno, fmt::format("bad eigenvalue in {}", quoted(body)), "'EIGENVALUE = <number>'");
      last_eigenvalue = v;
      last_eigenvalue_line = lineno;
      continue;
    }

    if (state == State::eigenvalues) {
      if ((contains(body, "MODE") && contains(body, "EXTRACTION")) || (contains(body, "NO.") && contains(body, "ORDER")))
        continue;
      const std::vector<std::string_view> w = words(body);
      long long mode = 0, order = 0;
      if (w.size() == 7 && parse_integer(w[0], mode) && parse_integer(w[1], order)) {
        ModeData d;
        d.mode = static_cast<int>(mode);
        d.line = lineno;
        double* targets[] = {&d.eigenvalue, nullptr, &d.cycles, &d.mass, &d.stiffness};
        for (int c = 0; c < 5; ++c) {
          double v = 0;
          if (!parse_real(w[static_cast<std::size_t>(2 + c)], v))
            fe_detail::fail(source, lineno, fmt::format("bad number {} in the eigenvalue table", quoted(w[static_cast<std::size_t>(2 + c)])),
                            "mode, extraction order, eigenvalue, radians, cycles, generalized mass and stiffness");
          if (targets[c] != nullptr) *targets[c] = v;
        }
        if (mode <= 0 || !table.emplace(d.mode, d).second)
          fe_detail::fail(source, lineno, fmt::format("mode {} appears twice in the eigenvalue table", mode),
                          "each mode number once");
        continue;
      }
      if (w.size() >= 2 && parse_integer(w[0], mode) && parse_integer(w[1], order))
        fe_detail::fail(source, lineno, fmt::format("an eigenvalue table row with {} fields", w.size()),
                        "7 fields: mode, extraction order, eigenvalue, radians, cycles, generalized mass, "
                        "generalized stiffness");
      state = State::none;  // the table ended
      continue;
    }
    if (state == State::eigenvector) {
      if (contains(body, "POINT ID.") || fe_detail::starts_with(body, "CYCLES")) continue;
      long long id = 0;
      char type = 0;
      std::array<double, 6> v{};
      int count = 0;
      if (grid_row(line, id, type, v, count)) {
        if (type != 'G') {
          if (warned_types.insert(type).second)
            warnings.push_back(fmt::format("{}:{}: points of type {} (not grids) are skipped", source, lineno, type));
          continue;
        }
        if (count != 6)
          fe_detail::fail(source, lineno, fmt::format("grid {} has {} values in the eigenvector of mode {}", id, count, current_mode),
                          "6 values T1 T2 T3 R1 R2 R3");
        ModeData& d = vectors[current_mode];
        d.rows.emplace_back(id, v);
        d.row_lines.push_back(lineno);
        continue;
      }
      const std::vector<std::string_view> w = words(body);
      long long probe = 0;
      if (!w.empty() && parse_integer(w[0], probe) && w.size() >= 2 && w[1].size() == 1)
        fe_detail::fail(source, lineno, fmt::format("bad eigenvector row {}", quoted(body)),
                        "'<grid> G <T1> <T2> <T3> <R1> <R2> <R3>' with numbers");
      state = State::none;
      continue;
    }
  }

  if (!table_read && vectors.empty())
    fe_detail::fail(source, lines.size(), "no REAL EIGENVALUES table and no REAL EIGENVECTOR tables",
                    "the printed output of a Nastran SOL 103 (normal modes) run");
  if (!table_read)
    fe_detail::fail(source, vectors.begin()->second.line, "eigenvector tables but no REAL EIGENVALUES table",
                    "the REAL EIGENVALUES table of the run (the f06 is incomplete?)");
  if (table.empty())
    fe_detail::fail(source, table_line, "the REAL EIGENVALUES table has no rows", "one row per mode");

  std::vector<ModeData> modes;
  for (auto& [mode, d] : table) {
    const auto it = vectors.find(mode);
    if (it != vectors.end()) {
      ModeData& v = it->second;
      if (v.rows.empty())
        fe_detail::fail(source, v.line, fmt::format("the eigenvector of mode {} has no grid rows", mode), "grid rows");
      if (std::isfinite(v.eigenvalue) &&
          std::abs(v.eigenvalue - d.eigenvalue) > 1e-5 * std::max(std::abs(d.eigenvalue), 1e-12))
        fe_detail::fail(source, v.line,
                        fmt::format("the eigenvector of mode {} is printed with EIGENVALUE = {}, the eigenvalue "
                                    "table (line {}) gives {}",
                                    mode, v.eigenvalue, d.line, d.eigenvalue),
                        "eigenvectors matching the eigenvalue table");
      d.rows = std::move(v.rows);
      d.row_lines = std::move(v.row_lines);
      d.has_vector = true;
      vectors.erase(it);
    }
    modes.push_back(std::move(d));
  }
  if (!vectors.empty())
    fe_detail::fail(source, vectors.begin()->second.line,
                    fmt::format("eigenvector number {} has no row in the REAL EIGENVALUES table (line {}, {} modes)",
                                vectors.begin()->first, table_line, table.size()),
                    "one eigenvalue row for every eigenvector (mode table count mismatch)");
  std::vector<int> without;
  for (const ModeData& d : modes)
    if (!d.has_vector) without.push_back(d.mode);
  if (!without.empty())
    warnings.push_back(fmt::format("{}: {} of {} modes have no eigenvector table (first: mode {}); they have a "
                                   "frequency only",
                                   source, without.size(), modes.size(), without.front()));
  const std::vector<FeNode>* grids = geometry;
  if (grids == nullptr && !echo.grids.empty()) grids = &echo.grids;
  return assemble(source, FeFormat::f06, modes, grids, std::move(warnings));
}

FeModel read_f06(const std::filesystem::path& path, const std::filesystem::path& geometry) {
  std::optional<std::vector<FeNode>> grids;
  if (!geometry.empty()) grids = read_nastran_grids(geometry);
  const std::string text = read_file(path, "FE results file", limits::max_fe_file_bytes);
  return parse_f06(text, path.string(), grids ? &*grids : nullptr);
}

// ---- pch ------------------------------------------------------------------------------------

FeModel parse_pch(std::string_view text, const std::string& source, const std::vector<FeNode>* geometry) {
  const Lines lines(text);
  std::vector<std::string> warnings;
  enum class Kind { unknown, eigenvector, displacement, skipped } kind = Kind::unknown;
  std::map<int, ModeData> modes;
  std::vector<ModeData> statics;
  ModeData* current = nullptr;
  std::optional<double> eigenvalue;
  std::optional<int> mode;
  std::set<std::string> warned;
  long long pending_id = -1;  // grid waiting for its -CONT- record
  std::size_t pending_line = 0;
  std::array<double, 6> pending{};

  const auto flush_check = [&](std::size_t lineno) {
    if (pending_id >= 0)
      fe_detail::fail(source, lineno, fmt::format("grid {} (line {}) has no -CONT- record with R1 R2 R3", pending_id, pending_line),
                      "a '-CONT-' record after each grid record");
  };
  const auto read3 = [&](std::string_view rec, std::size_t lineno, double* out) {
    for (int c = 0; c < 3; ++c) {
      const std::string_view f = field(rec, 19 + 18 * static_cast<std::size_t>(c), 18);
      if (!parse_real(f, out[c]))
        fe_detail::fail(source, lineno, fmt::format("bad number {} in columns {}-{}", quoted(f), 19 + 18 * c, 36 + 18 * c),
                        "a number in each 18-column field of columns 19-72");
    }
  };

  // The first line of a table header (the $ records before a table's data) not yet followed
  // by a data record; 0 when none: a file cut inside a header would lose its table silently.
  std::size_t open_header = 0;
  for (std::size_t i = 0; i < lines.size(); ++i) {
    const std::size_t lineno = i + 1;
    const std::string_view rec = lines[i].substr(0, std::min<std::size_t>(lines[i].size(), 72));
    if (trim(rec).empty()) continue;
    if (rec.front() != '$') open_header = 0;
    if (rec.front() == '$') {
      if (open_header == 0) open_header = lineno;
      flush_check(lineno);
      const std::string_view t = trim(rec.substr(1));
      if (fe_detail::starts_with(t, "TITLE")) {
        kind = Kind::unknown;
        current = nullptr;
        eigenvalue.reset();
        mode.reset();
      } else if (fe_detail::starts_with(t, "EIGENVECTOR")) {
        kind = Kind::eigenvector;
        current = nullptr;  // the rows after it are the mode's, not the previous table's
      } else if (fe_detail::starts_with(t, "DISPLACEMENT")) {
        kind = Kind::displacement;
        // A new static case: `current` pointed into `statics`, which emplace_back may move
        // (fuzz_pch found the use after free: rows of a second table written to freed memory).
        current = nullptr;
        statics.emplace_back();
        statics.back().is_static = true;
        statics.back().has_vector = true;
        statics.back().line = lineno;
        statics.back().mode = static_cast<int>(statics.size());
      } else if (fe_detail::starts_with(t, "EIGENVALUE")) {
        const std::size_t eq = t.find('='), m = t.find("MODE");
        double v = 0;
        long long n = 0;
        if (eq == std::string_view::npos || m == std::string_view::npos || m < eq ||
            !parse_real(t.substr(eq + 1, m - eq - 1), v) || t.find('=', m) == std::string_view::npos ||
            !parse_integer(t.substr(t.find('=', m) + 1), n) || n <= 0)
          fe_detail::fail(source, lineno, fmt::format("bad eigenvalue header {}", quoted(t)),
                          "'$EIGENVALUE = <number>  MODE = <n>'");
        eigenvalue = v;
        mode = static_cast<int>(n);
        current = nullptr;
      } else if (fe_detail::starts_with(t, "SUBTITLE") || fe_detail::starts_with(t, "LABEL") ||
                 fe_detail::starts_with(t, "REAL OUTPUT") || fe_detail::starts_with(t, "SUBCASE") ||
                 fe_detail::starts_with(t, "ELEMENT TYPE")) {
        // header lines that do not change the table kind
      } else {
        if (kind == Kind::unknown) {
          kind = Kind::skipped;
          std::string name(t.substr(0, t.find_first_of("=")));
          name = std::string(trim(name));
          if (warned.insert(name).second)
            warnings.push_back(fmt::format("{}:{}: punch table '{}' is not used by beamsense; skipped", source, lineno, name));
        }
        if (contains(t, "IMAGINARY") || contains(t, "MAGNITUDE"))
          fe_detail::fail(source, lineno, "complex punch output", "real output (SOL 103 eigenvectors)");
      }
      continue;
    }
    if (kind == Kind::skipped) continue;
    if (kind == Kind::unknown)
      fe_detail::fail(source, lineno, fmt::format("a data record {} before any table header", quoted(rec)),
                      "'$TITLE', '$EIGENVECTOR' / '$DISPLACEMENTS' header records first");
    if (fe_detail::starts_with(rec, "-CONT-")) {
      if (pending_id < 0)
        fe_detail::fail(source, lineno, "a -CONT- record without a grid record before it", "a grid record first");
      read3(rec, lineno, pending.data() + 3);
      if (current == nullptr) {
        if (kind == Kind::eigenvector) {
          if (!mode)
            fe_detail::fail(source, pending_line, "an eigenvector record without a '$EIGENVALUE = .. MODE = n' header",
                            "the mode header before the eigenvector");
          ModeData& d = modes[*mode];
          if (!d.has_vector) {
            d.mode = *mode;
            d.eigenvalue = *eigenvalue;
            d.has_vector = true;
            d.line = pending_line;
          }
          current = &d;
        } else {
          current = &statics.back();
        }
      }
      current->rows.emplace_back(pending_id, pending);
      current->row_lines.push_back(pending_line);
      pending_id = -1;
      continue;
    }
    flush_check(lineno);
    long long id = 0;
    const std::string_view type = trim(field(rec, 11, 8));
    if (!parse_integer(field(rec, 1, 10), id))
      fe_detail::fail(source, lineno, fmt::format("bad grid id {}", quoted(field(rec, 1, 10))),
                      "a grid id in columns 1-10");
    if (type != "G") {
      if (warned.insert("type " + std::string(type)).second)
        warnings.push_back(fmt::format("{}:{}: points of type '{}' (not grids) are skipped", source, lineno, type));
      continue;
    }
    read3(rec, lineno, pending.data());
    pending_id = id;
    pending_line = lineno;
  }
  flush_check(lines.size());
  if (open_header != 0 && kind != Kind::skipped)
    fe_detail::fail(source, open_header,
                    "the file ends inside the table header that starts here, before any data record (a cut punch "
                    "file?)",
                    "each $EIGENVECTOR / $DISPLACEMENTS header followed by its grid records");
  std::vector<ModeData> all;
  for (auto& [n, d] : modes) all.push_back(std::move(d));
  for (ModeData& d : statics) all.push_back(std::move(d));
  if (all.empty())
    fe_detail::fail(source, lines.size(), "no $EIGENVECTOR or $DISPLACEMENTS table",
                    "a punch file with DISP(PUNCH) output of a Nastran run");
  return assemble(source, FeFormat::pch, all, geometry, std::move(warnings));
}

FeModel read_pch(const std::filesystem::path& path, const std::filesystem::path& geometry) {
  std::optional<std::vector<FeNode>> grids;
  if (!geometry.empty()) grids = read_nastran_grids(geometry);
  const std::string text = read_file(path, "FE results file", limits::max_fe_file_bytes);
  return parse_pch(text, path.string(), grids ? &*grids : nullptr);
}

// ---- bulk data ------------------------------------------------------------------------------

std::vector<FeNode> parse_nastran_grids(std::string_view text, const std::string& source) {
  GridCollector out(source);
  const Lines lines(text);
  for (std::size_t i = 0; i < lines.size(); ++i)
    out.record(lines[i], i + 1, i + 1 < lines.size() ? lines[i + 1] : std::string_view{});
  return std::move(out.grids);
}

std::vector<FeNode> read_nastran_grids(const std::filesystem::path& path) {
  const std::string source = path.string();
  GridCollector out(source);
  collect_bulk(path, read_file(path, "FE results file", limits::max_fe_file_bytes), out, 0);
  if (out.grids.empty())
    throw InputError(fmt::format("{}: no GRID entries; expected a Nastran bulk data file with the model's grids",
                                 source),
                     source);
  return std::move(out.grids);
}

}  // namespace beamsense
