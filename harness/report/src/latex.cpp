// The LaTeX rendering: a standalone article (pdflatex; booktabs and geometry from
// texlive-latex-recommended), one float per grid, the paper's column layout (Method, Mean,
// Worst-10%, Std, Time, Rel. time), the reference values as a column group.
#include <array>
#include <utility>

#include <fmt/format.h>

#include "deployment_layout.hpp"
#include "eqbench/report/report.hpp"
#include "layout.hpp"

namespace eqbench::report {

namespace {

// The non-ASCII characters the report itself writes, as LaTeX (pdflatex's default UTF-8 input
// does not know the mathematical ones).
constexpr std::array<std::pair<std::string_view, std::string_view>, 14> kUnicode = {{
    {"µ", "\\textmu{}"},
    {"×", "$\\times$"},
    {"α", "$\\alpha$"},
    {"Δ", "$\\Delta$"},
    {"–", "--"},
    {"—", "---"},
    {"−", "$-$"},
    {"·", "$\\cdot$"},
    {"≥", "$\\geq$"},
    {"≤", "$\\leq$"},
    {"∞", "$\\infty$"},
    {"±", "$\\pm$"},
    {"σ", "$\\sigma$"},
    {"†", "\\textdagger{}"},
}};

std::string Latex(std::string_view text) {
  std::string out;
  for (std::size_t i = 0; i < text.size();) {
    bool replaced = false;
    for (const auto& [from, to] : kUnicode) {
      if (text.substr(i, from.size()) == from) {
        out += to;
        i += from.size();
        replaced = true;
        break;
      }
    }
    if (replaced) continue;
    const char c = text[i++];
    switch (c) {
      case '\\': out += "\\textbackslash{}"; break;
      case '&':
      case '%':
      case '$':
      case '#':
      case '_':
      case '{':
      case '}':
        out += '\\';
        out += c;
        break;
      case '~': out += "\\textasciitilde{}"; break;
      case '^': out += "\\textasciicircum{}"; break;
      default: out += c;
    }
  }
  return out;
}

std::string CellText(const internal::Cell& cell) {
  if (!cell.bold || cell.text.empty()) return Latex(cell.text);
  return "\\textbf{" + Latex(cell.text) + "}";
}

std::string Join(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) line += (i == 0 ? "" : " & ") + cells[i];
  return line + " \\\\\n";
}

std::string RenderGrid(const internal::Grid& grid, const std::string& label) {
  std::string columns;
  for (bool numeric : grid.numeric) columns += numeric ? 'r' : 'l';
  std::string text = "\\begin{table}[!htbp]\n\\centering\n\\footnotesize\n";
  text += "\\caption{\\textbf{" + Latex(grid.title) + ".} " + Latex(grid.caption) + "}\n";
  if (!label.empty()) text += "\\label{" + label + "}\n";
  text += "\\fitwidth{%\n\\begin{tabular}{" + columns + "}\n\\toprule\n";
  if (!grid.groups.empty()) {
    std::vector<std::string> titles;
    std::string rules;
    std::size_t first = 1;
    for (const internal::ColumnGroup& group : grid.groups) {
      titles.push_back(fmt::format("\\multicolumn{{{}}}{{c}}{{{}}}", group.span, Latex(group.title)));
      if (!group.title.empty()) rules += fmt::format("\\cmidrule(lr){{{}-{}}}", first, first + group.span - 1);
      first += group.span;
    }
    text += Join(titles) + rules + "\n";
  }
  std::vector<std::string> headers;
  for (const std::string& header : grid.headers) headers.push_back(Latex(header));
  text += Join(headers) + "\\midrule\n";
  for (const std::vector<internal::Cell>& row : grid.rows) {
    std::vector<std::string> cells;
    for (const internal::Cell& cell : row) cells.push_back(CellText(cell));
    text += Join(cells);
  }
  text += "\\bottomrule\n\\end{tabular}}\n";
  if (!grid.notes.empty()) {
    text += "\\par\\smallskip\n\\begin{minipage}{\\linewidth}\\raggedright\n";
    for (const std::string& note : grid.notes) text += Latex(note) + "\\par\n";
    text += "\\end{minipage}\n";
  }
  return text + "\\end{table}\n\n";
}

}  // namespace

std::string RenderLatex(const Report& report) {
  std::string text =
      std::string(internal::kLatexFirstLine) + "\n" +
      "\\documentclass{article}\n"
      "\\usepackage[T1]{fontenc}\n"
      "\\usepackage[a4paper,landscape,margin=1.5cm]{geometry}\n"
      "\\usepackage{booktabs}\n"
      "\\usepackage{graphicx}\n"
      "% A table wider than the line is scaled down to it, never up.\n"
      "\\newcommand{\\fitwidth}[1]{\\sbox0{#1}\\ifdim\\wd0>\\linewidth\\resizebox{\\linewidth}{!}{\\usebox0}"
      "\\else\\usebox0\\fi}\n"
      "\\begin{document}\n";
  text += "\\section*{" + Latex(report.experiment) + ": comparison tables}\n";
  text += Latex(internal::Introduction(report)) + "\n\n";
  for (const Table& table : report.tables) {
    const std::vector<internal::Grid> grids = internal::Layout(table);
    for (std::size_t i = 0; i < grids.size(); ++i) text += RenderGrid(grids[i], i == 0 ? "tab:" + table.id : "");
    text += "\\clearpage\n\n";
  }
  for (const DeploymentTable& table : report.deployment) {
    const std::vector<internal::Grid> grids = internal::DeploymentLayout(table);
    for (std::size_t i = 0; i < grids.size(); ++i) text += RenderGrid(grids[i], i == 0 ? "tab:" + table.id : "");
    text += "\\clearpage\n\n";
  }
  return text + "\\end{document}\n";
}

}  // namespace eqbench::report
