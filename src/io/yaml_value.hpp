#pragma once
// Private to the io layer: the parsed YAML tree (YamlNode, built from libyaml's events by
// parse_yaml), a YAML node located in its file (file, key path, line), whose accessors fail
// with a ConfigError "<file>:<line>: <key.path>: <what>; expected <what>", and the words of
// those messages. Shared by the config and the modes-file readers.
#include <algorithm>
#include <array>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <limits>
#include <map>
#include <memory>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include <fmt/format.h>

#include "beamsense/core/enum_names.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/io/text.hpp"

namespace beamsense::io_detail {

namespace fs = std::filesystem;
using Names = std::span<const std::string_view>;

// ---- words ----------------------------------------------------------------------------

inline std::size_t edit_distance(std::string_view a, std::string_view b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diagonal = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diagonal + (a[i - 1] == b[j - 1] ? 0 : 1)});
      diagonal = up;
    }
  }
  return row[b.size()];
}

/// " (did you mean 'x'?)" for the closest name within 2 edits, or "".
inline std::string suggestion(std::string_view word, Names names) {
  std::string_view best;
  std::size_t best_distance = 3;
  for (const std::string_view name : names) {
    // Lengths 3 or more apart are 3 or more edits apart: no quadratic work on a huge word.
    if (word.size() > name.size() + 2 || name.size() > word.size() + 2) continue;
    const std::size_t d = edit_distance(word, name);
    if (d < best_distance && d < name.size()) {
      best = name;
      best_distance = d;
    }
  }
  return best.empty() ? std::string() : fmt::format(" (did you mean '{}'?)", best);
}

/// "a, b or c"
inline std::string one_of(Names names) {
  std::string out;
  for (std::size_t i = 0; i < names.size(); ++i) {
    if (i > 0) out += i + 1 == names.size() ? " or " : ", ";
    out += names[i];
  }
  return out;
}

// ---- located YAML values ----------------------------------------------------------

/// One node of a parsed YAML document: a null, a scalar (its text, tags ignored), a list or a
/// map (its keys and values in file order, a key given twice kept twice). A handle: copies
/// share the tree. A default-constructed node is undefined (a key that is not there). An
/// alias is the node of its anchor (shared, not copied).
class YamlNode {
 public:
  YamlNode() = default;
  bool defined() const { return tree_ != nullptr; }
  bool is_null() const { return defined() && data().kind == Kind::null; }
  bool is_scalar() const { return defined() && data().kind == Kind::scalar; }
  bool is_sequence() const { return defined() && data().kind == Kind::sequence; }
  bool is_map() const { return defined() && data().kind == Kind::map; }
  /// The text of a scalar ("" for anything else).
  const std::string& scalar() const {
    static const std::string empty;
    return is_scalar() ? data().text : empty;
  }
  /// 1-based line where the node starts (0 when undefined).
  int line() const { return defined() ? data().line : 0; }
  /// Entries of a list, or key/value pairs of a map (0 for anything else).
  std::size_t size() const {
    if (is_sequence()) return data().children.size();
    if (is_map()) return data().children.size() / 2;
    return 0;
  }
  YamlNode item(std::size_t i) const { return child(i); }            ///< entry i of a list
  YamlNode key(std::size_t i) const { return child(2 * i); }         ///< key of map entry i
  YamlNode value(std::size_t i) const { return child(2 * i + 1); }   ///< value of map entry i

 private:
  enum class Kind : unsigned char { null, scalar, sequence, map };
  struct Data {
    Kind kind = Kind::null;
    int line = 0;
    std::string text;            // a scalar's
    std::vector<int> children;   // a list's entries; a map's key, value, key, value, ...
  };
  struct Tree {
    std::vector<Data> nodes;
  };
  YamlNode(std::shared_ptr<const Tree> tree, int index) : tree_(std::move(tree)), index_(index) {}
  const Data& data() const { return tree_->nodes[static_cast<std::size_t>(index_)]; }
  YamlNode child(std::size_t i) const {
    if (!defined() || i >= data().children.size()) return {};
    return {tree_, data().children[i]};
  }
  friend YamlNode parse_yaml(const std::string& text, const std::string& source);

  std::shared_ptr<const Tree> tree_;
  int index_ = -1;
};

/// 1-based line of a node, or `fallback` when it has none.
inline int line_of(const YamlNode& node, int fallback) { return node.defined() ? node.line() : fallback; }

/// A YAML node with the file it is in, its key path and its line: the line of its key for a
/// map entry (a missing key has its parent's line), its own line for a list entry. Every
/// accessor fails with a ConfigError in the house format.
class Value {
 public:
  Value(const std::string& source, YamlNode node, std::string path, int line)
      : source_(&source), node_(std::move(node)), path_(std::move(path)), line_(line) {}

  const std::string& path() const { return path_; }
  const std::string& source() const { return *source_; }
  int line() const { return line_; }
  bool present() const { return node_.defined() && !node_.is_null(); }

  [[noreturn]] void fail(std::string_view what, std::string_view expected) const {
    fail_with(fmt::format("{}; expected {}", what, expected));
  }

  /// Runs `f`; an InputError from the library becomes a ConfigError at this value (the
  /// library's message says what it expected; `expected` is added when it does not).
  template <class F>
  auto located(std::string_view expected, F&& f) const {
    try {
      return f();
    } catch (const ConfigError&) {
      throw;
    } catch (const InputError& e) {
      const std::string_view what = e.what();
      if (what.find("expected") == std::string_view::npos) fail(what, expected);
      fail_with(what);
    }
  }

  // -- maps
  void expect_map(std::string_view expected) const {
    if (!present()) fail("missing", expected);
    if (!node_.is_map()) fail(fmt::format("{} is not a map", describe()), expected);
  }
  /// Calls f(name, key) for each key of a map, failing on a key given twice.
  template <class F>
  void for_each_key(std::string_view expected, F&& f) const {
    expect_map(expected);
    std::map<std::string, int> seen;
    for (std::size_t i = 0; i < node_.size(); ++i) {
      const YamlNode key_node = node_.key(i);
      const std::string& name = key_node.scalar();
      const Value key(*source_, key_node, child_path(name), line_of(key_node, line_));
      if (const auto [at, fresh] = seen.emplace(name, key.line()); !fresh)
        key.fail(fmt::format("duplicate key '{}' (first at line {})", quoted_excerpt(name), at->second), "each key once");
      f(name, key);
    }
  }
  /// A map whose keys are all in `allowed`, each once. `why_not` may explain a key that is
  /// known but not valid here; it returns "" for a plain unknown key.
  template <class WhyNot>
  void check_keys(Names allowed, std::string_view expected, WhyNot why_not) const {
    for_each_key(expected, [&](const std::string& name, const Value& key) {
      if (std::find(allowed.begin(), allowed.end(), name) != allowed.end()) return;
      if (const std::string reason = why_not(name); !reason.empty()) key.fail(reason, expected);
      key.fail(fmt::format("unknown key '{}'{}", quoted_excerpt(name), suggestion(name, allowed)),
               fmt::format("one of {}", one_of(allowed)));
    });
  }
  void check_keys(Names allowed, std::string_view expected) const {
    check_keys(allowed, expected, [](const std::string&) { return std::string(); });
  }
  /// A map with any keys, each once (the keys are data, e.g. FE mode numbers).
  void check_keys_any(std::string_view expected) const {
    for_each_key(expected, [](const std::string&, const Value&) {});
  }
  /// The entries of a map: (key, value), each located at its key's line.
  std::vector<std::pair<Value, Value>> entries(std::string_view expected) const {
    expect_map(expected);
    std::vector<std::pair<Value, Value>> out;
    for (std::size_t i = 0; i < node_.size(); ++i) {
      const YamlNode key = node_.key(i);
      const std::string& name = key.scalar();
      const int line = line_of(key, line_);
      out.emplace_back(Value(*source_, key, child_path(name), line), Value(*source_, node_.value(i), child_path(name), line));
    }
    return out;
  }
  bool has(std::string_view key) const { return get(key).present(); }
  Value get(std::string_view key) const {
    for (std::size_t i = 0; i < node_.size() && node_.is_map(); ++i)
      if (const YamlNode k = node_.key(i); k.is_scalar() && k.scalar() == key)
        return Value(*source_, node_.value(i), child_path(key), line_of(k, line_));
    return Value(*source_, YamlNode(), child_path(key), line_);
  }
  Value require(std::string_view key, std::string_view expected) const {
    Value v = get(key);
    if (!v.present()) v.fail("missing", expected);
    return v;
  }

  // -- sequences
  std::size_t expect_sequence(std::string_view expected, std::size_t min_size = 0) const {
    if (!present()) fail("missing", expected);
    if (!node_.is_sequence()) fail(fmt::format("{} is not a list", describe()), expected);
    if (node_.size() < min_size)
      fail(fmt::format("the list has {} entr{}", node_.size(), node_.size() == 1 ? "y" : "ies"), expected);
    return node_.size();
  }
  Value at(std::size_t i) const {
    const YamlNode item = node_.item(i);
    return Value(*source_, item, fmt::format("{}[{}]", path_, i), line_of(item, line_));
  }
  bool is_sequence() const { return node_.is_sequence(); }
  bool is_map() const { return node_.is_map(); }
  bool is_scalar() const { return node_.is_scalar(); }

  // -- scalars
  std::string text(std::string_view expected) const {
    if (!present()) fail("missing", expected);
    if (!node_.is_scalar()) fail(fmt::format("{} is not a single value", describe()), expected);
    return node_.scalar();
  }
  double number(std::string_view expected) const {
    const std::string s = text(expected);
    double value = 0.0;
    if (parse_decimal(s, value) != std::errc())  // one sign at most: "+-1" is refused
      fail(fmt::format("'{}' is not a number", quoted_excerpt(s)), expected);
    if (!std::isfinite(value)) fail(fmt::format("'{}' is not a finite number", quoted_excerpt(s)), expected);
    return value;
  }
  /// The number at `key`, required and > 0.
  double positive(std::string_view key, std::string_view expected) const {
    return require(key, expected).number_where([](double x) { return x > 0.0; }, expected);
  }
  double number_where(bool (*ok)(double), std::string_view expected) const {
    const double x = number(expected);
    if (!ok(x)) fail(fmt::format("{} is out of range", quoted_excerpt(text(expected))), expected);
    return x;
  }
  int integer(std::string_view expected) const {
    const std::string s = text(expected);
    long long wide = 0;
    const std::errc ec = parse_integer_text(s, wide);
    if (ec == std::errc() && (wide > std::numeric_limits<int>::max() || wide < std::numeric_limits<int>::min()))
      fail(fmt::format("{} is beyond the range of an integer", quoted_excerpt(s)), expected);
    const int value = static_cast<int>(wide);
    if (ec != std::errc())
      fail(fmt::format("'{}' is not an integer", quoted_excerpt(s)), expected);
    return value;
  }
  bool boolean(std::string_view expected) const {
    const std::string s = text(expected);
    if (s == "true") return true;
    if (s == "false") return false;
    fail(fmt::format("'{}' is not true or false", quoted_excerpt(s)), expected);
  }
  /// Index of the value in `names` (callers list enum names in enum order, so the index
  /// casts to the enum); fails with "unknown <what> '...'".
  std::size_t choice(Names names, std::string_view what) const {
    const std::string expected = one_of(names);
    const std::string s = text(expected);
    const auto it = std::find(names.begin(), names.end(), s);
    if (it == names.end()) fail(fmt::format("unknown {} '{}'{}", what, quoted_excerpt(s), suggestion(s, names)), expected);
    return static_cast<std::size_t>(it - names.begin());
  }
  /// The enum value named by the text, from the enum's name table (core/enum_names.hpp:
  /// '-' and '_' alike); fails with "unknown <what> '...'" and the closest name.
  template <class Enum, std::size_t N>
  Enum choice(const EnumNameTable<Enum, N>& table, std::string_view what) const {
    const std::array<std::string_view, N> names = enum_names(table);
    const std::string expected = one_of(names);
    const std::string s = text(expected);
    if (const auto value = enum_from_name(table, s)) return *value;
    fail(fmt::format("unknown {} '{}'{}", what, quoted_excerpt(s), suggestion(s, names)), expected);
  }
  /// A list of numbers.
  std::vector<double> numbers(std::string_view expected, std::size_t min_size = 0) const {
    const std::size_t n = expect_sequence(expected, min_size);
    std::vector<double> out(n);
    for (std::size_t i = 0; i < n; ++i) out[i] = at(i).number(expected);
    return out;
  }
  /// A list of numbers, each greater than the one before it.
  std::vector<double> increasing_numbers(std::string_view expected, std::size_t min_size) const {
    std::vector<double> out = numbers(expected, min_size);
    for (std::size_t i = 1; i < out.size(); ++i)
      if (!(out[i] > out[i - 1]))
        at(i).fail(fmt::format("{} is not greater than the previous value {}", out[i], out[i - 1]), expected);
    return out;
  }

 private:
  [[noreturn]] void fail_with(std::string_view message) const {
    const std::string where = line_ > 0 ? fmt::format("{}:{}", *source_, line_) : *source_;
    const std::string path = path_.empty() ? std::string("(top level)") : path_;
    throw ConfigError(fmt::format("{}: {}: {}", where, path, message), *source_, line_);
  }
  std::string child_path(std::string_view key) const {
    return path_.empty() ? std::string(key) : fmt::format("{}.{}", path_, key);
  }
  std::string describe() const {
    if (node_.is_scalar()) return fmt::format("'{}'", quoted_excerpt(node_.scalar()));
    if (node_.is_sequence()) return "a list";
    if (node_.is_map()) return "a map";
    return "nothing";
  }

  const std::string* source_;
  YamlNode node_;
  std::string path_;
  int line_;
};

/// The first (only) document of a YAML text, read with libyaml (the YAML reference parser;
/// yaml-cpp 0.7, used before, looped without end on some malformed texts). An empty text is
/// an undefined node.
/// @throws ConfigError naming `source` and the line: a syntax error, a control character,
///   text that is not UTF-8, nesting deeper than limits::max_yaml_depth, an alias to no
///   anchor, a second document with content.
YamlNode parse_yaml(const std::string& text, const std::string& source);

/// The file's text; a ConfigError (a config or modes file) when it cannot be read.
std::string read_text(const fs::path& path, std::string_view what);

inline bool unit_interval(double x) { return x >= 0.0 && x <= 1.0; }
inline bool nonnegative(double x) { return x >= 0.0; }


}  // namespace beamsense::io_detail
