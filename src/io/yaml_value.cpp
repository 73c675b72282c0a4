// The located YAML values of the io layer (yaml_value.hpp).
#include "yaml_value.hpp"

#include <cstddef>
#include <vector>

#include "beamsense/io/limits.hpp"
#include "beamsense/io/text.hpp"

namespace beamsense::io_detail {
namespace {

/// The first line where the text nests collections deeper than limits::max_yaml_depth, or 0.
/// A cheap, conservative scan before yaml-cpp (whose parser recurses once per level): flow
/// brackets '[' '{' outside quotes and comments, plus block collections by indentation and
/// by inline "- " entries. It may over-count odd but valid YAML (a '[' in a plain scalar),
/// never under-count the nesting of a real collection.
int too_deep_at(const std::string& text, int& depth_found, bool& stray_comma) {
  constexpr int limit = limits::max_yaml_depth;
  int flow = 0, line = 1;
  std::vector<std::size_t> block;  // indentation columns of the open block collections
  std::size_t i = 0;
  const std::size_t n = text.size();
  int scalar_indent = -1;  // inside a block scalar (| or >): lines indented more than this
  while (i < n) {
    // ---- start of a line
    std::size_t col = 0;
    while (i + col < n && text[i + col] == ' ') ++col;
    std::size_t p = i + col;
    const bool blank = p >= n || text[p] == '\n' || text[p] == '\r' || text[p] == '#';
    if (scalar_indent >= 0 && (blank || static_cast<int>(col) > scalar_indent)) {
      while (p < n && text[p] != '\n') ++p;  // block scalar content: not structure
    } else {
      scalar_indent = -1;
      if (!blank && flow == 0) {
        while (!block.empty() && block.back() >= col) block.pop_back();
        block.push_back(col);
        // Inline block sequences: "- - - x" opens one level per "- ".
        while (p + 1 < n && (text[p] == '-' || text[p] == '?') && (text[p + 1] == ' ' || text[p + 1] == '\t')) {
          p += 2;
          while (p < n && text[p] == ' ') ++p;
          block.push_back(p - i);
          if (static_cast<int>(block.size()) > limit) return depth_found = static_cast<int>(block.size()), line;
        }
        if (static_cast<int>(block.size()) + flow > limit) return depth_found = static_cast<int>(block.size()), line;
      }
      // ---- the rest of the line: flow brackets, quotes, comments
      char quote = 0;
      char previous = ' ';
      // A ',' outside [ ] and { } where a token starts (the line's content, after a space, a
      // closed flow collection or a quoted scalar) or inside a tag, anchor or alias: not YAML
      // (a plain scalar cannot start with ','), and yaml-cpp 0.7 loops on some of them,
      // allocating without end (the configs "," and "!,c" ran for minutes; found by
      // fuzz/fuzz_config.cpp and fuzz/fuzz_modes_file.cpp). Inside a plain scalar ("a: b,c")
      // a ',' is text.
      bool token_start = true, in_property = false;
      while (p < n && text[p] != '\n') {
        const char c = text[p];
        if (quote == 0 && flow == 0) {
          if (c == ',' && (token_start || in_property)) return stray_comma = true, line;
          if (c == ' ' || c == '\t') {
            token_start = true;
            in_property = false;
          } else if (token_start) {
            token_start = false;
            in_property = c == '!' || c == '&' || c == '*';
          }
        }
        if (quote != 0) {
          if (c == '\\' && quote == '"' && p + 1 < n && text[p + 1] != '\n') ++p;
          else if (c == quote) quote = 0, token_start = true;
        } else if (c == '#' && (previous == ' ' || previous == '\t')) {
          while (p < n && text[p] != '\n') ++p;
          break;
        } else if ((c == '"' || c == '\'') &&
                   (previous == ' ' || previous == '\t' || previous == '[' || previous == '{' || previous == ',' ||
                    previous == ':')) {
          quote = c;
        } else if (c == '[' || c == '{') {
          if (++flow + static_cast<int>(block.size()) > limit)
            return depth_found = flow + static_cast<int>(block.size()), line;
        } else if ((c == ']' || c == '}') && flow > 0) {
          if (--flow == 0) token_start = true;
        } else if ((c == '|' || c == '>') && flow == 0 && (previous == ' ' || previous == '\t')) {
          // A block scalar indicator ends the line's structure (modifiers such as |- |2 aside).
          std::size_t q = p + 1;
          while (q < n && text[q] != '\n' && text[q] != '#' && text[q] != ' ' && text[q] != '\t') ++q;
          while (q < n && (text[q] == ' ' || text[q] == '\t')) ++q;
          if (q >= n || text[q] == '\n' || text[q] == '#' || text[q] == '\r') scalar_indent = static_cast<int>(col);
        }
        previous = c;
        ++p;
      }
    }
    i = p < n ? p + 1 : n;
    ++line;
  }
  return 0;
}

}  // namespace

YAML::Node parse_yaml(const std::string& text, const std::string& source) {
  int depth = 0;
  // YAML text has no control characters but tab, line feed and carriage return (its
  // c-printable set); yaml-cpp 0.7 loops on some (" \0,\0", fuzz/fuzz_modes_file.cpp).
  int control_line = 1;
  for (const char c : text) {
    if (c == '\n') ++control_line;
    else if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') || c == '\x7f')
      throw ConfigError(fmt::format("{}:{}: a control character (byte 0x{:02x}) in the text; expected a YAML text "
                                    "file (printable characters, tabs and line ends)",
                                    source, control_line, static_cast<unsigned char>(c)),
                        source, control_line);
  }
  bool stray_comma = false;
  const int line = too_deep_at(text, depth, stray_comma);
  if (line > 0 && stray_comma)
    throw ConfigError(fmt::format("{}:{}: YAML syntax error: a ',' outside [ ] or {{ }} where a value or key should "
                                  "start; expected well-formed YAML",
                                  source, line),
                      source, line);
  if (line > 0)
    throw ConfigError(fmt::format("{}:{}: YAML nesting deeper than {} levels (lists and maps within each other); "
                                  "expected at most {} levels (docs/file-formats.md \"Limits\")",
                                  source, line, limits::max_yaml_depth, limits::max_yaml_depth),
                      source, line);
  std::vector<YAML::Node> documents;
  try {
    documents = YAML::LoadAll(text);
  } catch (const YAML::ParserException& e) {
    const int line = e.mark.line + 1;
    throw ConfigError(fmt::format("{}:{}: YAML syntax error: {}; expected well-formed YAML", source, line, e.msg),
                      source, line, e.mark.column + 1);
  }
  // A second document ("---" then content) would be ignored: refuse it. An empty one
  // (a trailing "---") carries nothing and is accepted.
  for (std::size_t d = 1; d < documents.size(); ++d) {
    if (!documents[d].IsDefined() || documents[d].IsNull()) continue;
    const int line = line_of(documents[d], 0);
    const std::string where = line > 0 ? fmt::format("{}:{}", source, line) : source;
    throw ConfigError(fmt::format("{}: a second YAML document (after '---'); expected one document per file", where),
                      source, line);
  }
  return documents.empty() ? YAML::Node() : documents.front();
}

std::string read_text(const fs::path& path, std::string_view what) {
  try {
    return read_file(path, what);
  } catch (const ConfigError&) {
    throw;
  } catch (const InputError& e) {
    throw ConfigError(e.what(), path.string());
  }
}

}  // namespace beamsense::io_detail
