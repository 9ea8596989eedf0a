// Reading and writing waveforms: .npy (numpy's format) and CSV.
#pragma once

#include <cstddef>
#include <filesystem>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/datasets/signal.hpp"

namespace eqbench {

// A waveform as read from a file: samples in volts, and the sample spacing when the file says it
// (a two-column CSV with times); .npy and one-column CSV files carry no time base.
struct Waveform {
  std::vector<float> samples_v;
  std::optional<double> dt_ps;
};

// .npy: version 1.0/2.0/3.0 header, dtype '<f4' or '<f8' (also '|f4'-style is refused: must be
// little-endian), 1-D shape, fortran_order False. float64 is narrowed to float32. NaN or Inf
// samples are refused with their index. `name` is used in error messages (usually the path).
// Throws InputError ("<name>: byte K: <problem>") on anything else.
Waveform ParseNpy(std::span<const std::byte> bytes, const std::string& name);

// CSV: one value per line, or two columns time,value (comma, semicolon or whitespace
// separated), with an optional header line naming the columns and their units. A unit is a
// suffix of the column's name after '_', ' ' or '/' (time_ps, v_mV, "v mV", t/ns), in brackets
// (t[ps], value (V)), or the whole name (ps, V); matched without regard to case. Time units: s,
// ms, us (or µs), ns, ps, fs; voltage units: V, mV. A column without a unit holds seconds or volts;
// but a time column without a unit is taken as seconds only when its step, in seconds, is a
// sample spacing eqbench handles (kMinDtPs to kMaxDtPs), otherwise the file is refused with a
// request to name the unit. A named unit that is unknown, or of the other quantity (a time unit
// on the value column), is refused. Times must be strictly increasing and uniformly spaced (each
// step within 1% of the mean step), with a step in [kMinDtPs, kMaxDtPs] ps; then dt_ps is set.
// Samples must lie within ±kMaxAbsSignalV volts, at most kMaxWaveformSamples of them. Empty
// lines and lines starting with '#' are skipped. Throws InputError ("<name>:<line>: <problem>")
// for bad numbers, ragged rows, units, non-uniform or implausible time, NaN/Inf, or no data.
Waveform ParseCsv(std::string_view text, const std::string& name);

// Reads a waveform by its extension (.npy, or .csv/.txt for CSV, in any case); the samples of an
// .npy are volts, held to the same bounds as a CSV's (at most kMaxWaveformSamples, within
// ±kMaxAbsSignalV). Throws InputError for an unknown extension, a missing or unreadable file, a
// file larger than a CSV of kMaxWaveformSamples rows could be, and anything the parsers refuse.
Waveform ReadWaveform(const std::filesystem::path& path);

// The samples of an .npy file as stored, without the bounds of a signal (label caches, areas).
std::vector<float> ReadNpy(const std::filesystem::path& path);

// Throws InputError("<path>: unknown waveform extension ...") unless `path` ends in .npy, .csv or
// .txt: lets a command refuse an output file before it does any work.
void CheckWaveformExtension(const std::filesystem::path& path);

// Writes a waveform atomically in the format of its extension: a 1-D float32 .npy, or a CSV
// (.csv, .txt) with the header time_ps,v_V and one row per sample, t = i dt_ps, that ParseCsv
// reads back to the same samples bit for bit (dt_ps to within rounding). Throws InputError for an
// unknown extension (before writing anything) or a file that cannot be written.
void WriteWaveform(const std::filesystem::path& path, std::span<const float> samples, double dt_ps);

// Writes a 1-D float32 little-endian .npy (version 1.0) atomically.
void WriteNpy(const std::filesystem::path& path, std::span<const float> samples);

// Serializes a 1-D float32 .npy into bytes (used by WriteNpy and by the dataset writer).
std::string EncodeNpy(std::span<const float> samples);

// Serializes samples as the CSV of WriteWaveform.
std::string EncodeCsv(std::span<const float> samples, double dt_ps);

// Text-reading helpers shared by the readers (CSV, Touchstone, manifests).

// The whole content of a file. Throws InputError("<path>: ...") when it is missing, a directory
// or unreadable.
std::string ReadFileBytes(const std::filesystem::path& path);

// Splits text into lines at LF, CRLF or a lone CR (Unix, Windows and old Mac files alike); the
// line ends are dropped and line i of the result is line i+1 of the file. A final line end does
// not start another line.
std::vector<std::string_view> SplitLines(std::string_view text);

// A decimal number that spans the whole token ("1", "+2.5", "-3e-4", "nan", "inf"); nullopt for
// anything else. Non-finite values parse so that callers can name them when refusing them.
std::optional<double> ParseNumber(std::string_view token);

}  // namespace eqbench
