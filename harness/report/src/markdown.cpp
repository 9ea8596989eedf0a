// The Markdown rendering: GitHub-flavoured pipe tables, captions as paragraphs, notes as lists.
#include <fmt/format.h>

#include "deployment_layout.hpp"
#include "eqbench/report/report.hpp"
#include "layout.hpp"

namespace eqbench::report {

namespace {

std::string Escaped(const std::string& text) {
  std::string out;
  for (char c : text) {
    if (c == '|') out += '\\';
    out += c;
  }
  return out;
}

std::string CellText(const internal::Cell& cell) {
  if (!cell.bold || cell.text.empty()) return Escaped(cell.text);
  return "**" + Escaped(cell.text) + "**";
}

std::string RenderGrid(const internal::Grid& grid, const std::string& heading) {
  std::string text = fmt::format("{} {}\n\n", heading, grid.title);
  if (!grid.caption.empty()) text += grid.caption + "\n\n";
  if (grid.rows.empty()) {
    text += "(no rows)\n\n";
  } else {
    std::string header = "|";
    std::string rule = "|";
    for (std::size_t c = 0; c < grid.headers.size(); ++c) {
      header.append(" ").append(Escaped(grid.headers[c])).append(" |");
      rule += grid.numeric[c] ? "---:|" : "---|";
    }
    text.append(header).append("\n").append(rule).append("\n");
    for (const std::vector<internal::Cell>& row : grid.rows) {
      std::string line = "|";
      for (const internal::Cell& cell : row) line.append(" ").append(CellText(cell)).append(" |");
      text.append(line).append("\n");
    }
    text += "\n";
  }
  for (const std::string& note : grid.notes) text += "- " + note + "\n";
  if (!grid.notes.empty()) text += "\n";
  return text;
}

}  // namespace

std::string RenderMarkdown(const Report& report) {
  std::string text = internal::MarkdownTitle(report.experiment) + "\n\n";
  text += internal::Introduction(report) + "\n\n";
  for (const Table& table : report.tables) {
    const std::vector<internal::Grid> grids = internal::Layout(table);
    for (std::size_t i = 0; i < grids.size(); ++i) text += RenderGrid(grids[i], i == 0 ? "##" : "###");
  }
  for (const DeploymentTable& table : report.deployment) {
    const std::vector<internal::Grid> grids = internal::DeploymentLayout(table);
    for (std::size_t i = 0; i < grids.size(); ++i) text += RenderGrid(grids[i], i == 0 ? "##" : "###");
  }
  return text;
}

}  // namespace eqbench::report
