// The located YAML values of the io layer (yaml_value.hpp).
#include "yaml_value.hpp"

#include <yaml.h>

#include <algorithm>
#include <cstddef>
#include <map>
#include <new>
#include <string_view>
#include <vector>

#include "beamsense/io/limits.hpp"
#include "beamsense/io/text.hpp"

namespace beamsense::io_detail {
namespace {

/// libyaml's mark of an error: a reader error (invalid UTF-8, a control character) has only
/// a byte offset; scanner and parser errors have a line and column (0-based).
int line_at_offset(const std::string& text, std::size_t offset) {
  offset = std::min(offset, text.size());
  return 1 + static_cast<int>(std::count(text.begin(), text.begin() + static_cast<std::ptrdiff_t>(offset), '\n'));
}

/// "~", "null", "Null", "NULL" or nothing, unquoted: YAML's null (the core schema).
bool is_null_text(const yaml_event_t& event) {
  if (event.data.scalar.style != YAML_PLAIN_SCALAR_STYLE) return false;
  const std::string_view v(reinterpret_cast<const char*>(event.data.scalar.value), event.data.scalar.length);
  return v.empty() || v == "~" || v == "null" || v == "Null" || v == "NULL";
}

std::string anchor_of(const yaml_char_t* anchor) {
  return anchor ? std::string(reinterpret_cast<const char*>(anchor)) : std::string();
}

}  // namespace

// The tree is built from libyaml's events (yaml_parser_parse), not its document loader: the
// events give each node's line, the nesting depth as it grows (so a text nested too deep
// stops at the level over the limit) and aliases, which the tree shares instead of copying.
YamlNode parse_yaml(const std::string& text, const std::string& source) {
  // YAML text has no control characters but tab, line feed and carriage return (its
  // c-printable set). libyaml refuses them too; this names the byte and the line.
  int control_line = 1;
  for (const char c : text) {
    if (c == '\n') ++control_line;
    else if ((static_cast<unsigned char>(c) < 0x20 && c != '\t' && c != '\r') || c == '\x7f')
      throw ConfigError(fmt::format("{}:{}: a control character (byte 0x{:02x}) in the text; expected a YAML text "
                                    "file (printable characters, tabs and line ends)",
                                    source, control_line, static_cast<unsigned char>(c)),
                        source, control_line);
  }

  yaml_parser_t parser;
  if (!yaml_parser_initialize(&parser)) throw std::bad_alloc();
  struct ParserGuard {
    yaml_parser_t* p;
    ~ParserGuard() { yaml_parser_delete(p); }
  } parser_guard{&parser};
  yaml_parser_set_input_string(&parser, reinterpret_cast<const unsigned char*>(text.data()), text.size());

  auto tree = std::make_shared<YamlNode::Tree>();
  struct Open {
    int index;
    std::string anchor;
  };
  std::vector<Open> open;                      // the collections being read, outermost first
  std::map<std::string, int, std::less<>> anchors;  // of the current document, complete nodes only
  int documents = 0, root = -1;

  const auto new_node = [&](YamlNode::Kind kind, int line) {
    tree->nodes.push_back({kind, line, {}, {}});
    return static_cast<int>(tree->nodes.size() - 1);
  };
  // A complete node goes into its parent, or is the document's root.
  const auto place = [&](int index) {
    if (!open.empty()) {
      tree->nodes[static_cast<std::size_t>(open.back().index)].children.push_back(index);
      return;
    }
    if (documents == 1) {
      root = index;
      return;
    }
    // A second document ("---" then content) would be ignored: refuse it. An empty one (a
    // trailing "---") carries nothing and is accepted.
    const YamlNode::Data& node = tree->nodes[static_cast<std::size_t>(index)];
    if (node.kind == YamlNode::Kind::null) return;
    throw ConfigError(fmt::format("{}:{}: a second YAML document (after '---'); expected one document per file",
                                  source, node.line),
                      source, node.line);
  };

  for (;;) {
    yaml_event_t event;
    if (!yaml_parser_parse(&parser, &event)) {
      if (parser.error == YAML_MEMORY_ERROR) throw std::bad_alloc();
      const bool reader = parser.error == YAML_READER_ERROR;
      const int line =
          reader ? line_at_offset(text, parser.problem_offset) : static_cast<int>(parser.problem_mark.line) + 1;
      const int column = reader ? 0 : static_cast<int>(parser.problem_mark.column) + 1;
      std::string problem = parser.problem ? parser.problem : "malformed text";
      if (reader && parser.problem_value >= 0)
        problem += fmt::format(" (byte 0x{:02x})", static_cast<unsigned>(parser.problem_value) & 0xffu);
      if (parser.context)
        problem += fmt::format(" ({} that starts at line {})", parser.context, parser.context_mark.line + 1);
      throw ConfigError(fmt::format("{}:{}: YAML syntax error: {}; expected well-formed YAML", source, line, problem),
                        source, line, column);
    }
    struct EventGuard {
      yaml_event_t* e;
      ~EventGuard() { yaml_event_delete(e); }
    } event_guard{&event};
    const int line = static_cast<int>(event.start_mark.line) + 1;
    switch (event.type) {
      case YAML_STREAM_END_EVENT:
        return root < 0 ? YamlNode() : YamlNode(std::move(tree), root);
      case YAML_DOCUMENT_START_EVENT:
        ++documents;
        anchors.clear();  // an anchor belongs to its document
        break;
      case YAML_SCALAR_EVENT: {
        const bool null = is_null_text(event);
        const int index = new_node(null ? YamlNode::Kind::null : YamlNode::Kind::scalar, line);
        if (!null)
          tree->nodes.back().text.assign(reinterpret_cast<const char*>(event.data.scalar.value),
                                         event.data.scalar.length);
        if (event.data.scalar.anchor) anchors[anchor_of(event.data.scalar.anchor)] = index;
        place(index);
        break;
      }
      case YAML_ALIAS_EVENT: {
        const std::string name = anchor_of(event.data.alias.anchor);
        const auto it = anchors.find(name);
        if (it == anchors.end())
          throw ConfigError(fmt::format("{}:{}: the alias '*{}' names no anchor before it; expected '&{}' on a "
                                        "complete value earlier in the document",
                                        source, line, quoted_excerpt(name), quoted_excerpt(name)),
                            source, line);
        place(it->second);
        break;
      }
      case YAML_SEQUENCE_START_EVENT:
      case YAML_MAPPING_START_EVENT: {
        if (static_cast<int>(open.size()) + 1 > limits::max_yaml_depth)
          throw ConfigError(fmt::format("{}:{}: YAML nesting deeper than {} levels (lists and maps within each "
                                        "other); expected at most {} levels (docs/file-formats.md \"Limits\")",
                                        source, line, limits::max_yaml_depth, limits::max_yaml_depth),
                            source, line);
        const bool map = event.type == YAML_MAPPING_START_EVENT;
        const yaml_char_t* anchor = map ? event.data.mapping_start.anchor : event.data.sequence_start.anchor;
        open.push_back({new_node(map ? YamlNode::Kind::map : YamlNode::Kind::sequence, line), anchor_of(anchor)});
        break;
      }
      case YAML_SEQUENCE_END_EVENT:
      case YAML_MAPPING_END_EVENT: {
        const Open done = std::move(open.back());
        open.pop_back();
        // Registered only now: an alias inside its own anchor's collection names no anchor.
        if (!done.anchor.empty()) anchors[done.anchor] = done.index;
        place(done.index);
        break;
      }
      default:  // stream start, document end
        break;
    }
  }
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
