#pragma once
/// @file limits.hpp
/// Layer io: the input limits of beamsense, each defined once here and listed in
/// docs/file-formats.md ("Limits"). They turn hostile or mistaken inputs (a mode count of
/// 10^6, 10^5 stations, `--strains /dev/zero`, `-c /dev/urandom`) into an InputError that
/// names the file, the line and the limit, instead of std::bad_alloc or unbounded memory.
/// Each is far above any real beam (a blade has tens of stations and modes).
#include <cstddef>

namespace beamsense::limits {

/// Modes per direction (`modes.<direction>.count`, a modes file's modes of one direction).
inline constexpr int max_modes_per_direction = 200;
/// Stations of a configuration (`stations`).
inline constexpr std::size_t max_stations = 1000;
/// Channels of a layout (stations x sensors, two per rosette), and columns of a CSV header.
inline constexpr std::size_t max_channels = 10000;
/// Bytes of one line of a CSV file (the line end excluded).
inline constexpr std::size_t max_csv_line_bytes = std::size_t{1} << 20;  // 1 MiB
/// Bytes of a file that is read whole (configuration, modes file): the parsed tree holds every
/// scalar as a node, several times the text (docs/file-formats.md "Limits" has the measure).
inline constexpr std::size_t max_whole_file_bytes = std::size_t{16} << 20;  // 16 MiB
/// Bytes of an FE results file (.frd, .f06, .pch, Nastran bulk data), read whole too: real
/// solid-mesh results are far larger than a configuration.
inline constexpr std::size_t max_fe_file_bytes = std::size_t{1} << 30;  // 1 GiB
/// Nesting depth of YAML flow and block collections ('[', '{', indentation levels).
inline constexpr int max_yaml_depth = 64;
/// Characters of an input quoted in an error message (then "...").
inline constexpr std::size_t max_quoted_chars = 60;
/// Elements of a config section's cross-section analysis (estimated before meshing:
/// MeshOptions::max_elements). The fuzz build's is smaller, so that a config at the limit is
/// analysed within its harness's timeout under the sanitizers (docs/fuzzing.md).
#ifdef FUZZING_BUILD_MODE_UNSAFE_FOR_PRODUCTION
inline constexpr int max_section_elements = 5000;
#else
inline constexpr int max_section_elements = 100000;
#endif

}  // namespace beamsense::limits
