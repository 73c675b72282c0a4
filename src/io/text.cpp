// The shared text helpers (text.hpp).
#include "beamsense/io/text.hpp"

#include <cerrno>
#include <charconv>
#include <cmath>
#include <cstring>
#include <fstream>

#include <fmt/format.h>

#include "beamsense/core/error.hpp"

namespace beamsense {

std::errc parse_decimal(std::string_view text, double& out) noexcept {
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);  // from_chars takes no '+'
  if (digits.empty()) return std::errc::invalid_argument;
  // One sign only: "+-1" would otherwise read as -1.
  if (digits.size() < text.size() && (digits.front() == '-' || digits.front() == '+')) return std::errc::invalid_argument;
  const char* last = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), last, out);
  if (ptr != last) return std::errc::invalid_argument;  // trailing text: "1e", "1..2", "1 2", "0x1"
  if (ec != std::errc()) return ec;
  if (std::isnan(out) && digits.back() == ')') return std::errc::invalid_argument;  // nan(payload)
  return std::errc();
}

std::errc parse_integer_text(std::string_view text, long long& out) noexcept {
  std::string_view digits = text;
  if (!digits.empty() && digits.front() == '+') digits.remove_prefix(1);
  if (digits.empty()) return std::errc::invalid_argument;
  if (digits.size() < text.size() && (digits.front() == '-' || digits.front() == '+')) return std::errc::invalid_argument;
  const char* last = digits.data() + digits.size();
  const auto [ptr, ec] = std::from_chars(digits.data(), last, out);
  if (ptr != last) return std::errc::invalid_argument;
  return ec;
}

std::string quoted_excerpt(std::string_view text, std::size_t max_chars) {
  const bool cut = text.size() > max_chars;
  if (cut) {
    text = text.substr(0, max_chars > 3 ? max_chars - 3 : 0);  // room for the "..."
    // Do not end inside a UTF-8 sequence: drop continuation bytes and their lead byte.
    std::size_t n = text.size();
    while (n > 0 && (static_cast<unsigned char>(text[n - 1]) & 0xC0) == 0x80) --n;
    if (n > 0 && static_cast<unsigned char>(text[n - 1]) >= 0xC0) --n;
    if (n + 4 >= text.size()) text = text.substr(0, n);  // only a cut sequence (<= 4 bytes) is dropped
  }
  std::string out;
  out.reserve(text.size() + 3);
  static constexpr char hex[] = "0123456789abcdef";
  for (const char c : text) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {  // control bytes (binary garbage, NUL) are shown, not echoed
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  if (cut) out += "...";
  return out;
}

std::string read_file(const std::filesystem::path& path, std::string_view what, std::size_t max_bytes) {
  std::ifstream in(path, std::ios::binary);
  if (!in) {
    const int err = errno;
    throw InputError(
        fmt::format("{}: cannot open ({}); expected a readable {}", path.string(), std::strerror(err), what),
        path.string());
  }
  // Not `ostringstream << rdbuf()`: that inserter catches any exception (a bad_alloc while
  // the text grows) and stops, returning a truncated text that may still parse (found by the
  // C API's out-of-memory test). read() fails loudly.
  const auto too_large = [&] {
    return InputError(fmt::format("{}: the file is larger than {} bytes (the limit for a {} read whole, "
                                  "docs/file-formats.md \"Limits\"); expected a smaller {}",
                                  path.string(), max_bytes, what, what),
                      path.string());
  };
  std::string text;
  char buffer[1 << 16];
  std::error_code ec;
  // A regular file over the limit is refused before a byte is read (it was read up to the
  // limit first: 12.6 s and 1 GiB for a 1 GiB + 1 byte FE file).
  if (const auto size = std::filesystem::file_size(path, ec); !ec) {
    if (size > max_bytes) throw too_large();
    text.reserve(static_cast<std::size_t>(size));
  }
  while (in.read(buffer, sizeof buffer), in.gcount() > 0) {
    const auto got = static_cast<std::size_t>(in.gcount());
    if (got > max_bytes - text.size()) throw too_large();  // checked before growing: a device never ends
    text.append(buffer, got);
  }
  if (in.bad())
    throw InputError(fmt::format("{}: read error; expected a readable {}", path.string(), what), path.string());
  return text;
}

std::optional<std::string> try_read_file(const std::filesystem::path& path) noexcept {
  try {
    std::ifstream in(path, std::ios::binary);
    if (!in) return std::nullopt;
    std::string text;
    char buffer[1 << 16];
    while (in.read(buffer, sizeof buffer), in.gcount() > 0) text.append(buffer, static_cast<std::size_t>(in.gcount()));
    if (in.bad()) return std::nullopt;
    return text;
  } catch (...) {
    return std::nullopt;
  }
}

}  // namespace beamsense
