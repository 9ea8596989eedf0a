#include "eqbench/datasets/import.hpp"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <string>
#include <system_error>

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"
#include "eqbench/datasets/waveform_io.hpp"

namespace eqbench {

namespace fs = std::filesystem;

namespace {

constexpr const char* kWaveformExtensions[] = {".npy", ".csv", ".txt"};

std::string Lower(std::string text) {
  std::transform(text.begin(), text.end(), text.begin(), [](unsigned char c) { return std::tolower(c); });
  return text;
}

// The one file of `folder` named <record>.<npy|csv|txt> (any case), if any.
std::optional<fs::path> RecordFile(const fs::path& folder, const std::string& record) {
  std::optional<fs::path> found;
  std::error_code ec;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder, ec)) {
    const fs::path& path = entry.path();
    const std::string extension = Lower(path.extension().string());
    if (path.stem() != record || !entry.is_regular_file(ec) ||
        std::find(std::begin(kWaveformExtensions), std::end(kWaveformExtensions), extension) ==
            std::end(kWaveformExtensions))
      continue;
    if (found)
      throw InputError(folder.string(), fmt::format("holds both {} and {}: keep one record {}",
                                                    found->filename().string(), path.filename().string(), record));
    found = path;
  }
  if (ec) throw InputError(folder.string(), "cannot list the folder: " + ec.message());
  return found;
}

bool SameSpacing(double a_ps, double b_ps) { return std::abs(a_ps - b_ps) <= 1e-6 * std::max(a_ps, b_ps); }

// A record and its sample spacing: the file's time column or --dt-ps, which must agree.
struct Record {
  Waveform wave;
  double dt_ps = 0.0;
};

Record ReadRecord(const fs::path& file, std::optional<double> flag_dt_ps) {
  Record record{ReadWaveform(file), 0.0};
  const std::optional<double> own = record.wave.dt_ps;
  if (own && flag_dt_ps && !SameSpacing(*own, *flag_dt_ps))
    throw InputError(file.string(),
                     fmt::format("its time column says dt = {} ps, --dt-ps says {} ps", *own, *flag_dt_ps));
  if (!own && !flag_dt_ps)
    throw InputError(file.string(), "has no time column: give its sample spacing with --dt-ps (e.g. --dt-ps 10)");
  record.dt_ps = own ? *own : *flag_dt_ps;
  return record;
}

}  // namespace

CaptureFiles FindCaptureFiles(const fs::path& capture) {
  std::error_code ec;
  if (!fs::exists(capture, ec)) throw InputError(capture.string(), "no such file or folder");
  if (!fs::is_directory(capture, ec)) return {capture, std::nullopt};
  const std::optional<fs::path> d_o = RecordFile(capture, "d_o");
  if (!d_o)
    throw InputError(capture.string(),
                     "holds no d_o.npy, d_o.csv or d_o.txt (a unit's folder holds its received record "
                     "d_o and, optionally, the transmitted record d_i)");
  return {*d_o, RecordFile(capture, "d_i")};
}

DatasetManifest ImportCaptures(const fs::path& dir, const ImportConfig& config,
                               const std::function<void(int, int)>& progress) {
  if (config.captures.empty()) throw InputError("", "no captures to import (give one file or folder per unit)");
  if (config.dt_ps && !(*config.dt_ps >= kMinDtPs && *config.dt_ps <= kMaxDtPs))
    throw InputError("--dt-ps", fmt::format("{} is outside [{}, {}] ps", *config.dt_ps, kMinDtPs, kMaxDtPs));
  if (!(config.ui_ps >= kMinUiPs && config.ui_ps <= kMaxUiPs))
    throw InputError("--ui-ps", fmt::format("{} is outside [{}, {}] ps", config.ui_ps, kMinUiPs, kMaxUiPs));
  // Every capture is found before anything is read or written: a typo fails at once.
  std::vector<CaptureFiles> files;
  for (const fs::path& capture : config.captures) files.push_back(FindCaptureFiles(capture));

  const int total = static_cast<int>(files.size());
  return WriteDatasetFolder(dir, [&](const fs::path& staging) {
    DatasetManifest manifest;
    manifest.source = kImportSource;
    manifest.ui_ps = config.ui_ps;
    std::string first_file;
    for (int unit = 1; unit <= total; ++unit) {
      const CaptureFiles& capture = files[static_cast<std::size_t>(unit - 1)];
      const Record d_o = ReadRecord(capture.d_o, config.dt_ps);
      if (unit == 1) {
        manifest.dt_ps = d_o.dt_ps;
        first_file = capture.d_o.string();
      } else if (!SameSpacing(d_o.dt_ps, manifest.dt_ps)) {
        throw InputError(capture.d_o.string(), fmt::format("is sampled every {} ps, {} every {} ps: a dataset has one "
                                                           "sample spacing (resample one of them)",
                                                           d_o.dt_ps, first_file, manifest.dt_ps));
      }
      const std::size_t samples = d_o.wave.samples_v.size();
      const auto min_samples = static_cast<std::size_t>(std::ceil(2.0 * config.ui_ps / d_o.dt_ps)) + 1;
      if (samples < min_samples)
        throw InputError(capture.d_o.string(), fmt::format("holds {} samples, fewer than two UIs of {} ps ({} samples)",
                                                           samples, config.ui_ps, min_samples));
      UnitInfo info;
      info.unit = unit;
      info.corner = kCaptureChannel;
      info.channel_source = kCaptureChannel;
      info.samples = samples;
      info.capture_file = capture.d_o.generic_string();
      info.capture_sha256 = Sha256OfFile(capture.d_o);
      WriteUnitRecord(staging, unit, d_o.wave.samples_v, "d_o.npy", info.d_o_file, info.d_o_sha256);
      if (capture.d_i) {
        const Record d_i = ReadRecord(*capture.d_i, config.dt_ps);
        if (d_i.wave.samples_v.size() != samples || !SameSpacing(d_i.dt_ps, d_o.dt_ps))
          throw InputError(
              capture.d_i->string(),
              fmt::format("holds {} samples every {} ps, {} {} every {} ps: d_i and d_o must be the same "
                          "instants",
                          d_i.wave.samples_v.size(), d_i.dt_ps, capture.d_o.filename().string(), samples, d_o.dt_ps));
        WriteUnitRecord(staging, unit, d_i.wave.samples_v, "d_i.npy", info.d_i_file, info.d_i_sha256);
      }
      manifest.units.push_back(std::move(info));
      if (progress) progress(unit, total);
    }
    return manifest;
  });
}

}  // namespace eqbench
