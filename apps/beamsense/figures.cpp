#include "figures.hpp"

#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <system_error>

#include <fmt/core.h>

#include "beamsense/core/error.hpp"
#include "beamsense/io/process.hpp"  // the one shell quoting of the project

namespace beamsense::cli {

namespace fs = std::filesystem;

namespace {

std::string env_or(const char* name, const std::string& fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::string(v) : fallback;
}

}  // namespace

fs::path find_script(const std::string& name, const char* env_var) {
  std::vector<fs::path> candidates;
  if (const char* env = env_var ? std::getenv(env_var) : nullptr; env && *env) candidates.emplace_back(env);
  std::error_code ec;
  const fs::path exe = fs::read_symlink("/proc/self/exe", ec);
  if (!ec) candidates.push_back(exe.parent_path().parent_path() / "share" / "beamsense" / name);
#ifdef BEAMSENSE_SOURCE_DIR
  candidates.push_back(fs::path(BEAMSENSE_SOURCE_DIR) / "scripts" / name);
#endif
  for (const fs::path& p : candidates)
    if (fs::is_regular_file(p, ec)) return p;
  return {};
}

fs::path find_plot_script() { return find_script("plot_study.py", "BEAMSENSE_PLOT_SCRIPT"); }

FigureResult run_plot_script(const std::string& name, const char* env_var, const std::vector<std::string>& args) {
  FigureResult result;
  const std::string python = env_or("BEAMSENSE_PYTHON", "/usr/bin/python3");
  std::error_code ec;
  if (!fs::exists(python, ec)) {
    result.skipped = fmt::format("{} not found (install Debian python3, python3-matplotlib and python3-numpy, or "
                                 "set BEAMSENSE_PYTHON)", python);
    return result;
  }
  const fs::path script = find_script(name, env_var);
  if (script.empty()) {
    result.skipped = fmt::format("{} not found (looked in {}<prefix>/share/beamsense and the source tree)", name,
                                 env_var ? fmt::format("${}, ", env_var) : std::string());
    return result;
  }
  std::string command = beamsense::detail::shell_quote(python) + " " + beamsense::detail::shell_quote(script.string());
  for (const std::string& arg : args) {
    command += ' ';
    command += beamsense::detail::shell_quote(arg);
  }
  std::FILE* pipe = ::popen(command.c_str(), "r");
  if (!pipe) {
    result.skipped = fmt::format("could not start {}", python);
    return result;
  }
  std::string out;
  char buffer[4096];
  while (std::size_t n = std::fread(buffer, 1, sizeof buffer, pipe)) out.append(buffer, n);
  const int status = ::pclose(pipe);
  std::size_t start = 0;
  while (start < out.size()) {
    std::size_t end = out.find('\n', start);
    if (end == std::string::npos) end = out.size();
    const std::string line = out.substr(start, end - start);
    if (line.rfind("png ", 0) == 0) result.files.emplace_back(line.substr(4));
    if (line.rfind("skip ", 0) == 0) result.skipped = line.substr(5);
    start = end + 1;
  }
  if (!WIFEXITED(status) || WEXITSTATUS(status) != 0) {
    result.skipped = fmt::format("{} exited with status {} (see its messages above)", script.string(),
                                 WIFEXITED(status) ? WEXITSTATUS(status) : -1);
    return result;
  }
  result.drawn = result.skipped.empty();
  return result;
}

FigureResult draw_figures(const fs::path& out_dir, const std::vector<std::pair<std::string, fs::path>>& inputs) {
  std::vector<std::string> args{out_dir.string()};
  for (const auto& [kind, csv] : inputs) args.push_back(kind + "=" + csv.string());
  return run_plot_script("plot_study.py", "BEAMSENSE_PLOT_SCRIPT", args);
}

void report_figures(const FigureResult& figures) {
  if (!figures.drawn) {
    fmt::print("figures skipped: {}; the CSV files and tables are complete\n", figures.skipped);
    return;
  }
  for (const fs::path& f : figures.files) fmt::print("figure: {}\n", f.string());
}

void make_output_dir(const fs::path& dir) {
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec || !fs::is_directory(dir))
    throw InputError(fmt::format("--out {}: cannot create the output directory ({})", dir.string(),
                                 ec ? ec.message() : "a file of that name exists"));
}

}  // namespace beamsense::cli
