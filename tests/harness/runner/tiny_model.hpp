// A tiny latent model (a 16-8 hidden network, l = 3) trained in about a second on unit 1 of the
// shared tiny dataset, written once per test binary.
#pragma once

#include <filesystem>

#include "eqbench/latent/latent_model.hpp"
#include "eqbench/latent/training_data.hpp"
#include "tiny_dataset.hpp"

namespace eqbench::runner::testing {

inline latent::EncoderConfig TinyEncoderConfig() {
  latent::EncoderConfig c;
  c.input_length = 10000;
  c.latent_dim = 3;
  c.hidden1 = 16;
  c.hidden2 = 8;
  c.classifier_hidden = 8;
  c.batch_size = 16;
  c.epochs = 2;
  c.seed = 3;
  c.mmd_reference = 16;
  return c;
}

inline const std::filesystem::path& TinyModelFile() {
  struct Holder {
    std::filesystem::path root = FreshTempDir("eqbench-runner-model");
    std::filesystem::path file = Make(root / "tiny.model");
    ~Holder() { std::filesystem::remove_all(root); }
    static std::filesystem::path Make(const std::filesystem::path& file) {
      latent::WindowSetOptions windows;
      windows.units = {1};
      windows.windows_per_unit = 16;
      windows.equalized_per_window = 1;
      windows.validation_fraction = 0.0;
      latent::DatasetProvenance provenance;
      provenance.checksum = TinyDataset().manifest().Checksum();
      provenance.train_units = {1};
      provenance.dt_ps = TinyDataset().manifest().dt_ps;
      provenance.ui_ps = TinyDataset().manifest().ui_ps;
      const latent::TrainingOutcome outcome = latent::LatentModel::Train(
          TinyEncoderConfig(), latent::BuildTrainingWindows(TinyDataset(), windows), provenance);
      outcome.model.Save(file);
      return file;
    }
  };
  static const Holder holder;
  return holder.file;
}

}  // namespace eqbench::runner::testing
