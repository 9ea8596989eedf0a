// The plugin ABI version: the layout of everything that crosses the plugin boundary (the
// descriptor, Options, Task, Objective, Optimizer and their members). A plugin records the version
// it was compiled with; the host refuses a plugin whose version differs from its own.
#pragma once

namespace eqbench::sdk {

// Raise on any change to a type in these headers that the host and a plugin both see, and add the
// version's line to docs/sdk_changelog.md (what changed, what a plugin must change).
inline constexpr int kAbiVersion = 5;

}  // namespace eqbench::sdk
