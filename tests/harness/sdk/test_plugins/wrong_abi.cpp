// Test-only: a plugin built for another ABI version. Its descriptor is written by hand (the
// EQBENCH_PLUGIN macro always records this SDK's version) and nothing after abi_version is valid:
// the host must refuse it on the version alone, touching nothing else.
#include "eqbench/sdk/plugin.hpp"

namespace wrong_abi {

const eqbench::sdk::PluginDescriptor* Describe() noexcept {
  static constexpr eqbench::sdk::PluginDescriptor kDescriptor{
      eqbench::sdk::kAbiVersion + 1,     nullptr, nullptr, nullptr,
      eqbench::sdk::MethodKind::kSearch, nullptr, nullptr, nullptr};
  return &kDescriptor;
}

}  // namespace wrong_abi

BOOST_DLL_ALIAS(::wrong_abi::Describe, eqbench_plugin)
