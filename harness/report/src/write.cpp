#include <algorithm>
#include <array>
#include <fstream>
#include <string>

#include <nlohmann/json.hpp>

#include "eqbench/datasets/atomic_file.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/report/report.hpp"
#include "layout.hpp"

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

// Whether `file` begins as the `format` rendering of experiment `name` does.
bool WrittenByReport(const std::filesystem::path& file, const std::string& name, Format format) {
  std::ifstream in(file, std::ios::binary);
  std::string first_line;
  if (!std::getline(in, first_line)) return false;
  switch (format) {
    case Format::kMarkdown: return first_line == internal::MarkdownTitle(name);
    case Format::kLatex: return first_line == internal::kLatexFirstLine;
    case Format::kCsv: return first_line.starts_with(internal::kCsvFixedColumns);
    case Format::kJson: {
      in.clear();
      in.seekg(0);
      const nlohmann::json document = nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
      return document.is_object() && document.value("format", "") == internal::kJsonFormat &&
             document.value("experiment", "") == name;
    }
  }
  return false;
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

std::map<std::string, std::vector<std::filesystem::path>> ReportFilesIn(const std::filesystem::path& folder) {
  std::map<std::string, std::vector<std::filesystem::path>> found;
  std::error_code error;
  if (!std::filesystem::is_directory(folder, error)) return found;
  for (const auto& entry : std::filesystem::directory_iterator(folder, error)) {
    const std::filesystem::path& file = entry.path();
    const std::string name = file.stem().string();
    if (!entry.is_regular_file(error) || name.empty() || name == "index" || !file.has_extension()) continue;
    const std::optional<Format> format = ParseFormat(file.extension().string().substr(1));
    if (format && WrittenByReport(file, name, *format)) found[name].push_back(file);
  }
  for (auto& [name, files] : found) {
    std::sort(files.begin(), files.end(), [](const auto& a, const auto& b) {
      return ParseFormat(a.extension().string().substr(1)) < ParseFormat(b.extension().string().substr(1));
    });
  }
  return found;
}

}  // namespace eqbench::report
