// build/bin/eqbench: one-line errors (exit 2) for anything the user can fix, never a stack trace.
#include <cstdio>
#include <exception>
#include <stdexcept>
#include <string>

#include <CLI/CLI.hpp>
#include <fmt/format.h>

#include "commands.hpp"
#include "eqbench/datasets/input_error.hpp"

int main(int argc, char** argv) {
  CLI::App app{"eqbench: a benchmark harness for DRAM-link equalizer optimizers", "eqbench"};
  app.require_subcommand(1);
  app.set_version_flag("--version", "eqbench 0.1.0");
  eqbench::cli::AddDataCommands(app);
  eqbench::cli::AddEyeCommands(app);
  eqbench::cli::AddRunCommands(app);
  eqbench::cli::AddListCommand(app);
  eqbench::cli::AddLatentCommands(app);
  eqbench::cli::AddStatsCommands(app);
  eqbench::cli::AddReportCommand(app);
  eqbench::cli::AddBenchCommand(app);
  // CLI11 would only say "A subcommand is required" for a mistyped command: name it.
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (const CLI::App* command : app.get_subcommands({})) {
      known += (known.empty() ? "" : ", ") + command->get_name();
      found = found || command->get_name() == argv[1];
    }
    if (!found) {
      fmt::print(stderr, "eqbench: error: unknown command '{}' (commands: {})\n", argv[1], known);
      return 2;
    }
  }
  try {
    app.parse(argc, argv);
    return 0;
  } catch (const CLI::CallForHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForAllHelp& e) {
    return app.exit(e);
  } catch (const CLI::CallForVersion& e) {
    return app.exit(e);
  } catch (const eqbench::cli::ExitStatus& e) {
    return e.code;
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "eqbench: error: {}\n", e.what());
    return 2;
  } catch (const eqbench::InputError& e) {
    fmt::print(stderr, "eqbench: error: {}\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {  // validation inside the evaluators
    fmt::print(stderr, "eqbench: error: {}\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    fmt::print(stderr, "eqbench: internal error: {}\n", e.what());
    return 1;
  }
}
