#pragma once
// Private helpers of the FE readers (fe.cpp, fe_frd.cpp, fe_nastran.cpp): line splitting,
// fixed-width fields and located errors.
#include <string>
#include <string_view>
#include <vector>

#include <fmt/core.h>

#include "beamsense/core/error.hpp"
#include "beamsense/fe/fe.hpp"
#include "beamsense/io/text.hpp"

namespace beamsense::fe_detail {

/// The lines of a text (without their line ends; CRLF tolerated), numbered from 1.
class Lines {
 public:
  explicit Lines(std::string_view text) {
    std::size_t start = 0;
    while (start < text.size()) {
      std::size_t end = text.find('\n', start);
      if (end == std::string_view::npos) end = text.size();
      std::string_view line = text.substr(start, end - start);
      if (!line.empty() && line.back() == '\r') line.remove_suffix(1);
      lines_.push_back(line);
      start = end + 1;
    }
  }
  std::size_t size() const { return lines_.size(); }
  bool empty() const { return lines_.empty(); }
  std::string_view operator[](std::size_t i) const { return lines_[i]; }

 private:
  std::vector<std::string_view> lines_;
};

/// Columns [first, first + width) of a line (1-based first column), shorter or empty when
/// the line ends before.
inline std::string_view field(std::string_view line, std::size_t first, std::size_t width) {
  if (first - 1 >= line.size()) return {};
  return line.substr(first - 1, width);
}

using beamsense::trim;

inline bool starts_with(std::string_view s, std::string_view prefix) { return s.substr(0, prefix.size()) == prefix; }

/// Splits on blanks.
inline std::vector<std::string_view> words(std::string_view s) {
  std::vector<std::string_view> out;
  std::size_t i = 0;
  while (i < s.size()) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\t')) ++i;
    std::size_t j = i;
    while (j < s.size() && s[j] != ' ' && s[j] != '\t') ++j;
    if (j > i) out.push_back(s.substr(i, j - i));
    i = j;
  }
  return out;
}

/// Throws InputError "<source>:<line>: <what>; expected <expected>".
[[noreturn]] inline void fail(const std::string& source, std::size_t line, const std::string& what,
                              const std::string& expected) {
  throw InputError(fmt::format("{}:{}: {}; expected {}", source, line, what, expected), source,
                   static_cast<int>(line));
}

/// Shows a piece of text in a message (quoted, shortened).
inline std::string quoted(std::string_view s) {
  std::string out(1, '\'');  // appended, not "'" + ...: GCC 12 warns (-Wrestrict) on the temporary
  out += quoted_excerpt(trim(s), 40);
  out += '\'';
  return out;
}

}  // namespace beamsense::fe_detail
