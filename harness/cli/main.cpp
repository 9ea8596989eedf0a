// build/bin/eqbench: one-line errors (exit 2) for anything the user can fix, never a stack trace.
#include <cstdio>
#include <exception>
#include <new>
#include <stdexcept>
#include <string>
#include <vector>

#include <fmt/format.h>
#include <fmt/ranges.h>
#include <CLI/CLI.hpp>

#include "commands.hpp"
#include "eqbench/datasets/input_error.hpp"

namespace {

// CLI11 reads an unsigned option with strtoull, which takes "-5" for 2^64 - 5: refuse a sign
// first, on every unsigned option of every command that does not check its range itself (a
// CLI::Range names the whole range, also for "-5").
void RefuseNegativeUnsigned(CLI::App& app) {
  for (CLI::Option* option : app.get_options()) {
    if (option->get_type_name() != "UINT") continue;  // a validator adds ":<its description>"
    option->check(CLI::Validator(
        [](const std::string& value) {
          const std::size_t first = value.find_first_not_of(" \t");
          return first == std::string::npos || value[first] != '-'
                     ? std::string()
                     : "'" + value + "' is negative (a count, length or index is a whole number >= 0)";
        },
        "", "not negative"));
  }
  for (CLI::App* command : app.get_subcommands({})) RefuseNegativeUnsigned(*command);
}

// The command whose subcommand is missing ("eqbench", "eqbench data"): the deepest one parsed.
const CLI::App& DeepestParsed(const CLI::App& app) {
  for (const CLI::App* command : app.get_subcommands()) return DeepestParsed(*command);
  return app;
}

std::string CommandPath(const CLI::App& app) {
  return app.get_parent() == nullptr ? app.get_name() : CommandPath(*app.get_parent()) + " " + app.get_name();
}

}  // namespace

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
  eqbench::cli::AddExportCommand(app);
  eqbench::cli::AddBenchCommand(app);
  RefuseNegativeUnsigned(app);
  // CLI11 would only say "A subcommand is required" for a mistyped command: name it.
  if (argc > 1 && argv[1][0] != '-') {
    std::string known;
    bool found = false;
    for (const CLI::App* command : app.get_subcommands({})) {
      if (!command->get_group().empty()) known += (known.empty() ? "" : ", ") + command->get_name();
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
  } catch (const CLI::RequiredError& e) {
    const CLI::App& command = DeepestParsed(app);
    if (command.get_require_subcommand_min() == 0 || !command.get_subcommands().empty()) {
      fmt::print(stderr, "eqbench: error: {}\n", e.what());
      return 2;
    }
    // A bare `eqbench` (or `eqbench data`): say what could follow and where the help is.
    std::vector<std::string> names;
    for (const CLI::App* sub : command.get_subcommands({}))
      if (!sub->get_group().empty()) names.push_back(sub->get_name());  // not the internal worker
    fmt::print(stderr, "eqbench: error: usage: {} COMMAND [OPTIONS], COMMAND one of {}; '{} --help' explains them\n",
               CommandPath(command), fmt::join(names, ", "), CommandPath(command));
    return 2;
  } catch (const CLI::ParseError& e) {
    fmt::print(stderr, "eqbench: error: {}\n", e.what());
    return 2;
  } catch (const eqbench::InputError& e) {
    fmt::print(stderr, "eqbench: error: {}\n", e.what());
    return 2;
  } catch (const std::invalid_argument& e) {  // validation inside the evaluators
    fmt::print(stderr, "eqbench: error: {}\n", e.what());
    return 2;
  } catch (const std::bad_alloc&) {  // the bounds of docs/physics.md 4.6 keep the eye's inputs from it
    fmt::print(stderr,
               "eqbench: error: out of memory: the input or a flag asks for more memory than this machine "
               "gives\n");
    return 1;
  } catch (const std::exception& e) {
    fmt::print(stderr, "eqbench: internal error: {}\n", e.what());
    return 1;
  }
}
