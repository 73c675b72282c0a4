// CalculiX .frd (ASCII) reader.
//
// Format: the CalculiX GraphiX manual, "Result Format" (cgx_2.x doc, nodes "Nodal Point
// Coordinate Block", "Element Definition Block", "Parameter Header Record", "Nodal Results
// Block"): fixed-column records
//   2C header  (1X,'   2','C',18X,I12,37X,I1)   NUMNOD, FORMAT (0 short, 1 long, 2/3 binary)
//   node       (1X,'-1',I5|I10,3E12.5)         then (1X,'-3')
//   3C header  as 2C;  element (1X,'-1',I5|I10,3I5) id type group material,
//              node lines (1X,'-2',I5|I10 ...)
//   1P<name>   parameter, value in columns 25-36 (1PMODE, 1PGM, 1PGK, 1PSTEP ...)
//   100C       (1X,' 100','C',6A1,E12.5,I12,20A1,I2,I5,10A1,I2)
//              VALUE (13-24), NUMNOD (25-36), ICTYPE (57-58), NUMSTP (59-63), ANALYS (64-73),
//              FORMAT (74-75)
//   -4         (1X,I2,2X,8A1,2I5) dataset NAME (6-13), NCOMPS (14-18)
//   -5         (1X,I2,2X,8A1,5I5,8A1) component NAME, ..., IEXIST (34-38; 1 = not stored)
//   -1 / -2    (1X,I2,I5|I10,6E12.5) values, continued on -2 records; block ends with -3
//   9999       end of data
// Values are read by column (E12.5 fields touch: "-1.23456E-01-2.34567E-02"). The frequency
// written by ccx in the VALUE field of a modal step is in cycles per time (Hz); 1PGK is
// (2 pi f)^2 for mass-normalised modes (1PGM = 1).
#include <algorithm>
#include <cmath>
#include <numbers>
#include <optional>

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

/// Number of nodes of a CalculiX element type (0 = unknown: take the -2 records as they come).
int nodes_of_type(int type) {
  static constexpr int table[] = {0, 8, 6, 4, 20, 15, 10, 3, 6, 4, 8, 2, 3};
  return type >= 1 && type <= 12 ? table[type] : 0;
}

class FrdParser {
 public:
  FrdParser(std::string_view text, const std::string& source) : lines_(text), source_(source) {
    model_.source = source;
    model_.format = FeFormat::frd;
  }

  FeModel parse() {
    bool ended = false;
    while (i_ < lines_.size()) {
      const std::string_view line = lines_[i_];
      const std::string_view t = trim(line);
      if (t.empty()) {
        ++i_;
        continue;
      }
      if (fe_detail::starts_with(t, "9999")) {
        ended = true;
        break;
      }
      if (fe_detail::starts_with(t, "100C")) {
        results_block();
      } else if (fe_detail::starts_with(t, "1C") || fe_detail::starts_with(t, "1U")) {
        ++i_;
      } else if (fe_detail::starts_with(t, "1P")) {
        parameter(line);
        ++i_;
      } else if (fe_detail::starts_with(t, "2C")) {
        node_block();
      } else if (fe_detail::starts_with(t, "3C")) {
        element_block();
      } else {
        fail(i_, fmt::format("unknown record {}", quoted(line)),
             "a block header (1C, 1U, 1P, 2C, 3C, 100C) or the end record 9999");
      }
    }
    if (!ended)
      fail(lines_.empty() ? 0 : lines_.size() - 1, "the file ends without the 9999 end record (truncated?)",
           "a complete frd file ending with 9999");
    if (!model_.elements.empty()) {
      for (const FeElement& e : model_.elements)
        for (long long n : e.nodes)
          if (model_.node_index(n) < 0)
            throw InputError(fmt::format("{}: element {} refers to node {}, which the 2C block does not define; "
                                         "expected the element's nodes in the node block",
                                         source_, e.id, n),
                             source_);
    }
    return std::move(model_);
  }

 private:
  [[noreturn]] void fail(std::size_t index, const std::string& what, const std::string& expected) const {
    fe_detail::fail(source_, index + 1, what, expected);
  }

  /// Record key of a data line: "-1", "-2", "-3", "-4", "-5" (columns 2-3), else empty.
  static std::string_view key(std::string_view line) {
    const std::string_view k = trim(field(line, 1, 3));
    return (k.size() == 2 && k[0] == '-') ? k : std::string_view{};
  }

  long long integer(std::string_view text, std::size_t index, const char* what) const {
    long long v = 0;
    if (!parse_integer(text, v)) fail(index, fmt::format("bad {} {}", what, quoted(text)), fmt::format("an integer {}", what));
    return v;
  }
  double real(std::string_view text, std::size_t index, const char* what) const {
    double v = 0;
    if (!parse_real(text, v))
      fail(index, fmt::format("bad number {} for {}", quoted(text), what), "a number in a 12-column E12.5 field");
    return v;
  }

  /// FORMAT of a 2C/3C/100C header -> node-id width (5 short, 10 long); binary is refused.
  std::size_t id_width(std::string_view format_text, std::size_t index) const {
    long long format = 0;
    if (!trim(format_text).empty()) format = integer(format_text, index, "format indicator");
    if (format == 2 || format == 3)
      fail(index, "binary frd block (format indicator 2/3)",
           "an ASCII frd file (CalculiX writes ASCII unless *NODE FILE / OUTPUT asks for binary)");
    if (format != 0 && format != 1) fail(index, fmt::format("format indicator {}", format), "0 (short) or 1 (long)");
    return format == 0 ? 5 : 10;
  }

  void parameter(std::string_view line) {
    const std::string_view t = trim(line);
    const std::string_view name = trim(t.substr(2, std::min<std::size_t>(t.size() - 2, 18)));
    const std::string_view value = field(line, 25, 12);
    if (name.rfind("MODE", 0) == 0 && name.size() == 4) {
      pending_mode_ = static_cast<int>(integer(value, i_, "mode number (1PMODE)"));
    } else if (name == "GM") {
      pending_gm_ = real(value, i_, "the generalized mass (1PGM)");
    } else if (name == "GK") {
      pending_gk_ = real(value, i_, "the generalized stiffness (1PGK)");
    }
  }

  void node_block() {
    const std::size_t header = i_;
    const std::string_view h = lines_[i_];
    const long long declared = trim(field(h, 25, 12)).empty() ? -1 : integer(field(h, 25, 12), i_, "node count");
    const std::size_t w = id_width(field(h, 74, 2), i_);
    if (!model_.nodes.empty()) fail(i_, "a second node block (2C)", "one node block");
    ++i_;
    for (;; ++i_) {
      if (i_ >= lines_.size())
        fail(lines_.size() - 1, fmt::format("the node block (2C at line {}) ends without its -3 record (truncated?)",
                                            header + 1),
             "node records ' -1 id x y z' and a closing ' -3'");
      const std::string_view line = lines_[i_];
      const std::string_view k = key(line);
      if (k == "-3") break;
      if (k != "-1")
        fail(i_, fmt::format("{} in the node block", quoted(line)), "a node record ' -1 id x y z' or the end ' -3'");
      FeNode n;
      n.id = integer(field(line, 4, w), i_, "node number");
      for (int c = 0; c < 3; ++c) n.x[c] = real(field(line, 4 + w + 12 * c, 12), i_, "a node coordinate");
      model_.nodes.push_back(n);
    }
    if (declared >= 0 && static_cast<std::size_t>(declared) != model_.nodes.size())
      fail(header, fmt::format("the node block declares {} nodes but has {}", declared, model_.nodes.size()),
           "as many node records as the 2C header declares");
    try {
      model_.index_nodes();
    } catch (const InputError&) {
      fail(header, "the node block defines a node number twice", "unique node numbers");
    }
    ++i_;
  }

  void element_block() {
    const std::size_t header = i_;
    const std::string_view h = lines_[i_];
    const long long declared = trim(field(h, 25, 12)).empty() ? -1 : integer(field(h, 25, 12), i_, "element count");
    const std::size_t w = id_width(field(h, 74, 2), i_);
    ++i_;
    FeElement* current = nullptr;
    std::size_t read = 0;
    for (;; ++i_) {
      if (i_ >= lines_.size())
        fail(lines_.size() - 1,
             fmt::format("the element block (3C at line {}) ends without its -3 record (truncated?)", header + 1),
             "element records (-1, -2) and a closing ' -3'");
      const std::string_view line = lines_[i_];
      const std::string_view k = key(line);
      if (k == "-3") break;
      if (k == "-1") {
        check_complete(current);
        FeElement e;
        e.id = integer(field(line, 4, w), i_, "element number");
        e.type = static_cast<int>(integer(field(line, 4 + w, 5), i_, "element type"));
        const std::string_view g = field(line, 9 + w, 5), m = field(line, 14 + w, 5);
        e.group = trim(g).empty() ? 0 : static_cast<int>(integer(g, i_, "element group"));
        e.material = trim(m).empty() ? 0 : static_cast<int>(integer(m, i_, "element material"));
        model_.elements.push_back(std::move(e));
        current = &model_.elements.back();
        current_line_ = i_;
        ++read;
      } else if (k == "-2") {
        if (current == nullptr) fail(i_, "a node list (-2) before any element (-1)", "an element record ' -1' first");
        const std::size_t width = w;  // node numbers use the id width of the format
        for (std::size_t col = 4; col <= line.size(); col += width) {
          const std::string_view f = field(line, col, width);
          if (trim(f).empty()) continue;
          current->nodes.push_back(integer(f, i_, "element node number"));
        }
        const int expected = nodes_of_type(current->type);
        if (expected > 0 && static_cast<int>(current->nodes.size()) > expected)
          fail(i_, fmt::format("element {} (type {}) has more than {} nodes", current->id, current->type, expected),
               fmt::format("{} node numbers", expected));
      } else {
        fail(i_, fmt::format("{} in the element block", quoted(line)),
             "an element record ' -1', its node list ' -2' or the end ' -3'");
      }
    }
    check_complete(current);
    if (declared >= 0 && static_cast<std::size_t>(declared) != read)
      fail(header, fmt::format("the element block declares {} elements but has {}", declared, read),
           "as many element records as the 3C header declares");
    ++i_;
  }

  void check_complete(const FeElement* e) const {
    if (e == nullptr) return;
    const int expected = nodes_of_type(e->type);
    if (expected > 0 && static_cast<int>(e->nodes.size()) != expected)
      fail(current_line_, fmt::format("element {} (type {}) has {} nodes", e->id, e->type, e->nodes.size()),
           fmt::format("{} node numbers for element type {}", expected, e->type));
  }

  FeAnalysis analysis_of(long long ictype, std::string_view analys) const {
    if (ictype == 2 || analys.rfind("MODAL", 0) == 0) return FeAnalysis::frequency;
    switch (ictype) {
      case 0: return FeAnalysis::static_;
      case 1: return FeAnalysis::time;
      case 3: return FeAnalysis::load_step;
      default: return FeAnalysis::other;
    }
  }

  void results_block() {
    const std::size_t header = i_;
    const std::string_view h = lines_[i_];
    if (model_.nodes.empty()) fail(i_, "a results block (100C) before the node block", "the node block (2C) first");
    const double value = trim(field(h, 13, 12)).empty() ? FeStep::nan : real(field(h, 13, 12), i_, "the 100C value");
    const long long declared = trim(field(h, 25, 12)).empty() ? -1 : integer(field(h, 25, 12), i_, "node count");
    const long long ictype = trim(field(h, 57, 2)).empty() ? 0 : integer(field(h, 57, 2), i_, "analysis type");
    const long long numstp = trim(field(h, 59, 5)).empty() ? 0 : integer(field(h, 59, 5), i_, "step number");
    const std::string analys(trim(field(h, 64, 10)));
    const std::size_t w = id_width(field(h, 74, 2), i_);
    ++i_;

    // -4 dataset header
    if (i_ >= lines_.size() || key(lines_[i_]) != "-4")
      fail(std::min(i_, lines_.size() - 1), "a results block without its dataset record",
           "' -4  NAME  NCOMPS  IRTYPE' after the 100C header");
    const std::string name(trim(field(lines_[i_], 6, 8)));
    const long long ncomps = integer(field(lines_[i_], 14, 5), i_, "component count");
    const std::size_t dataset_line = i_;
    ++i_;
    int stored = 0;
    for (long long c = 0; c < ncomps; ++c, ++i_) {
      if (i_ >= lines_.size() || key(lines_[i_]) != "-5")
        fail(std::min(i_, lines_.size() - 1),
             fmt::format("dataset {} declares {} components but has {} component records", name, ncomps, c),
             "one ' -5' record per component");
      const std::string_view exist = field(lines_[i_], 34, 5);
      const long long iexist = trim(exist).empty() ? 0 : integer(exist, i_, "IEXIST flag");
      if (iexist != 1) ++stored;
    }

    enum class Target { none, displacement, strain, stress } target = Target::none;
    int need = 0;
    if (name == "DISP") target = Target::displacement, need = 3;
    else if (name == "STRESS") target = Target::stress, need = 6;
    else if (name == "TOSTRAIN" || name == "STRAIN") target = Target::strain, need = 6;
    if (target != Target::none && stored != need)
      fail(dataset_line, fmt::format("dataset {} has {} stored components", name, stored),
           fmt::format("{} components", need));
    if (target == Target::none && std::find(skipped_.begin(), skipped_.end(), name) == skipped_.end()) {
      skipped_.push_back(name);
      model_.warnings.push_back(fmt::format("{}:{}: dataset {} is not used by beamsense; skipped (here and in "
                                            "later steps)",
                                            source_, dataset_line + 1, name));
    }

    // The step this block belongs to.
    FeStep* step = model_.steps.empty() ? nullptr : &model_.steps.back();
    const auto has = [&](const FeStep& s) {
      switch (target) {
        case Target::displacement: return s.has_displacement();
        case Target::strain: return s.has_strain();
        case Target::stress: return s.has_stress();
        default: return false;
      }
    };
    if (step == nullptr || step->number != numstp || has(*step)) {
      model_.steps.emplace_back();
      step = &model_.steps.back();
      step->number = static_cast<int>(numstp);
      step->analysis = analysis_of(ictype, analys);
      step->value = value;
      if (step->analysis == FeAnalysis::frequency) {
        step->mode = pending_mode_ ? *pending_mode_ : static_cast<int>(numstp);
        step->frequency_hz = value;
        step->eigenvalue = std::pow(2.0 * std::numbers::pi * value, 2);
        if (pending_gm_) step->generalized_mass = *pending_gm_;
        if (pending_gk_) step->generalized_stiffness = *pending_gk_;
        if (pending_gk_ && pending_gm_ && *pending_gm_ > 0.0 && std::isfinite(value)) {
          const double f = std::sqrt(std::max(0.0, *pending_gk_ / *pending_gm_)) / (2.0 * std::numbers::pi);
          if (std::abs(f - value) > 1e-4 * std::max(std::abs(value), 1e-30))
            fail(header,
                 fmt::format("mode {}: frequency {} Hz in the 100C header but sqrt(1PGK/1PGM)/2pi = {} Hz",
                             step->mode, value, f),
                 "a frequency matching the generalized stiffness and mass of the mode");
        }
      }
    }
    pending_mode_.reset();
    pending_gm_.reset();
    pending_gk_.reset();

    Eigen::MatrixXd values;
    if (target != Target::none)
      values = Eigen::MatrixXd::Constant(static_cast<Eigen::Index>(model_.nodes.size()), need, FeStep::nan);
    std::vector<char> seen(model_.nodes.size(), 0);
    std::vector<double> record;
    long long records = 0;
    for (;;) {
      if (i_ >= lines_.size())
        fail(lines_.size() - 1,
             fmt::format("the results block (100C at line {}, dataset {}) ends without its -3 record (truncated?)",
                         header + 1, name),
             "value records and a closing ' -3'");
      const std::string_view line = lines_[i_];
      const std::string_view k = key(line);
      if (k == "-3") break;
      if (k != "-1")
        fail(i_, fmt::format("{} in the results block of dataset {}", quoted(line), name),
             "a value record ' -1 node values...' or the end ' -3'");
      const std::size_t record_line = i_;
      const long long node = integer(field(line, 4, w), i_, "node number");
      record.clear();
      read_values(line, 4 + w, record);
      ++i_;
      while (static_cast<int>(record.size()) < stored && i_ < lines_.size() && key(lines_[i_]) == "-2") {
        read_values(lines_[i_], 4 + w, record);
        ++i_;
      }
      if (static_cast<int>(record.size()) != stored)
        fail(record_line,
             fmt::format("node {} of dataset {} has {} values", node, name, record.size()),
             fmt::format("{} values (one per stored component)", stored));
      const int index = model_.node_index(node);
      if (index < 0)
        fail(record_line, fmt::format("dataset {} gives a value for node {}, which the node block does not define",
                                      name, node),
             "results for the nodes of the 2C block");
      if (seen[static_cast<std::size_t>(index)])
        fail(record_line, fmt::format("dataset {} gives node {} twice", name, node), "one record per node");
      seen[static_cast<std::size_t>(index)] = 1;
      if (target != Target::none)
        for (int c = 0; c < need; ++c) values(index, c) = record[static_cast<std::size_t>(c)];
      ++records;
    }
    if (declared >= 0 && records != declared)
      fail(header, fmt::format("the results block of dataset {} declares {} nodes but has {}", name, declared, records),
           "as many value records as the 100C header declares");
    // A mode shape is never zero: a mode whose displacements are all zero (a blanked or
    // cut-and-padded file) would be classified as nothing and silently dropped.
    if (target == Target::displacement && step->analysis == FeAnalysis::frequency && records > 0 &&
        !(values.array().isFinite() && values.array() != 0.0).any())
      fail(header, fmt::format("mode {}: every displacement of dataset DISP is zero", step->mode),
           "a mode shape with non-zero displacements (is the file cut or blanked?)");
    ++i_;
    switch (target) {
      case Target::displacement: step->displacement = std::move(values); break;
      case Target::strain: step->strain = std::move(values); break;
      case Target::stress: step->stress = std::move(values); break;
      default: break;
    }
  }

  void read_values(std::string_view line, std::size_t first, std::vector<double>& out) const {
    for (std::size_t col = first; col <= line.size(); col += 12) {
      const std::string_view f = field(line, col, 12);
      if (trim(f).empty()) {
        if (col + 12 <= line.size())
          fail(i_, fmt::format("a blank value field at column {}", col), "a number in every 12-column field");
        continue;
      }
      out.push_back(real(f, i_, "a result value"));
    }
  }

  Lines lines_;
  const std::string& source_;
  FeModel model_;
  std::size_t i_ = 0;
  std::size_t current_line_ = 0;
  std::optional<int> pending_mode_;
  std::vector<std::string> skipped_;
  std::optional<double> pending_gm_, pending_gk_;
};

}  // namespace

FeModel parse_frd(std::string_view text, const std::string& source) { return FrdParser(text, source).parse(); }

FeModel read_frd(const std::filesystem::path& path) {
  const std::string text = read_file(path, "FE results file", limits::max_fe_file_bytes);
  return parse_frd(text, path.string());
}

}  // namespace beamsense
