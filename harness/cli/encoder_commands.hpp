// eqbench encoder evaluate | table, added to the `encoder` command by AddLatentCommands.
#pragma once

#include <CLI/CLI.hpp>

namespace eqbench::cli {

void AddEncoderCommands(CLI::App& encoder);

}  // namespace eqbench::cli
