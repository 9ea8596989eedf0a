#include "progress.hpp"

#include <unistd.h>

#include <cstdio>

#include <fmt/format.h>

namespace eqbench::cli {

namespace {
constexpr int kBarWidth = 30;
constexpr auto kRedrawInterval = std::chrono::milliseconds(100);

std::string FormatSeconds(double s) {
  if (s < 10) return fmt::format("{:.1f}s", s);
  if (s < 60) return fmt::format("{:.0f}s", s);
  return fmt::format("{}m{:02}s", static_cast<int>(s) / 60, static_cast<int>(s) % 60);
}
}  // namespace

Progress::Progress(std::string label, std::size_t total)
    : label_(std::move(label)),
      total_(total),
      terminal_(isatty(fileno(stderr)) != 0),
      start_(std::chrono::steady_clock::now()),
      last_draw_(start_ - kRedrawInterval) {}

Progress::~Progress() {
  // An exception unwinding past an unfinished bar: end the terminal line so the error is readable.
  if (terminal_ && !finished_) std::fputc('\n', stderr);
}

void Progress::Update(std::size_t done) {
  if (!terminal_) return;
  const auto now = std::chrono::steady_clock::now();
  if (now - last_draw_ < kRedrawInterval && done < total_) return;
  last_draw_ = now;
  const double fraction = total_ == 0 ? 0.0 : static_cast<double>(done) / static_cast<double>(total_);
  const int filled = static_cast<int>(fraction * kBarWidth);
  const double elapsed = std::chrono::duration<double>(now - start_).count();
  const std::string eta = done == 0 ? "?" : FormatSeconds(elapsed * (1.0 - fraction) / fraction);
  fmt::print(stderr, "\r{} [{}{}] {:3.0f}% ({}/{}) ETA {}   ", label_, std::string(filled, '#'),
             std::string(kBarWidth - filled, ' '), 100.0 * fraction, done, total_, eta);
  std::fflush(stderr);
}

void Progress::Finish() {
  if (finished_) return;
  finished_ = true;
  if (!terminal_) return;  // quiet in logs: the command's own output says what it did
  Update(total_);
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start_).count();
  fmt::print(stderr, "\n{}: done in {}\n", label_, FormatSeconds(elapsed));
}

}  // namespace eqbench::cli
