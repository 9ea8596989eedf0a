// Store::Impl: the connection and the row-level operations shared by Store's methods and Merge.
#pragma once

#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <span>
#include <string>
#include <string_view>
#include <vector>

#include "eqbench/store/store.hpp"
#include "sqlite.hpp"

namespace eqbench::store {

// A trial row with the session that wrote it (merging carries sessions over with their trials).
struct StoredTrial {
  TrialRecord record;
  std::int64_t session_id = 0;
};

struct Store::Impl {
  Impl(const std::filesystem::path& path, OpenMode mode);

  // Throw std::logic_error when the store is read-only / no session was started.
  void RequireWritable(std::string_view operation) const;
  std::int64_t CurrentSession(std::string_view operation) const;

  void InsertRun(const RunRecord& run);
  // Adds `version` to the experiment texts unless the store has it already.
  void InsertExperimentVersion(const ExperimentVersion& version);
  std::int64_t InsertSession(Timestamp started_at, std::string_view experiment_sha256);
  void InsertProvenance(std::int64_t session_id, const std::map<std::string, std::string>& entries);
  // Stores `trial` as written by `session_id`, with its windows and curve, in one transaction;
  // replaces an incomplete record of the same run_id and refuses a finished one unless
  // `replace_finished`.
  void ReplaceTrial(const TrialRecord& trial, std::int64_t session_id, std::span<const WindowRecord> windows,
                    std::span<const CurvePoint> curve, std::span<const DeploymentRecord> deployment,
                    bool replace_finished = false);

  std::optional<RunRecord> ReadRun();
  std::vector<ExperimentVersion> ReadExperimentVersions();
  std::vector<SessionRecord> ReadSessions();
  std::vector<StoredTrial> ReadTrials();
  std::optional<StoredTrial> ReadTrial(std::string_view run_id);
  std::vector<WindowRecord> ReadWindows(std::string_view run_id);
  std::vector<CurvePoint> ReadCurve(std::string_view run_id);
  std::vector<DeploymentRecord> ReadDeployment(std::string_view run_id);

  detail::Database db;
  OpenMode mode;
  std::int64_t version = kSchemaVersion;   // lower: an older store opened read-only
  std::optional<std::int64_t> session_id;  // set by BeginRun
};

}  // namespace eqbench::store
