#pragma once
/// @file figures.hpp
/// Figures of `beamsense study` and `beamsense report` (scripts/plot_study.py) and of
/// `beamsense section` (scripts/plot_section.py), run with Debian's python3 + matplotlib on the
/// CSV files the command wrote. A missing python or matplotlib never fails the command: the CSV
/// and tables stay, and the reason is returned.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

#include "beamsense/study/validation.hpp"

namespace beamsense::cli {

struct FigureResult {
  bool drawn = false;
  std::string skipped;                       ///< why the figures were not drawn (empty when drawn)
  std::vector<std::filesystem::path> files;  ///< PNGs written (as reported by the script)
};

/// Where the plotting script `name` (a file of scripts/) is: $`env_var` (when set and not
/// empty), <exe>/../share/beamsense (installed), then the source tree the tool was built from.
/// Empty when none exists.
std::filesystem::path find_script(const std::string& name, const char* env_var);

/// Where plot_study.py is: find_script("plot_study.py", "BEAMSENSE_PLOT_SCRIPT").
std::filesystem::path find_plot_script();

/// Runs `python SCRIPT ARGS...` ($BEAMSENSE_PYTHON or /usr/bin/python3), SCRIPT found by
/// find_script(name, env_var), and reads its protocol on stdout: "png <path>" per figure
/// written, "skip <reason>" when it could not draw (matplotlib missing).
FigureResult run_plot_script(const std::string& name, const char* env_var, const std::vector<std::string>& args);

/// Runs `python plot_study.py OUT_DIR kind=csv ...` (run_plot_script).
FigureResult draw_figures(const std::filesystem::path& out_dir,
                          const std::vector<std::pair<std::string, std::filesystem::path>>& inputs);

/// Prints "figures: ..." or "figures skipped: <why>" for the user.
void report_figures(const FigureResult& figures);

/// Creates `dir` (and parents). @throws InputError if that fails or it is a file
void make_output_dir(const std::filesystem::path& dir);

}  // namespace beamsense::cli
