// The daemons' command lines, parsed alike: `--version`, a `--config` file whose unknown keys are
// refused (a misspelt `hiden = "64"` would otherwise train the default network), and exit 2 for
// any flag or config that does not parse, as docs/SERVICE.md says. CLI11's own exit codes differ
// per error (109 for an unknown flag, 106 for a missing required one, 103 for a missing file).
//
// Header-only, for the executables that link CLI11; MIMIC_VERSION comes from CMake
// (mimic_executable_version in the top-level CMakeLists.txt).
#pragma once

#include <CLI/CLI.hpp>
#include <cstdio>
#include <optional>
#include <string>

#ifndef MIMIC_VERSION
#error "MIMIC_VERSION is not defined: call mimic_executable_version(<target>) in CMake"
#endif

namespace mimic {

inline constexpr int kBadFlagsExit = 2;

// "mimic 0.1.0": what every binary's --version prints.
inline std::string VersionLine() {
  return std::string("mimic ") + MIMIC_VERSION;
}

// Parses argv into `app` (which must not have a version flag or config extras set). nullopt: the
// flags parsed, go on. Otherwise the exit code, the message printed: 0 after --help or --version
// (stdout), kBadFlagsExit after an error (stderr, CLI11's message naming the flag or key).
inline std::optional<int> ParseCommandLine(CLI::App& app, int argc, char** argv) {
  app.set_version_flag("--version", VersionLine(), "print the version and exit");
  app.allow_config_extras(CLI::config_extras_mode::error);
  try {
    app.parse(argc, argv);
  } catch (const CLI::Success& e) {  // --help, --version
    return app.exit(e);
  } catch (const CLI::ConfigError& e) {
    // CLI11 says "INI was not able to parse hiden"; name the file and say what that means.
    const std::string what = e.what();
    const std::string extra = "INI was not able to parse ";
    const std::string file = app.get_config_ptr() != nullptr && app.get_config_ptr()->count() > 0
                                 ? app.get_config_ptr()->as<std::string>()
                                 : "";
    const std::string program = argc > 0 ? argv[0] : "mimic";
    if (what.starts_with(extra)) {
      std::fprintf(stderr,
                   "%s: --config %s: unknown key '%s' (not one of the options; --help "
                   "lists them)\n",
                   program.c_str(), file.c_str(), what.substr(extra.size()).c_str());
    } else {
      std::fprintf(stderr, "%s: --config %s: %s\n", program.c_str(), file.c_str(), what.c_str());
    }
    return kBadFlagsExit;
  } catch (const CLI::ParseError& e) {
    app.exit(e);
    return kBadFlagsExit;
  }
  return std::nullopt;
}

}  // namespace mimic
