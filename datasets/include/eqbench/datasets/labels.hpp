// The labels of a dataset's raw windows (mask verdicts) with their raw window areas, computed
// once per window spec and cached in the dataset folder (labels/<spec>/unit<k>.npy).
#pragma once

#include <cstddef>
#include <functional>
#include <optional>
#include <span>
#include <string>
#include <vector>

#include "eqbench/datasets/dataset.hpp"

namespace eqbench {

struct WindowLabel {
  float raw_area_mv_ps = 0.0f;
  bool valid = false;  // passed the eye mask
};

// Computes one window's label. The datasets library knows no eye diagram: the caller (which
// does) supplies this, with an id that changes whenever its definition does (it keys the cache).
struct WindowLabeler {
  std::string id;
  std::function<WindowLabel(std::span<const float> window)> label;
};

struct UnitLabels {
  std::vector<std::size_t> offsets;
  std::vector<float> raw_area_mv_ps;
  std::vector<unsigned char> valid;

  double PassRate() const;
  double MedianRawArea() const;
  // How learnable the label is locally: among the pairs of windows whose starts are `apart`
  // samples apart, the fraction whose labels differ; nullopt when there is no such pair (the
  // offsets' stride does not divide `apart`). Two independent windows differ with probability
  // 2p(1 - p) at pass rate p (ChanceFlipRate).
  std::optional<double> FlipRate(std::size_t apart) const;
  double ChanceFlipRate() const;
};

// Labels of every window of `unit` under `spec`: read from the cache when present and matching,
// otherwise computed with `labeler` and written to the cache (atomically; a read-only dataset
// folder is fine: the labels are then just not cached). `progress(done, total)` is called now and
// then while computing.
UnitLabels LabelUnit(const Dataset& dataset, int unit, const WindowSpec& spec, const WindowLabeler& labeler,
                     const std::function<void(std::size_t, std::size_t)>& progress = {});

}  // namespace eqbench
