#include "eqbench/latent/training_data.hpp"

#include <algorithm>
#include <cmath>
#include <memory>

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/labels.hpp"
#include "eqbench/datasets/random.hpp"
#include "eqbench/equalizers/equalizer.hpp"
#include "eqbench/eye/eye_labeler.hpp"

namespace eqbench::latent {

namespace {

// The equalizers whose random settings make the equalized copies, in turn.
constexpr const char* kCopyEqualizers[] = {"dfe4", "ctle-dfe4"};

// Makes a raw window's equalized copies and labels them with the true eye.
class CopyMaker {
 public:
  CopyMaker(const DatasetManifest& manifest, const WindowLabeler& labeler) : labeler_(labeler) {
    equalizers::DfeOptions dfe;
    dfe.dt_ps = manifest.dt_ps;
    dfe.ui_ps = manifest.ui_ps;
    equalizers::CtleOptions ctle;
    ctle.dt_ps = manifest.dt_ps;
    for (const char* name : kCopyEqualizers) equalizers_.push_back(equalizers::MakeEqualizer(name, dfe, ctle));
  }

  // Appends `copies` copies of `raw` to `set`, the k-th equalized by equalizer (first + k) mod 2
  // with parameters uniform in [0, 1]^d from `rng`.
  void Append(std::span<const float> raw, std::size_t copies, std::size_t first, Rng& rng, int unit, std::size_t offset,
              WindowSet& set) {
    std::vector<float> out(raw.size());
    for (std::size_t k = 0; k < copies; ++k) {
      equalizers::Equalizer& eq = *equalizers_[(first + k) % equalizers_.size()];
      std::vector<double> params(static_cast<std::size_t>(eq.num_params()));
      for (double& p : params) p = rng.Uniform();
      eq.Apply(raw, params, out);
      set.samples.insert(set.samples.end(), out.begin(), out.end());
      const WindowLabel label = labeler_.label(out);
      set.valid.push_back(label.valid ? 1 : 0);
      set.area_mv_ps.push_back(label.raw_area_mv_ps);
      set.unit.push_back(unit);
      set.offset.push_back(offset);
      set.equalizer.emplace_back(eq.name());
    }
  }

 private:
  const WindowLabeler& labeler_;
  std::vector<std::unique_ptr<equalizers::Equalizer>> equalizers_;
};

void AppendRaw(std::span<const float> window, bool valid, float area_mv_ps, int unit, std::size_t offset,
               WindowSet& set) {
  set.samples.insert(set.samples.end(), window.begin(), window.end());
  set.valid.push_back(valid ? 1 : 0);
  set.area_mv_ps.push_back(area_mv_ps);
  set.unit.push_back(unit);
  set.offset.push_back(offset);
  set.equalizer.emplace_back();
}

}  // namespace

double WindowSet::valid_fraction() const {
  if (valid.empty()) return 0.0;
  return static_cast<double>(std::count(valid.begin(), valid.end(), 1)) / static_cast<double>(valid.size());
}

void WindowSet::Append(const WindowSet& other, std::size_t i) {
  const std::span<const float> w = other.window(i);
  samples.insert(samples.end(), w.begin(), w.end());
  valid.push_back(other.valid[i]);
  if (other.area_mv_ps.size() == other.count()) area_mv_ps.push_back(other.area_mv_ps[i]);
  unit.push_back(other.unit[i]);
  offset.push_back(other.offset[i]);
  equalizer.push_back(other.equalizer[i]);
}

bool WindowSetOptions::IsValid(std::string* error) const {
  auto fail = [error](std::string message) {
    if (error) *error = std::move(message);
    return false;
  };
  // Each message begins with the field it is about (the CLI names the flag instead).
  if (units.empty()) return fail("units: none");
  if (windows_per_unit < 1) return fail("windows_per_unit: 0, at least 1");
  if (length < 2 || length > kMaxWaveformSamples)
    return fail(fmt::format("length: {} samples is outside [2, {}]", length, kMaxWaveformSamples));
  if (equalized_per_window > 16)
    return fail(fmt::format("equalized_per_window: {} is outside [0, 16]", equalized_per_window));
  if (!(validation_fraction >= 0.0 && validation_fraction < 0.5))
    return fail(fmt::format("validation_fraction: {} is not in [0, 0.5)", validation_fraction));
  return true;
}

TrainingWindows BuildTrainingWindows(const Dataset& dataset, const WindowSetOptions& options,
                                     const std::function<void(std::size_t, std::size_t)>& progress) {
  std::string error;
  if (!options.IsValid(&error)) throw InputError("training windows", error);
  const DatasetManifest& manifest = dataset.manifest();
  eye::EyeOptions eye_options;
  eye_options.dt_ps = manifest.dt_ps;
  eye_options.ui_ps = manifest.ui_ps;
  const WindowLabeler labeler = eye::MakeEyeLabeler(eye_options);
  CopyMaker copies(manifest, labeler);

  TrainingWindows result;
  result.train.length = result.validation.length = options.length;
  for (std::size_t u = 0; u < options.units.size(); ++u) {
    const int unit = options.units[u];
    const std::size_t recorded = dataset.unit_info(unit).samples;  // throws InputError for an unknown unit
    const std::size_t samples = options.record_samples > 0 ? std::min(recorded, options.record_samples) : recorded;
    if (samples < options.length)
      throw InputError("training windows",
                       fmt::format("unit {} has {} samples, fewer than a window of {}", unit, samples, options.length));
    // Evenly spaced raw windows; the dataset's labels for exactly these windows (cached per spec).
    const std::size_t room = samples - options.length;
    const std::size_t n = std::min(options.windows_per_unit, room + 1);
    const WindowSpec spec{
        .length = options.length, .stride = n > 1 ? std::max<std::size_t>(1, room / (n - 1)) : 1, .count = n};
    const UnitLabels labels = LabelUnit(dataset, unit, spec, labeler);
    // Validation windows start in the last `validation_fraction` of the possible starts; training
    // windows end before the first of them (no sample is in both).
    const auto boundary =
        static_cast<std::size_t>(std::floor((1.0 - options.validation_fraction) * static_cast<double>(room)));
    Rng rng(StreamSeed(options.seed, static_cast<std::uint64_t>(unit), "latent-equalized-copies"));
    for (std::size_t i = 0; i < labels.offsets.size(); ++i) {
      const std::size_t offset = labels.offsets[i];
      const bool validation = options.validation_fraction > 0.0 && offset >= boundary;
      if (!validation && options.validation_fraction > 0.0 && offset + options.length > boundary) continue;
      WindowSet& set = validation ? result.validation : result.train;
      const std::span<const float> window = dataset.Window(unit, offset, options.length);
      AppendRaw(window, labels.valid[i] != 0, labels.raw_area_mv_ps[i], unit, offset, set);
      copies.Append(window, options.equalized_per_window, i, rng, unit, offset, set);
    }
    if (progress) progress(u + 1, options.units.size());
  }
  return result;
}

}  // namespace eqbench::latent
