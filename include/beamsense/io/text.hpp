#pragma once
/// @file text.hpp
/// Layer io: the text helpers every reader shares (one whole-file reader, one trim).
#include <cstddef>
#include <filesystem>
#include <optional>
#include <system_error>

#include "beamsense/io/limits.hpp"
#include <string>
#include <string_view>

namespace beamsense {

/// `s` without leading and trailing spaces and tabs.
constexpr std::string_view trim(std::string_view s) {
  while (!s.empty() && (s.front() == ' ' || s.front() == '\t')) s.remove_prefix(1);
  while (!s.empty() && (s.back() == ' ' || s.back() == '\t')) s.remove_suffix(1);
  return s;
}

/// Reads `text` (already trimmed) whole as a decimal number, the one number syntax of every
/// beamsense reader (docs/file-formats.md): what std::from_chars reads as a double (general
/// format: `0.001`, `1e-3`, `-2.5E-06`, `.5`, `7.`) with at most one sign, `+` included (so
/// `+-1`, `--1`, `1e`, `1..2`, `1 2` and hex are refused); the non-finite words `nan`, `inf`,
/// `infinity` (any case, optionally signed; not `nan(...)`).
/// @returns std::errc() on success, std::errc::result_out_of_range for a decimal number beyond
/// the range of a double (e.g. 1e999; `out` is then unspecified), std::errc::invalid_argument
/// for anything else (`out` unspecified).
std::errc parse_decimal(std::string_view text, double& out) noexcept;

/// The same for an integer (decimal digits with at most one sign, `+` included).
std::errc parse_integer_text(std::string_view text, long long& out) noexcept;

/// `text` as it may be quoted in a message: when longer than `max_chars` bytes, its first
/// `max_chars - 3` bytes (never ending inside a UTF-8 sequence) and "..."; control bytes are
/// shown as `\xNN` (a 50 MB scalar or binary garbage is never echoed whole; docs/file-formats.md,
/// "Limits").
std::string quoted_excerpt(std::string_view text, std::size_t max_chars = limits::max_quoted_chars);

/// The whole file as bytes; `what` says what it should be ("YAML configuration file").
/// At most `max_bytes` are read, from a regular file or not (`-c /dev/urandom` is bounded):
/// a longer file is refused without reading the rest.
/// @throws InputError "<path>: cannot open (<reason>); expected a readable <what>", a read
/// error, or "<path>: the file is larger than <max_bytes> bytes (the limit ...)"
std::string read_file(const std::filesystem::path& path, std::string_view what,
                      std::size_t max_bytes = limits::max_whole_file_bytes);

/// The whole file, or nullopt when it cannot be read (e.g. a log a failed program never wrote).
std::optional<std::string> try_read_file(const std::filesystem::path& path) noexcept;

}  // namespace beamsense
