// The plugin ABI version: the layout of everything that crosses the plugin boundary (the
// descriptor, Options, Task, Objective, Optimizer and their members). A plugin records the version
// it was compiled with; the host refuses a plugin whose version differs from its own.
#pragma once

namespace eqbench::sdk {

// Raise on any change to a type in these headers that the host and a plugin both see.
// 2: Task::input_v, TrainingSet::rng, Progress::Record; 3: Task::equalizer, PluginDescriptor::kind;
// 4: TrainingSet::windows, validation_windows, ValidationTask;
// 5: OptionType::kFile and OptionSpec::required (a schema crosses the boundary in describe_options).
inline constexpr int kAbiVersion = 5;

}  // namespace eqbench::sdk
