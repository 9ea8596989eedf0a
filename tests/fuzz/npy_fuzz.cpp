// libFuzzer target for the .npy reader: any bytes either parse or throw InputError with a one-line
// message (anything else escapes and counts as a crash), and what parses survives
// EncodeNpy → ParseNpy bit for bit.
#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <span>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  try {
    const eqbench::Waveform waveform = eqbench::ParseNpy(std::as_bytes(std::span(data, size)), "fuzz.npy");
    for (const float sample : waveform.samples_v) {
      if (!std::isfinite(sample)) __builtin_trap();
    }
    const std::string encoded = eqbench::EncodeNpy(waveform.samples_v);
    const eqbench::Waveform decoded = eqbench::ParseNpy(std::as_bytes(std::span(encoded)), "encoded.npy");
    const auto same_bits = [](float a, float b) {
      return std::bit_cast<std::uint32_t>(a) == std::bit_cast<std::uint32_t>(b);
    };
    if (!std::equal(decoded.samples_v.begin(), decoded.samples_v.end(), waveform.samples_v.begin(),
                    waveform.samples_v.end(), same_bits)) {
      __builtin_trap();
    }
  } catch (const eqbench::InputError& error) {
    if (std::strpbrk(error.what(), "\r\n") != nullptr) __builtin_trap();  // messages are one line
  }
  return 0;
}
