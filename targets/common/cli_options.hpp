// How the host programs (iwpgpe-host-sim, iwpgpe-cbi-controller) read their
// command lines with CLI11: every option is a callback that runs as it is
// read, in command-line order, and checks its value there; one that refuses
// writes its message and throws Refused, which ends the parse (the first bad
// option is the one reported). Unknown options are left to the program's
// own message (app.allow_extras(true), then app.remaining()).
// Header-only: its users link CLI11::CLI11 (iwpgpe_targets_common does not).
#pragma once

#include <string>

#include <CLI/CLI.hpp>

namespace iwpgpe_targets {

/// Thrown from an option's callback after it wrote its message.
struct Refused {};

/// Adds `--flag VALUE` to `app`; `take(value)` runs as it is read.
template <class Take>
void value_option(CLI::App& app, const std::string& flag, const std::string& type, Take take) {
  app.add_option_function<std::string>(flag, take)->type_name(type)->trigger_on_parse();
}
/// Adds the value-less `--flag` to `app`; `take()` runs as it is read.
template <class Take>
void flag_option(CLI::App& app, const std::string& flag, Take take) {
  app.add_flag_callback(flag, take)->trigger_on_parse();
}

/// Runs CLI11 over argv. False when a callback refused (its message already
/// written) or CLI11 did (a missing value, …: its message in `error`).
inline bool parse_options(CLI::App& app, int argc, char** argv, std::string& error) {
  try {
    app.parse(argc, argv);
  } catch (const Refused&) {
    return false;
  } catch (const CLI::ParseError& e) {
    error = e.what();
    return false;
  }
  return true;
}

}  // namespace iwpgpe_targets
