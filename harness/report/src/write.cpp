#include <array>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/report/report.hpp"

namespace eqbench::report {

namespace {

constexpr std::array<std::pair<Format, std::string_view>, 4> kFormats = {
    {{Format::kMarkdown, "md"}, {Format::kLatex, "tex"}, {Format::kCsv, "csv"}, {Format::kJson, "json"}}};

std::string Render(const Report& report, Format format) {
  switch (format) {
    case Format::kMarkdown: return RenderMarkdown(report);
    case Format::kLatex: return RenderLatex(report);
    case Format::kCsv: return RenderCsv(report);
    case Format::kJson: return RenderJson(report);
  }
  return {};
}

}  // namespace

std::string_view ToString(Format format) {
  for (const auto& [f, name] : kFormats)
    if (f == format) return name;
  return "?";
}

std::optional<Format> ParseFormat(std::string_view text) {
  for (const auto& [f, name] : kFormats)
    if (name == text) return f;
  return std::nullopt;
}

std::vector<std::filesystem::path> WriteReport(const Report& report, const std::filesystem::path& out_dir,
                                               const std::vector<Format>& formats) {
  std::error_code error;
  std::filesystem::create_directories(out_dir, error);
  if (error) throw InputError(out_dir.string(), "cannot create the output folder: " + error.message());
  std::vector<std::filesystem::path> written;
  for (Format format : formats) {
    const std::filesystem::path file = out_dir / (report.experiment + "." + std::string(ToString(format)));
    WriteFileAtomically(file, Render(report, format));
    written.push_back(file);
  }
  return written;
}

}  // namespace eqbench::report
