#include "eqbench/datasets/labels.hpp"

#include <algorithm>
#include <system_error>

#include <fmt/format.h>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"

namespace eqbench {

namespace fs = std::filesystem;

double UnitLabels::PassRate() const {
  if (valid.empty()) return 0.0;
  return static_cast<double>(std::count(valid.begin(), valid.end(), 1)) / static_cast<double>(valid.size());
}

std::optional<double> UnitLabels::FlipRate(std::size_t apart) const {
  std::size_t pairs = 0, flips = 0;
  for (std::size_t i = 0; i < offsets.size(); ++i) {
    const auto other =
        std::lower_bound(offsets.begin() + static_cast<std::ptrdiff_t>(i), offsets.end(), offsets[i] + apart);
    if (other == offsets.end() || *other != offsets[i] + apart) continue;
    ++pairs;
    flips += valid[i] != valid[static_cast<std::size_t>(other - offsets.begin())] ? 1 : 0;
  }
  if (pairs == 0) return std::nullopt;
  return static_cast<double>(flips) / static_cast<double>(pairs);
}

double UnitLabels::ChanceFlipRate() const {
  const double p = PassRate();
  return 2.0 * p * (1.0 - p);
}

double UnitLabels::MedianRawArea() const {
  if (raw_area_mv_ps.empty()) return 0.0;
  std::vector<float> sorted = raw_area_mv_ps;
  const std::size_t mid = sorted.size() / 2;
  std::nth_element(sorted.begin(), sorted.begin() + mid, sorted.end());
  if (sorted.size() % 2 == 1) return sorted[mid];
  const float upper = sorted[mid];
  return 0.5 * (upper + *std::max_element(sorted.begin(), sorted.begin() + mid));
}

namespace {

// labels/<dataset checksum>-<labeler>-<spec>/unit<k>-{area,valid}.npy: a changed dataset, eye
// definition or window spec never reads stale labels.
fs::path CacheFolder(const Dataset& dataset, const WindowSpec& spec, const std::string& labeler_id) {
  return dataset.dir() / "labels" /
         fmt::format("{}-{}-{}", dataset.manifest().Checksum().substr(0, 16), labeler_id, spec.Key());
}

bool ReadCache(const fs::path& area_file, const fs::path& valid_file, UnitLabels& labels) {
  std::error_code ec;
  if (!fs::exists(area_file, ec) || !fs::exists(valid_file, ec)) return false;
  try {
    std::vector<float> area = ReadNpy(area_file);
    std::vector<float> valid = ReadNpy(valid_file);
    if (area.size() != labels.offsets.size() || valid.size() != labels.offsets.size()) return false;
    labels.raw_area_mv_ps = std::move(area);
    labels.valid.assign(valid.begin(), valid.end());
    return true;
  } catch (const InputError&) {
    return false;  // a damaged cache is recomputed
  }
}

}  // namespace

UnitLabels LabelUnit(const Dataset& dataset, int unit, const WindowSpec& spec, const WindowLabeler& labeler,
                     const std::function<void(std::size_t, std::size_t)>& progress) {
  std::string error;
  if (!spec.IsValid(&error)) throw InputError("window spec", error);
  const std::span<const float> record = dataset.d_o(unit);
  UnitLabels labels;
  labels.offsets = spec.Offsets(record.size());
  const fs::path folder = CacheFolder(dataset, spec, labeler.id);
  const fs::path area_file = folder / fmt::format("unit{}-area.npy", unit);
  const fs::path valid_file = folder / fmt::format("unit{}-valid.npy", unit);
  if (ReadCache(area_file, valid_file, labels)) return labels;

  const std::size_t n = labels.offsets.size();
  labels.raw_area_mv_ps.resize(n);
  labels.valid.resize(n);
  const std::size_t report_every = std::max<std::size_t>(1, n / 100);
  for (std::size_t i = 0; i < n; ++i) {
    const WindowLabel label = labeler.label(record.subspan(labels.offsets[i], spec.length));
    labels.raw_area_mv_ps[i] = label.raw_area_mv_ps;
    labels.valid[i] = label.valid ? 1 : 0;
    if (progress && (i + 1) % report_every == 0) progress(i + 1, n);
  }
  std::error_code ec;
  fs::create_directories(folder, ec);
  if (!ec) {
    try {
      const std::vector<float> valid(labels.valid.begin(), labels.valid.end());
      WriteNpy(area_file, labels.raw_area_mv_ps);
      WriteNpy(valid_file, valid);
    } catch (const InputError&) {
      // A read-only dataset still labels; it just cannot remember them.
    }
  }
  return labels;
}

}  // namespace eqbench
