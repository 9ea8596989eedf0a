// One small generated dataset (2 units of 40,000 samples) shared by the runner tests of a binary.
#pragma once

#include <filesystem>
#include <random>
#include <string>

#include "../experiment_file.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/eye/eye_labeler.hpp"

namespace eqbench::runner::testing {

inline constexpr int kTinyUnits = 2;
inline constexpr std::size_t kTinySamples = 40000;

// A fresh folder under the system's temporary folder.
inline std::filesystem::path FreshTempDir(const std::string& prefix) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(std::random_device{}()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// Generated on first use, removed when the test binary exits.
inline const Dataset& TinyDataset() {
  struct Holder {
    std::filesystem::path root = FreshTempDir("eqbench-runner-data");
    Dataset dataset = Make(root / "data");
    ~Holder() { std::filesystem::remove_all(root); }
    static Dataset Make(const std::filesystem::path& dir) {
      GeneratorConfig config;
      config.units = kTinyUnits;
      config.samples_per_unit = kTinySamples;
      eye::EyeOptions timing;
      config.mask_margin_probe = eye::MakeMaskMarginProbe(timing);
      WriteSyntheticDataset(dir, config);
      return Dataset::Load(dir);
    }
  };
  static const Holder holder;
  return holder.dataset;
}

// An experiment on the tiny dataset: trained on unit 1, scored on unit 2 (split "tiny").
inline eqbench::testing::ExperimentFile TinyExperimentFile(const std::string& name) {
  return eqbench::testing::ExperimentFile(name).DatasetPath(TinyDataset().dir()).Split("tiny", {1}, {2});
}

}  // namespace eqbench::runner::testing
