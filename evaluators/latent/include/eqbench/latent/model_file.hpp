// The latent model file: one file holding a JSON header (kind, hyperparameters, input length,
// dataset checksum and training units, normalization, anchor, projections, training summary) and
// the network's weights as raw little-endian float32 arrays with their SHA-256. Reading it checks
// everything; a bad file is refused with one line naming the file. Plain C++: no LibTorch.
//
//   line 1  "eqbench-latent-model 2"
//   line 2  the header's length in bytes
//   header  JSON (docs/latent.md, "Model file")
//   payload the tensors of header.tensors in order, float32 little-endian, row-major
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "eqbench/latent/encoder_config.hpp"
#include "eqbench/latent/geometry.hpp"

namespace eqbench::latent {

inline constexpr const char* kModelMagic = "eqbench-latent-model";
inline constexpr int kModelFormatVersion = 2;  // 2: the envelope input, the area head
// The version of the training code (initialization, losses, schedule): raised whenever the same
// settings would train different weights, so that a run retrains the models it trained before.
inline constexpr int kTrainingVersion = 3;

// One epoch of training: mean losses over the training batches, and the validation figures of the
// deterministic network (dropout off) at the epoch's end. A NaN loss marks a diverged epoch.
struct EpochMetrics {
  int epoch = 0;                // 1-based
  double loss = 0.0;            // the total loss the optimizer minimized
  double bce = 0.0;             // classification (for ae and cae: the probe's, which trains only the probe)
  double kl = 0.0;              // KL(q(z|d) || N(0, I)), nats (ib; 0 otherwise)
  double reconstruction = 0.0;  // MSE per sample of the normalized window
  double contractive = 0.0;     // ||J||_F^2 estimate (cae; 0 otherwise)
  double area = 0.0;            // MSE of the area head on the standardized eye areas (0 without one)
  double validation_bce = 0.0;
  double validation_accuracy = 0.0;  // fraction of validation windows whose predicted validity is right
  double validation_reconstruction = 0.0;
  double seconds = 0.0;
  bool diverged = false;  // a batch's loss was not finite: training stopped in this epoch

  static std::vector<std::string> CsvColumns();
  std::vector<double> CsvValues() const;
};

// Where a model's training windows came from: loading refuses a model of another dataset.
struct DatasetProvenance {
  std::string checksum;          // DatasetManifest::Checksum()
  std::vector<int> train_units;  // 1-based
  std::size_t windows_per_unit = 0;
  std::size_t equalized_per_window = 0;  // extra copies equalized with random parameters
  double validation_fraction = 0.0;      // the tail of each record held out
  std::size_t record_samples = 0;        // the prefix of each record the windows came from; 0: all of it
  double dt_ps = 0.0;
  double ui_ps = 0.0;
};

struct TensorEntry {
  std::string name;
  std::vector<std::int64_t> shape;
  std::size_t elements() const;
};

struct ModelHeader {
  EncoderConfig config;
  DatasetProvenance dataset;
  double input_mean = 0.0;  // normalization: (d - mean) / std, from the training windows
  double input_std = 1.0;
  LatentGeometry geometry;
  int training_version = kTrainingVersion;  // of the code that trained it
  int epochs_completed = 0;                 // epochs whose weights the file holds
  std::optional<int> diverged_at_epoch;     // set when training stopped on a non-finite loss
  std::size_t train_windows = 0;
  std::size_t validation_windows = 0;
  std::optional<EpochMetrics> last_epoch;  // the last completed epoch's metrics
  std::vector<TensorEntry> tensors;
  std::size_t payload_bytes = 0;
  std::string payload_sha256;

  nlohmann::json ToJson() const;
  // Throws InputError(where, ...) naming the key for a malformed header.
  static ModelHeader FromJson(const nlohmann::json& json, const std::string& where);
};

// What a caller requires of a model; each set field is checked on reading.
struct ModelExpectations {
  std::optional<EncoderKind> kind;
  std::optional<std::size_t> input_length;
  std::optional<std::string> dataset_checksum;
};

// The header of `file`, checked for format, version, consistency and length (a truncated or
// extended payload is refused); `verify_payload` also checks the payload's SHA-256. Then each
// expectation. Throws InputError("<file>", one line) on any problem.
ModelHeader ReadModelHeader(const std::filesystem::path& file, const ModelExpectations& expected = {},
                            bool verify_payload = false);

// Throws InputError(where, ...) when `header` does not meet `expected`.
void CheckExpectations(const ModelHeader& header, const ModelExpectations& expected, const std::string& where);

// Writes header and payload atomically (a temporary file renamed into place); fills the header's
// payload_bytes and payload_sha256. The payload is the tensors' float32 values in header order.
void WriteModelFile(const std::filesystem::path& file, ModelHeader header, const std::vector<float>& payload);

// The payload of a file whose header was read by ReadModelHeader (checked against its SHA-256).
std::vector<float> ReadModelPayload(const std::filesystem::path& file, const ModelHeader& header);

}  // namespace eqbench::latent
