// What `eqbench run` shows while it runs: on a terminal a live bar with cells done, failures and
// an ETA; in a log one status line every few seconds. Failed cells get a line of their own.
#pragma once

#include <chrono>
#include <string>

#include "eqbench/runner/runner.hpp"

namespace eqbench::cli {

class RunDisplay final : public runner::RunObserver {
 public:
  // Writes to stderr; `label` names the run ("smoke, shard 1/2").
  explicit RunDisplay(std::string label);

  void DatasetProgress(int units_done, int units) override;
  void ModelTraining(const std::string& model, int epoch, int epochs, bool reused) override;
  void Started(const runner::RunProgress& progress, std::size_t already_finished) override;
  void CellFinished(const runner::CellReport& report, const runner::RunProgress& progress) override;
  void Tick(const runner::RunProgress& progress) override;
  // Draws the last state and ends the bar's line.
  void Finish();

 private:
  std::string StatusText(const runner::RunProgress& progress) const;
  void Draw(const runner::RunProgress& progress);

  std::string label_;
  bool terminal_;
  bool bar_drawn_ = false;
  runner::RunProgress last_;
  std::chrono::steady_clock::time_point start_;
  std::chrono::steady_clock::time_point last_log_line_;
};

}  // namespace eqbench::cli
