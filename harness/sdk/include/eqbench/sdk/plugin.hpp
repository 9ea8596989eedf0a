// The plugin boundary: the one exported entry point of a plugin, the descriptor it returns, and
// the adapter that keeps exceptions on the plugin's side. A plugin is one shared library holding
// one Optimizer class and one EQBENCH_PLUGIN line:
//
//   EQBENCH_PLUGIN(my::RandomSearch, "random", "1.0.0", "Uniform random search", my::RandomSearchOptions)
//
// The host loads the library, calls the entry point (exported as `eqbench_plugin`), checks
// abi_version against its own kAbiVersion, then creates optimizers through the descriptor. There is
// no static self-registration: with hidden visibility a registry would be a private copy per
// plugin. Everything the host calls is noexcept; errors come back as messages.
#pragma once

#include <exception>
#include <string>
#include <type_traits>
#include <utility>

// Boost.DLL on std::filesystem: its Boost.Filesystem configuration would make every plugin export
// Boost.System's weak symbols. The eqbench_sdk CMake target defines this for host and plugins alike.
#ifndef BOOST_DLL_USE_STD_FS
#define BOOST_DLL_USE_STD_FS
#endif
#include <boost/dll/alias.hpp>

#include "eqbench/sdk/abi.hpp"
#include "eqbench/sdk/best_point.hpp"
#include "eqbench/sdk/fields.hpp"
#include "eqbench/sdk/objective.hpp"
#include "eqbench/sdk/optimizer.hpp"
#include "eqbench/sdk/options.hpp"
#include "eqbench/sdk/rng.hpp"
#include "eqbench/sdk/task.hpp"
#include "eqbench/sdk/text.hpp"

namespace eqbench::sdk {

// An optimizer as the host holds it: the plugin's Optimizer behind methods that never throw.
class PluginOptimizer {
 public:
  virtual ~PluginOptimizer() = default;
  // False with a one-line message in *error when Fit threw.
  virtual bool Fit(TrainingSet& training, Progress& progress, std::string* error) noexcept = 0;
  // An exception becomes Status::kFailed with its message; `evaluations` is the objective's count.
  virtual OptimizeResult Optimize(Task& task) noexcept = 0;
};

// What the entry point returns: a static, immutable description of the plugin.
struct PluginDescriptor {
  int abi_version;      // the SDK's kAbiVersion; the first member in every ABI version, read before any other
  const char* name;     // the plugin's name in experiments and tables; also its file name (<name>.so)
  const char* version;  // the plugin's own version, stored with every run
  const char* summary;  // one line: what the method is
  MethodKind kind;      // the Optimizer class's kKind (kSearch when it declares none)
  // Each writes a one-line message to *error on failure instead of throwing.
  bool (*describe_options)(OptionsSchema* schema, std::string* error) noexcept;
  PluginOptimizer* (*create)(const Options& options, std::string* error) noexcept;  // nullptr on failure
  void (*destroy)(PluginOptimizer* optimizer) noexcept;
};

using PluginEntryPoint = const PluginDescriptor*() noexcept;
inline constexpr const char* kPluginEntryPointName = "eqbench_plugin";

namespace detail {

// The message of the exception being handled, on one line.
inline std::string CurrentExceptionMessage() noexcept {
  try {
    throw;
  } catch (const std::exception& e) {
    return OneLine(e.what());
  } catch (...) {
    return "an exception not derived from std::exception";
  }
}

template <class UserOptimizer>
class OptimizerAdapter final : public PluginOptimizer {
 public:
  explicit OptimizerAdapter(const Options& options) : optimizer_(options) {}

  bool Fit(TrainingSet& training, Progress& progress, std::string* error) noexcept override {
    try {
      optimizer_.Fit(training, progress);
      return true;
    } catch (...) {
      *error = CurrentExceptionMessage();
      return false;
    }
  }

  OptimizeResult Optimize(Task& task) noexcept override {
    const std::size_t evaluations_before = task.objective.evaluations();
    OptimizeResult result;
    try {
      result = optimizer_.Optimize(task);
      result.message = OneLine(result.message);
    } catch (...) {
      result = OptimizeResult{.params = {},
                              .status = Status::kFailed,
                              .evaluations = 0,
                              .message = "exception: " + CurrentExceptionMessage()};
    }
    result.evaluations = task.objective.evaluations() - evaluations_before;
    return result;
  }

 private:
  UserOptimizer optimizer_;
};

template <class UserOptimizer>
PluginOptimizer* Create(const Options& options, std::string* error) noexcept {
  try {
    return new OptimizerAdapter<UserOptimizer>(options);
  } catch (...) {
    *error = CurrentExceptionMessage();
    return nullptr;
  }
}

inline void Destroy(PluginOptimizer* optimizer) noexcept { delete optimizer; }

template <auto SchemaFunction>
bool DescribeOptions(OptionsSchema* schema, std::string* error) noexcept {
  try {
    *schema = SchemaFunction();
    return true;
  } catch (...) {
    *error = CurrentExceptionMessage();
    return false;
  }
}

template <class UserOptimizer>
constexpr MethodKind KindOf() {
  if constexpr (requires { UserOptimizer::kKind; }) {
    return UserOptimizer::kKind;
  } else {
    return MethodKind::kSearch;
  }
}

template <class UserOptimizer, auto SchemaFunction>
constexpr PluginDescriptor MakeDescriptor(const char* name, const char* version, const char* summary) {
  static_assert(std::is_base_of_v<Optimizer, UserOptimizer>,
                "EQBENCH_PLUGIN: the class must derive from eqbench::sdk::Optimizer");
  static_assert(std::is_constructible_v<UserOptimizer, const Options&>,
                "EQBENCH_PLUGIN: the class needs a constructor taking const eqbench::sdk::Options&");
  static_assert(std::is_invocable_r_v<OptionsSchema, decltype(SchemaFunction)>,
                "EQBENCH_PLUGIN: the schema function must return an eqbench::sdk::OptionsSchema");
  return {kAbiVersion,
          name,
          version,
          summary,
          KindOf<UserOptimizer>(),
          &DescribeOptions<SchemaFunction>,
          &Create<UserOptimizer>,
          &Destroy};
}

}  // namespace detail
}  // namespace eqbench::sdk

// Exports the plugin's entry point. Use once per plugin, at global scope, with qualified names:
// ClassName an eqbench::sdk::Optimizer constructible from const eqbench::sdk::Options&; name a
// string literal of lower-case letters, digits, '_' and '-' equal to the library's file name;
// version and summary string literals; schema_function a function returning the OptionsSchema.
#define EQBENCH_PLUGIN(ClassName, name, version, summary, schema_function)                          \
  namespace eqbench_plugin_entry {                                                                  \
  const ::eqbench::sdk::PluginDescriptor* Describe() noexcept {                                     \
    static constexpr ::eqbench::sdk::PluginDescriptor kDescriptor =                                 \
        ::eqbench::sdk::detail::MakeDescriptor<ClassName, schema_function>(name, version, summary); \
    return &kDescriptor;                                                                            \
  }                                                                                                 \
  }                                                                                                 \
  BOOST_DLL_ALIAS(::eqbench_plugin_entry::Describe, eqbench_plugin)
