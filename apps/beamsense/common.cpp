#include "common.hpp"

#include "beamsense/io/text.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>

#include "beamsense/core/error.hpp"

namespace beamsense::cli {
namespace {

constexpr std::string_view load_form =
    "expected comma-separated key=value pairs with keys Fy, Fz [N] and Mt [N m], e.g. "
    "--load Fy=-10000,Fz=-10000,Mt=1000";

[[noreturn]] void bad_token(std::string_view token, std::string_view problem) {
  throw InputError(fmt::format("--load: bad token '{}': {}; {}", quoted_excerpt(token), problem, load_form));
}

}  // namespace

TipLoad parse_load(std::string_view text) {
  TipLoad load;
  bool seen[3] = {false, false, false};
  while (true) {
    const std::size_t comma = text.find(',');
    const std::string_view token = trim(text.substr(0, comma));
    const std::size_t eq = token.find('=');
    if (eq == std::string_view::npos) bad_token(token, "no '='");
    const std::string_view key = trim(token.substr(0, eq));
    const std::string_view number = trim(token.substr(eq + 1));
    int index = key == "Fy" ? 0 : key == "Fz" ? 1 : key == "Mt" ? 2 : -1;
    if (index < 0) bad_token(token, fmt::format("unknown key '{}'", quoted_excerpt(key)));
    if (seen[index]) bad_token(token, fmt::format("key '{}' is given twice", key));
    seen[index] = true;
    double value = 0.0;
    if (parse_decimal(number, value) != std::errc() || !std::isfinite(value))
      bad_token(token, fmt::format("'{}' is not a finite number", quoted_excerpt(number)));
    (index == 0 ? load.Fy : index == 1 ? load.Fz : load.Mt) = value;
    if (comma == std::string_view::npos) return load;
    text.remove_prefix(comma + 1);
  }
}


void add_config_option(CLI::App& sub, std::string& config, bool required) {
  sub.add_option("--config,-c", config, "YAML configuration: beam, section, sensors, modes (docs/config.md)")
      ->required(required);
}

void add_at_option(CLI::App& sub, std::vector<double>& at) {
  add_list_option(sub, "--at", at,
                  "extra span positions xi [m] where the shape is reported, comma-separated "
                  "(e.g. 0.91,0.7); added after the stations and the config's output points");
}

void warn(std::string_view text) { fmt::print(stderr, "beamsense: warning: {}\n", text); }

void print_new_warnings(const std::vector<std::string>& warnings, std::size_t& printed) {
  for (; printed < warnings.size(); ++printed) warn(warnings[printed]);
}

}  // namespace beamsense::cli
