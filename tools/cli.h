// Copyright (c) 2026, fpga_depth_mapper authors. BSD-3-Clause.
//
// The command line of every tool: one parser (CLI11, Debian's libcli11-dev)
// set up the same way, so that --help, unknown flags, bad values and the
// exit codes behave identically everywhere (README "Tools",
// docs/bad_input.md):
//   0  ok (and --help: the usage on stdout)
//   1  runtime error (unreadable or bad data, a device, a write failure)
//   2  bad arguments (unknown flag, missing or bad value, a bad combination):
//      "<tool>: <message naming the flag>" and the usage line on stderr
// A tool builds its CLI::App with MakeApp, adds its flags (numeric domains
// with the validators below) and hands its body to Main:
//
//   int main(int argc, char** argv) {
//     auto app = fdm::cli::MakeApp("tool", "what it does");
//     app->add_option("--frames", frames, "...")->check(fdm::cli::kNonNegative);
//     return fdm::cli::Main(*app, argc, argv, [&] { ...; return fdm::cli::kOk; });
//   }
//
// A flag given twice takes the last value (as the hand-written parsers did);
// repeatable flags say so with Repeatable().
#ifndef FPGA_DEPTH_MAPPER_TOOLS_CLI_H_
#define FPGA_DEPTH_MAPPER_TOOLS_CLI_H_

#include <cmath>
#include <cstdlib>
#include <functional>
#include <iostream>
#include <memory>
#include <stdexcept>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>

namespace fdm {
namespace cli {

/// Exit codes of every tool.
enum ExitCode : int { kOk = 0, kRuntimeError = 1, kBadArguments = 2 };

/// A bad value or combination found after parsing (exit 2). The message
/// names the flag, e.g. "--repeat: expected N >= 1, got '0'".
class BadArgs : public std::invalid_argument {
 public:
  using std::invalid_argument::invalid_argument;
};

/// The help layout of every tool: "usage: <tool> <required flags> [options]",
/// the description, then one line per flag with its value type and default.
class Formatter : public CLI::Formatter {
 public:
  Formatter() { column_width(32); }

  std::string make_usage(const CLI::App* app, std::string name) const override {
    std::string usage = "usage: " + name;
    for (const CLI::Option* o : app->get_options()) {
      if (o->get_required()) usage += " " + o->get_name() + " " + o->get_type_name();
    }
    return usage + " [options]\n";
  }

  std::string make_help(const CLI::App* app, std::string name,
                        CLI::AppFormatMode mode) const override {
    if (mode == CLI::AppFormatMode::Sub) return CLI::Formatter::make_help(app, name, mode);
    return make_usage(app, name) + make_description(app) + make_groups(app, mode) +
           make_footer(app);
  }
};

/// An App for the tool `name`: -h/--help, no unknown flags or extra
/// arguments, the last of repeated values wins, defaults shown in --help.
inline std::unique_ptr<CLI::App> MakeApp(const std::string& name, const std::string& description) {
  auto app = std::make_unique<CLI::App>(description, name);
  app->formatter(std::make_shared<Formatter>());
  app->option_defaults()->always_capture_default()->multi_option_policy(
      CLI::MultiOptionPolicy::TakeLast);
  return app;
}

/// A flag that may be given several times, one value each time (collected).
inline CLI::Option* Repeatable(CLI::Option* option) {
  return option->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)->allow_extra_args(false);
}

/// Numeric domains of finite numbers; NaN and inf are outside every one of
/// them (CLI11's own NonNegativeNumber lets NaN through) and a leading '-' is never converted
/// to a huge unsigned value.
inline CLI::Validator FiniteNumber(std::function<bool(double)> in_domain, const std::string& what) {
  return CLI::Validator(
      [in_domain, what](std::string& text) -> std::string {
        char* end = nullptr;
        const double v = std::strtod(text.c_str(), &end);
        if (text.empty() || *end != '\0' || !std::isfinite(v) || !in_domain(v)) {
          return "expected " + what + ", got '" + text + "'";
        }
        return std::string();
      },
      "");
}
inline const CLI::Validator kFinite = FiniteNumber([](double) { return true; }, "a finite number");
inline const CLI::Validator kNonNegative =
    FiniteNumber([](double v) { return v >= 0; }, "a number >= 0");
inline const CLI::Validator kPositive =
    FiniteNumber([](double v) { return v > 0; }, "a number > 0");

/// A validator from a function that throws std::invalid_argument (or
/// another std::exception) for a bad value, e.g. a library's own parser of
/// a name; its message becomes the error ("--flag: <message>").
inline CLI::Validator Checked(std::function<void(const std::string&)> check) {
  return CLI::Validator(
      [check](std::string& text) -> std::string {
        try {
          check(text);
        } catch (const std::exception& e) {
          return e.what();
        }
        return std::string();
      },
      "");
}

/// A flag whose value `parse` turns into a T (e.g. a mode name into an enum)
/// stored in *target; what `parse` throws becomes "<name>: <message>" and
/// exit 2. `default_text` is shown in --help.
template <typename T, typename Parser>
CLI::Option* AddParsed(CLI::App& app, const std::string& name, T* target, Parser parse,
                       const std::string& description, const std::string& default_text) {
  return app
      .add_option_function<std::string>(
          name,
          [name, target, parse](const std::string& text) {
            try {
              *target = parse(text);
            } catch (const std::exception& e) {
              throw CLI::ValidationError(name, e.what());
            }
          },
          description)
      ->default_str(default_text);
}

/// Prints "<tool>: <message>" and the usage line on stderr; returns
/// kBadArguments.
inline int BadArguments(const CLI::App& app, const std::string& message) {
  std::cerr << app.get_name() << ": " << message << "\n"
            << Formatter().make_usage(&app, app.get_name()) << "(" << app.get_name()
            << " --help lists every flag)\n";
  return kBadArguments;
}

/// Parses argv into `app`. Returns -1 when the tool should run, otherwise
/// its exit code: kOk after --help (usage on stdout), kBadArguments after a
/// parse error (message naming the flag and the usage line on stderr).
inline int Parse(CLI::App& app, int argc, char** argv) {
  try {
    app.parse(argc, argv);
    return -1;
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();
    return kOk;
  } catch (const CLI::ParseError& e) {
    // CLI11 checks the required flags before it reports unknown arguments:
    // name the unknown one, the likelier mistake ("--frame" for "--frames").
    const std::vector<std::string> unknown = app.remaining();
    if (!unknown.empty()) return BadArguments(app, "unknown argument '" + unknown.front() + "'");
    return BadArguments(app, e.what());
  }
}

/// The main of a tool: parses, then runs `body` and returns its exit code.
/// BadArgs thrown by `body` exits kBadArguments like a parse error; any other
/// exception prints "<tool>: <what>" and exits kRuntimeError.
inline int Main(CLI::App& app, int argc, char** argv, const std::function<int()>& body) {
  const int parsed = Parse(app, argc, argv);
  if (parsed >= 0) return parsed;
  try {
    return body();
  } catch (const BadArgs& e) {
    return BadArguments(app, e.what());
  } catch (const std::exception& e) {
    std::cerr << "\n" << app.get_name() << ": " << e.what() << "\n";
    return kRuntimeError;
  }
}

}  // namespace cli
}  // namespace fdm

#endif  // FPGA_DEPTH_MAPPER_TOOLS_CLI_H_
