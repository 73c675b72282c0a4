// The modes YAML: reader and writer (modes_file.hpp, docs/file-formats.md).
#include "beamsense/io/modes_file.hpp"

#include <Eigen/Core>

#include "beamsense/io/csv.hpp"
#include "beamsense/io/limits.hpp"
#include "yaml_value.hpp"

namespace beamsense {
namespace {

using namespace io_detail;

/// The directions a modes file holds, by name.
constexpr EnumNameTable<ModeDirection, 3> kBendingTorsionNames{{{ModeDirection::chordwise, "chordwise"},
                                                                 {ModeDirection::flapwise, "flapwise"},
                                                                 {ModeDirection::torsion, "torsion"}}};

std::string yaml_quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    if (c == '\n') {
      out += "\\n";
      continue;
    }
    out += c;
  }
  return out + "\"";
}

void append_list(std::string& out, const std::vector<double>& v) {
  out += '[';
  for (std::size_t i = 0; i < v.size(); ++i) {
    if (i > 0) out += ", ";
    append_number(out, v[i]);
  }
  out += "]\n";
}

}  // namespace

ModesFile read_modes_file(const fs::path& path, double length) {
  ModesFile f;
  f.source = path.string();
  f.length = length;
  const Value top(f.source, parse_yaml(read_text(path, "modes YAML file"), f.source), "", 1);
  static constexpr std::string_view keys[] = {"beamsense_modes", "length", "xi", "modes", "description"};
  top.check_keys(keys, "a modes file {beamsense_modes: 1, length, xi, modes} (docs/file-formats.md)");
  const Value version = top.require("beamsense_modes", "beamsense_modes: 1");
  if (version.integer("the format version 1") != 1)
    version.fail(fmt::format("format version {} is not supported", version.text("1")), "1");
  const double l = top.positive("length", "the beam length in m (a number > 0)");
  if (top.has("description")) f.description = top.get("description").text("a description (text)");
  if (std::abs(l - length) > 1e-9 * length)
    top.get("length").fail(fmt::format("{} m differs from the configuration's beam.length {} m", l, length),
                           "the beam length of the configuration");
  const Value xi = top.require("xi", "a list of span positions in m");
  const std::string xi_form = fmt::format("at least 4 strictly increasing span positions in [0, {}] m", length);
  f.xi = xi.increasing_numbers(xi_form, 4);
  if (f.xi.front() < 0.0 || f.xi.back() > length * (1.0 + 1e-9))
    xi.fail(fmt::format("the positions run from {} to {} m", f.xi.front(), f.xi.back()), xi_form);

  const Value modes = top.require("modes", "a list of modes {direction, frequency_hz, value, d1, d2}");
  f.modes_line = modes.line();
  const std::size_t n = modes.expect_sequence("a list of modes {direction, frequency_hz, value, d1, d2}");
  const std::string values_form = fmt::format("{} numbers, one per xi", f.xi.size());
  const std::string limit_form = fmt::format("at most {} modes per direction (docs/file-formats.md \"Limits\")",
                                             limits::max_modes_per_direction);
  constexpr std::size_t directions = kBendingTorsionNames.size();
  if (n > directions * static_cast<std::size_t>(limits::max_modes_per_direction))  // before reading any mode
    modes.fail(fmt::format("{} modes is more than {} directions x the limit of {}", n, directions,
                           limits::max_modes_per_direction),
               limit_form);
  std::map<ModeDirection, int> per_direction;
  for (std::size_t i = 0; i < n; ++i) {
    const Value m = modes.at(i);
    static constexpr std::string_view mode_keys[] = {"direction", "frequency_hz", "value", "d1", "d2"};
    m.check_keys(mode_keys, "a mode {direction, frequency_hz, value, d1, d2}");
    ModesFileMode mode;
    mode.path = m.path();
    mode.line = m.line();
    const Value direction = m.require("direction", one_of(enum_names(kBendingTorsionNames)));
    mode.direction = direction.choice(kBendingTorsionNames, "direction");
    if (++per_direction[mode.direction] > limits::max_modes_per_direction)
      direction.fail(fmt::format("more than {} {} modes", limits::max_modes_per_direction, to_string(mode.direction)),
                     limit_form);
    if (m.has("frequency_hz"))
      mode.frequency_hz = m.get("frequency_hz").number_where(nonnegative, "a frequency in Hz (>= 0)");
    for (const auto& [key, out] :
         {std::pair{"value", &mode.value}, std::pair{"d1", &mode.d1}, std::pair{"d2", &mode.d2}}) {
      const Value q = std::string_view(key) == "value" ? m.require(key, values_form) : m.get(key);
      if (!q.present()) continue;
      *out = q.numbers(values_form);
      if (out->size() != f.xi.size()) q.fail(fmt::format("{} numbers", out->size()), values_form);
    }
    f.modes.push_back(std::move(mode));
  }
  return f;
}

std::shared_ptr<const ModeSet> tabulated_modes(const ModesFile& f, ModeDirection direction, int count,
                                               const std::string& config_source) {
  std::vector<const ModesFileMode*> chosen;
  for (const ModesFileMode& m : f.modes)
    if (m.direction == direction && static_cast<int>(chosen.size()) < count) chosen.push_back(&m);
  const std::string_view name = to_string(direction);
  if (static_cast<int>(chosen.size()) < count)
    throw ConfigError(fmt::format("{}:{}: modes: {} {} mode{} in the file, {} asks for {} (modes.{}.count); "
                                  "expected at least {} {} modes",
                                  f.source, f.modes_line, chosen.size(), name, chosen.size() == 1 ? "" : "s",
                                  config_source, count, name, count, name),
                      f.source, f.modes_line);
  const auto rows = static_cast<Eigen::Index>(f.xi.size());
  const auto cols = static_cast<Eigen::Index>(count);
  const auto all_or_none = [&](auto has, std::string_view what) {
    const bool first = chosen.empty() || has(*chosen.front());
    for (const ModesFileMode* m : chosen)
      if (has(*m) != first)
        throw ConfigError(fmt::format("{}:{}: {}.{}: given for some {} modes but not for others; expected {} "
                                      "for all or none of the first {} {} modes",
                                      f.source, m->line, m->path, what, name, what, count, name),
                          f.source, m->line);
    return first;
  };
  const bool has_d1 = all_or_none([](const ModesFileMode& m) { return !m.d1.empty(); }, "d1");
  const bool has_d2 = all_or_none([](const ModesFileMode& m) { return !m.d2.empty(); }, "d2");
  const bool has_f = all_or_none([](const ModesFileMode& m) { return m.frequency_hz.has_value(); }, "frequency_hz");
  Eigen::MatrixXd value(rows, cols), d1(has_d1 ? rows : 0, has_d1 ? cols : 0),
      d2(has_d2 ? rows : 0, has_d2 ? cols : 0);
  std::vector<double> frequencies;
  for (Eigen::Index j = 0; j < cols; ++j) {
    const ModesFileMode& m = *chosen[static_cast<std::size_t>(j)];
    value.col(j) = Eigen::Map<const Eigen::VectorXd>(m.value.data(), rows);
    if (has_d1) d1.col(j) = Eigen::Map<const Eigen::VectorXd>(m.d1.data(), rows);
    if (has_d2) d2.col(j) = Eigen::Map<const Eigen::VectorXd>(m.d2.data(), rows);
    if (has_f) frequencies.push_back(*m.frequency_hz);
  }
  try {
    return std::make_shared<const TabulatedModes>(f.xi, std::move(value), std::move(d1), std::move(d2),
                                                  std::move(frequencies), fmt::format("{} ({})", f.source, name));
  } catch (const ConfigError&) {
    throw;
  } catch (const InputError& e) {
    throw ConfigError(
        fmt::format("{}:{}: modes: {}; expected valid tabulated {} modes", f.source, f.modes_line, e.what(), name),
        f.source, f.modes_line);
  }
}

std::string modes_file_text(const ModesFile& file) {
  std::string out;
  for (const std::string& c : file.comments) out += "# " + c + "\n";
  out += "beamsense_modes: 1\n";
  out += "description: " + yaml_quoted(file.description) + "\n";
  out += "length: ";
  append_number(out, file.length);
  out += "\nxi: ";
  append_list(out, file.xi);
  out += "modes:";
  if (file.modes.empty()) out += " []";
  out += "\n";
  for (const ModesFileMode& m : file.modes) {
    if (!m.comment.empty()) out += "  # " + m.comment + "\n";
    out += fmt::format("  - direction: {}\n", to_string(m.direction));
    if (m.frequency_hz) {
      out += "    frequency_hz: ";
      append_number(out, *m.frequency_hz);
      out += "\n";
    }
    out += "    value: ";
    append_list(out, m.value);
    if (!m.d1.empty()) {
      out += "    d1: ";
      append_list(out, m.d1);
    }
    if (!m.d2.empty()) {
      out += "    d2: ";
      append_list(out, m.d2);
    }
  }
  for (const std::string& c : file.trailer) out += "# " + c + "\n";
  return out;
}

void write_modes_file(const std::filesystem::path& path, const ModesFile& file) {
  AtomicOutputFile out(path);
  out.write(modes_file_text(file));
  out.commit();
}

}  // namespace beamsense
