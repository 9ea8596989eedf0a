#include "run_progress.hpp"

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace eqbench::cli {

namespace {

constexpr int kBarWidth = 24;
constexpr auto kLogInterval = std::chrono::seconds(10);

// "0:07", "12:05", "1:02:03".
std::string ClockText(double seconds) {
  const auto s = static_cast<long>(seconds + 0.5);
  if (s < 3600) return fmt::format("{}:{:02}", s / 60, s % 60);
  return fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

}  // namespace

RunDisplay::RunDisplay(std::string label)
    : label_(std::move(label)),
      terminal_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_log_line_(start_) {}

void RunDisplay::DatasetProgress(int units_done, int units) {
  if (terminal_) {
    fmt::print(stderr, "\r{}: generating the dataset, unit {}/{}   ", label_, units_done, units);
    if (units_done == units) fmt::print(stderr, "\n");
  } else if (units_done == units) {
    fmt::print(stderr, "{}: generated the dataset ({} units)\n", label_, units);
  }
}

void RunDisplay::ModelTraining(const std::string& model, int epoch, int epochs, bool reused) {
  if (reused) {
    fmt::print(stderr, "{}: latent model {}: reusing the trained file\n", label_, model);
  } else if (terminal_) {
    fmt::print(stderr, "\r{}: training latent model {}, epoch {}/{}   ", label_, model, epoch, epochs);
    if (epoch == epochs) fmt::print(stderr, "\n");
  } else if (epoch == epochs) {
    fmt::print(stderr, "{}: trained latent model {} ({} epochs)\n", label_, model, epochs);
  }
}

void RunDisplay::Started(const runner::RunProgress& progress, std::size_t already_finished) {
  start_ = std::chrono::steady_clock::now();
  last_ = progress;
  if (already_finished > 0) fmt::print(stderr, "{}: resuming, {} cells already finished\n", label_, already_finished);
  fmt::print(stderr, "{}: {} cells to run\n", label_, progress.cells);
}

std::string RunDisplay::StatusText(const runner::RunProgress& progress) const {
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  const std::string eta = progress.finished == 0
                              ? "?"
                              : ClockText(elapsed * static_cast<double>(progress.cells - progress.finished) /
                                          static_cast<double>(progress.finished));
  return fmt::format("{}/{} cells, {} failed, {} running, {} elapsed, ETA {}", progress.finished, progress.cells,
                     progress.failed, progress.running, ClockText(elapsed), eta);
}

void RunDisplay::Draw(const runner::RunProgress& progress) {
  const double fraction =
      progress.cells == 0 ? 1.0 : static_cast<double>(progress.finished) / static_cast<double>(progress.cells);
  const int filled = static_cast<int>(fraction * kBarWidth);
  fmt::print(stderr, "\r\033[K{} [{}{}] {}", label_, std::string(filled, '#'), std::string(kBarWidth - filled, ' '),
             StatusText(progress));
  std::fflush(stderr);
  bar_drawn_ = true;
}

void RunDisplay::CellFinished(const runner::CellReport& report, const runner::RunProgress& progress) {
  if (report.status == store::TrialStatus::kFailed) {
    const experiments::RunCell& cell = *report.cell;
    fmt::print(stderr, "{}cell {} ({} {} rep {}) failed: {}\n", terminal_ && bar_drawn_ ? "\r\033[K" : "", cell.index,
               cell.row.label, cell.equalizer, cell.repetition, report.error);
  }
  Tick(progress);
}

void RunDisplay::Tick(const runner::RunProgress& progress) {
  last_ = progress;
  if (terminal_) {
    Draw(progress);
    return;
  }
  const auto now = std::chrono::steady_clock::now();
  if (now - last_log_line_ < kLogInterval) return;
  last_log_line_ = now;
  fmt::print(stderr, "{}: {}\n", label_, StatusText(progress));
}

void RunDisplay::Finish() {
  if (terminal_) {
    Draw(last_);
    fmt::print(stderr, "\n");
  }
}

}  // namespace eqbench::cli
