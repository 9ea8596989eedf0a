// `eqbench data import`: one's own captures (a scope's or a simulator's records) as a dataset folder
// like a generated one (docs/datasets.md, "Use your own capture").
#pragma once

#include <filesystem>
#include <functional>
#include <optional>
#include <vector>

#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/signal.hpp"

namespace eqbench {

struct ImportConfig {
  // One per unit, in unit order: a waveform file (.npy, .csv, .txt: the received record d_o), or a
  // folder holding d_o.<ext> and optionally the transmitted record d_i.<ext> of the same samples.
  std::vector<std::filesystem::path> captures;
  // The sample spacing of files without a time column (.npy, one-column CSV); a time column must
  // agree with it. Without it every file needs a time column.
  std::optional<double> dt_ps;
  double ui_ps = kDdr5UiPs;  // the unit interval of the link the captures come from
};

// The files of one capture: `capture` itself (a file) or the d_o/d_i files of its folder. Throws
// InputError naming the folder when it holds no d_o file or two of one record.
struct CaptureFiles {
  std::filesystem::path d_o;
  std::optional<std::filesystem::path> d_i;
};
CaptureFiles FindCaptureFiles(const std::filesystem::path& capture);

// Reads every capture, checks it (one sample spacing for the whole dataset, d_i and d_o of the same
// length and spacing, at least two UIs of samples) and writes the dataset folder `dir` all-or-nothing:
// manifest with source = "import", each record as float32 .npy with its SHA-256, and each capture's
// own file name and SHA-256. `progress(done, total)` is called after each unit. Throws InputError
// naming the file (or --dt-ps / --ui-ps) on any problem; `dir` is then not created.
DatasetManifest ImportCaptures(const std::filesystem::path& dir, const ImportConfig& config,
                               const std::function<void(int, int)>& progress = {});

}  // namespace eqbench
