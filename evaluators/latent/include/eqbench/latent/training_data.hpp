// The windows an encoder trains and is evaluated on: raw windows of a dataset's units with their
// mask verdicts (the dataset's labels, docs/datasets.md), plus copies equalized with random
// parameters and labelled by the same eye, so that the encoder sees the kind of window an
// optimizer will ask it about (docs/latent.md, "Training windows"). Plain C++: no LibTorch.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <span>
#include <string>
#include <vector>

#include "eqbench/datasets/dataset.hpp"

namespace eqbench::latent {

// Windows of one length, row-major, with their labels and where they came from.
struct WindowSet {
  std::size_t length = 0;
  std::vector<float> samples;        // count() x length, volts
  std::vector<unsigned char> valid;  // the eye mask verdict of each window (1: passes)
  std::vector<float> area_mv_ps;     // its true eye's window area (may be empty when no one needs it)
  std::vector<int> unit;
  std::vector<std::size_t> offset;
  std::vector<std::string> equalizer;  // "" for a raw window, else "dfe4" or "ctle-dfe4"

  std::size_t count() const { return valid.size(); }
  std::span<const float> window(std::size_t i) const { return {samples.data() + i * length, length}; }
  double valid_fraction() const;
  // Appends window `i` of `other` (same length).
  void Append(const WindowSet& other, std::size_t i);
};

struct WindowSetOptions {
  std::vector<int> units;              // 1-based
  std::size_t windows_per_unit = 500;  // raw windows, evenly spaced over each record
  std::size_t length = kWindowSamples;
  std::size_t equalized_per_window = 1;  // equalized copies per raw window (alternating dfe4, ctle-dfe4)
  double validation_fraction = 0.1;      // windows starting in the last 10% of each record's starts: validation
  std::size_t record_samples = 0;        // > 0: only the first record_samples samples of each record (an
                                         // experiment's training and validation segments); 0: all of it
  std::uint64_t seed = 1;                // the copies' random parameters

  bool IsValid(std::string* error) const;
};

struct TrainingWindows {
  WindowSet train;
  WindowSet validation;  // windows from the tail of each record; no training window overlaps one
};

// Cuts, labels (LabelUnit with the eye labeler; labels are cached in the dataset folder) and
// equalizes the windows. `progress(done, total)` counts units. Throws InputError for an unknown
// unit, a unit shorter than a window, or options that are not valid.
TrainingWindows BuildTrainingWindows(const Dataset& dataset, const WindowSetOptions& options,
                                     const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace eqbench::latent
