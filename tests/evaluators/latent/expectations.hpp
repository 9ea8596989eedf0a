// ModelExpectations with one field set, for the refusal tests.
#pragma once

#include <cstddef>
#include <string>

#include "eqbench/latent/model_file.hpp"

namespace eqbench::latent::testing {

inline ModelExpectations Kind(EncoderKind kind) {
  ModelExpectations e;
  e.kind = kind;
  return e;
}

inline ModelExpectations Length(std::size_t input_length) {
  ModelExpectations e;
  e.input_length = input_length;
  return e;
}

inline ModelExpectations Checksum(std::string checksum) {
  ModelExpectations e;
  e.dataset_checksum = std::move(checksum);
  return e;
}

}  // namespace eqbench::latent::testing
