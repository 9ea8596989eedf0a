#include <fmt/format.h>
#include <unistd.h>

#include <bit>
#include <fstream>
#include <limits>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "encoding.hpp"
#include "eqbench/datasets/dataset.hpp"
#include "eqbench/datasets/input_error.hpp"
#include "eqbench/store/store.hpp"
#include "schema.hpp"
#include "store_impl.hpp"

namespace eqbench::store {

namespace fs = std::filesystem;

namespace {

// How long a connection waits for another one's lock (a reader's checkpoint, `eqbench status`
// reading during a run) before reporting the store busy.
constexpr int kBusyTimeoutMs = 10'000;

constexpr std::string_view kTrialColumns =
    "run_id, session_id, method_label, plugin, options_json, equalizer, evaluator, scoring_evaluator, data_split, "
    "repetition, seed, status, error, fit_time_s, total_time_s, evaluations, started_at, finished_at, "
    "training_windows, plugin_version, plugin_sha256, eqbench_sha256, eqbench_revision, latent_backend_sha256, "
    "option_files_sha256";
// What a store older than version 3 (4) reads in place of the columns it lacks.
constexpr std::string_view kVersion3TrialColumns =
    "training_windows, plugin_version, plugin_sha256, eqbench_sha256, eqbench_revision, latent_backend_sha256";
constexpr std::string_view kVersion3TrialDefaults = "0, '', '', '', '', ''";
constexpr std::string_view kVersion4TrialColumns = "option_files_sha256";
constexpr std::string_view kVersion4TrialDefaults = "'{}'";

// The trial columns to SELECT from a store of `version`, in the order TrialFromRow reads them.
std::string TrialSelectColumns(std::int64_t version) {
  std::string columns(kTrialColumns);
  if (version < 4)
    columns.replace(columns.find(kVersion4TrialColumns), kVersion4TrialColumns.size(), kVersion4TrialDefaults);
  if (version < 3)
    columns.replace(columns.find(kVersion3TrialColumns), kVersion3TrialColumns.size(), kVersion3TrialDefaults);
  return columns;
}

// The option_files_sha256 column: a JSON object of option name -> hex SHA-256.
std::string OptionFilesText(const std::map<std::string, std::string>& files) { return nlohmann::json(files).dump(); }
constexpr std::string_view kWindowColumns =
    "unit, offset, raw_area_mv_ps, equalized_area_mv_ps, improvement_percent, raw_mask_pass, equalized_mask_pass, "
    "params, evaluations, time_us, best_so_far";
// What a store older than version 5 reads in place of the trace.
constexpr std::string_view kVersion5WindowColumns = "best_so_far";
constexpr std::string_view kVersion5WindowDefaults = "x''";

std::string WindowSelectColumns(std::int64_t version) {
  std::string columns(kWindowColumns);
  if (version < 5)
    columns.replace(columns.find(kVersion5WindowColumns), kVersion5WindowColumns.size(), kVersion5WindowDefaults);
  return columns;
}

// "INSERT INTO table (columns) VALUES (?, ...)" with one placeholder per column.
std::string InsertSql(std::string_view table, std::string_view columns) {
  std::string placeholders = "?";
  for (char c : columns)
    if (c == ',') placeholders += ", ?";
  return fmt::format("INSERT INTO {} ({}) VALUES ({})", table, columns, placeholders);
}

constexpr std::string_view kDeploymentColumns =
    "unit, offset, sigma_unc, expected_improvement_percent, draws, scored_draws, cvar05_percent, cvar10_percent, "
    "worst_percent, mean_percent";

const std::string kInsertTrial = InsertSql("trial", kTrialColumns);
const std::string kInsertDeployment = InsertSql("deployment_window", fmt::format("run_id, {}", kDeploymentColumns));
const std::string kInsertWindow = InsertSql("window_result", fmt::format("run_id, {}", kWindowColumns));

bool HasSqliteHeader(const fs::path& path) {
  constexpr std::string_view kMagic("SQLite format 3\0", 16);
  std::ifstream in(path, std::ios::binary);
  std::string header(kMagic.size(), '\0');
  in.read(header.data(), static_cast<std::streamsize>(header.size()));
  // SQLite takes an empty file for a new database.
  return in.gcount() == 0 || header == kMagic;
}

// Refuses, with a clear message, the paths SQLite would report as "unable to open database file".
const fs::path& CheckedStorePath(const fs::path& path, OpenMode mode) {
  const std::string where = path.string();
  std::error_code ignored;
  const fs::file_status status = fs::status(path, ignored);
  const fs::path folder = path.has_parent_path() ? path.parent_path() : fs::path(".");
  const bool writing = mode == OpenMode::kReadWrite;
  if (fs::is_directory(status)) throw InputError(where, "is a folder; the store is a file in it (DIR/results.db)");
  if (fs::exists(status)) {
    if (!fs::is_regular_file(status)) throw InputError(where, "is not a regular file");
    if (!HasSqliteHeader(path)) throw InputError(where, "is not an eqbench result store (not an SQLite database)");
    // WAL mode writes DIR/results.db-wal and -shm beside the file.
    if (writing && (::access(path.c_str(), W_OK) != 0 || ::access(folder.c_str(), W_OK | X_OK) != 0))
      throw InputError(where,
                       fmt::format("cannot write the store: it or its folder {} is not writable", folder.string()));
    return path;
  }
  if (!writing) throw InputError(where, "does not exist");
  if (!fs::is_directory(folder, ignored))
    throw InputError(where, fmt::format("cannot create the store: folder {} does not exist", folder.string()));
  if (::access(folder.c_str(), W_OK | X_OK) != 0)
    throw InputError(where, fmt::format("cannot create the store: folder {} is not writable", folder.string()));
  return path;
}

[[noreturn]] void Unreadable(const detail::Database& db, std::string_view run_id, std::string_view column,
                             std::string_view text) {
  throw InputError(db.path().string(), fmt::format("trial {}: unreadable {} '{}'", run_id, column, text));
}

Timestamp TimestampColumn(const detail::Statement& row, int column, const detail::Database& db, std::string_view run_id,
                          std::string_view name) {
  const std::string text = row.Text(column);
  const std::optional<Timestamp> time = detail::ParseTimestamp(text);
  if (!time) Unreadable(db, run_id, name, text);
  return *time;
}

StoredTrial TrialFromRow(const detail::Statement& row, const detail::Database& db) {
  StoredTrial stored;
  TrialRecord& t = stored.record;
  int column = 0;
  t.run_id = row.Text(column++);
  stored.session_id = row.Int(column++);
  t.method_label = row.Text(column++);
  t.plugin = row.Text(column++);
  t.options_json = row.Text(column++);
  t.equalizer = row.Text(column++);
  t.evaluator = row.Text(column++);
  t.scoring_evaluator = row.Text(column++);
  t.data_split = row.Text(column++);
  t.repetition = static_cast<int>(row.Int(column++));
  t.seed = std::bit_cast<std::uint64_t>(row.Int(column++));
  const std::string status = row.Text(column++);
  const std::optional<TrialStatus> parsed_status = detail::ParseTrialStatus(status);
  if (!parsed_status) Unreadable(db, t.run_id, "status", status);
  t.status = *parsed_status;
  t.error = row.Text(column++);
  t.fit_time_s = row.Real(column++);
  t.total_time_s = row.Real(column++);
  t.evaluations = row.Int(column++);
  t.started_at = TimestampColumn(row, column++, db, t.run_id, "started_at");
  if (!row.IsNull(column)) t.finished_at = TimestampColumn(row, column, db, t.run_id, "finished_at");
  ++column;
  t.training_windows = row.Int(column++);
  t.code.plugin_version = row.Text(column++);
  t.code.plugin_sha256 = row.Text(column++);
  t.code.eqbench_sha256 = row.Text(column++);
  t.code.eqbench_revision = row.Text(column++);
  t.code.latent_backend_sha256 = row.Text(column++);
  const std::string option_files = row.Text(column++);
  const nlohmann::json files = nlohmann::json::parse(option_files, nullptr, /*allow_exceptions=*/false);
  if (!files.is_object()) Unreadable(db, t.run_id, "option_files_sha256", option_files);
  for (const auto& [name, sha256] : files.items()) {
    if (!sha256.is_string()) Unreadable(db, t.run_id, "option_files_sha256", option_files);
    t.code.option_files_sha256.emplace(name, sha256.get<std::string>());
  }
  return stored;
}

// A cell as StartTrial records it.
TrialRecord InFlight(TrialRecord cell) {
  cell.status = TrialStatus::kIncomplete;
  cell.finished_at.reset();
  return cell;
}

[[noreturn]] void ThrowInvalid(const fs::path& path, std::string_view what, const std::string& problem) {
  throw std::invalid_argument(fmt::format("{}: {}: {}", path.string(), what, problem));
}

}  // namespace

Store::Impl::Impl(const fs::path& path, OpenMode mode)
    : db(CheckedStorePath(path, mode),
         // NOMUTEX: a Store is used by one thread at a time, so SQLite's per-call locking is waste.
         SQLITE_OPEN_NOMUTEX |
             (mode == OpenMode::kReadOnly ? SQLITE_OPEN_READONLY : SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE),
         kBusyTimeoutMs),
      mode(mode) {
  detail::PrepareSchema(db, mode);
  version = detail::SchemaVersion(db);
  db.Execute("PRAGMA foreign_keys = ON");
  // Under WAL, NORMAL syncs at checkpoints only: a process crash loses nothing committed; a power
  // loss may lose the last trials (rerun on resume) but never corrupts the file. docs/store.md.
  // The writer's 32 MiB page cache keeps the b-tree pages a trial's inserts walk through.
  if (mode == OpenMode::kReadWrite) db.Execute("PRAGMA synchronous = NORMAL; PRAGMA cache_size = -32768");
}

void Store::Impl::RequireWritable(std::string_view operation) const {
  if (mode == OpenMode::kReadOnly)
    throw std::logic_error(fmt::format("{}: {} on a store opened read-only", db.path().string(), operation));
}

std::int64_t Store::Impl::CurrentSession(std::string_view operation) const {
  RequireWritable(operation);
  if (!session_id) throw std::logic_error(fmt::format("{}: {} before BeginRun", db.path().string(), operation));
  return *session_id;
}

void Store::Impl::InsertRun(const RunRecord& run) {
  db.Cached(
        "INSERT INTO run (id, experiment_name, experiment_text, experiment_sha256, created_at) "
        "VALUES (1, ?, ?, ?, ?)")
      .Bind(run.experiment_name, run.experiment_text, run.experiment_sha256, detail::FormatTimestamp(run.created_at))
      .Run();
}

void Store::Impl::InsertExperimentVersion(const ExperimentVersion& version) {
  db.Cached(
        "INSERT INTO experiment_version (experiment_sha256, experiment_text) VALUES (?, ?) "
        "ON CONFLICT (experiment_sha256) DO NOTHING")
      .Bind(version.experiment_sha256, version.experiment_text)
      .Run();
}

std::int64_t Store::Impl::InsertSession(Timestamp started_at, std::string_view experiment_sha256) {
  const std::string started = detail::FormatTimestamp(started_at);
  detail::Statement& insert =
      db.Cached("INSERT INTO session (started_at, experiment_sha256) VALUES (?, ?) RETURNING session_id")
          .Bind(started, experiment_sha256);
  std::int64_t id = 0;
  while (insert.Step()) id = insert.Int(0);
  return id;
}

void Store::Impl::InsertProvenance(std::int64_t session, const std::map<std::string, std::string>& entries) {
  detail::Statement& insert = db.Cached(
      "INSERT INTO provenance (session_id, key, value) VALUES (?, ?, ?) "
      "ON CONFLICT (session_id, key) DO UPDATE SET value = excluded.value");
  for (const auto& [key, value] : entries) insert.Bind(session, key, value).Run();
}

void Store::Impl::ReplaceTrial(const TrialRecord& trial, std::int64_t session, std::span<const WindowRecord> windows,
                               std::span<const CurvePoint> curve, std::span<const DeploymentRecord> deployment,
                               bool replace_finished) {
  const fs::path& path = db.path();
  std::string problem;
  if (!trial.IsValid(&problem)) ThrowInvalid(path, "trial " + trial.run_id, problem);
  detail::Transaction transaction(db);
  if (const std::optional<StoredTrial> existing = ReadTrial(trial.run_id)) {
    if (existing->record.status != TrialStatus::kIncomplete && !replace_finished)
      throw std::logic_error(fmt::format("{}: trial {} has already finished ({}); a resume skips finished trials",
                                         path.string(), trial.run_id, ToString(existing->record.status)));
    db.Cached("DELETE FROM trial WHERE run_id = ?").Bind(trial.run_id).Run();  // cascades to its rows
  }
  const std::optional<std::string> finished_at =
      trial.finished_at ? std::optional(detail::FormatTimestamp(*trial.finished_at)) : std::nullopt;
  db.Cached(kInsertTrial)
      .Bind(trial.run_id, session, trial.method_label, trial.plugin, *detail::CanonicalJsonObject(trial.options_json),
            trial.equalizer, trial.evaluator, trial.scoring_evaluator, trial.data_split, trial.repetition,
            std::bit_cast<std::int64_t>(trial.seed), ToString(trial.status), trial.error, trial.fit_time_s,
            trial.total_time_s, trial.evaluations, detail::FormatTimestamp(trial.started_at), finished_at,
            trial.training_windows, trial.code.plugin_version, trial.code.plugin_sha256, trial.code.eqbench_sha256,
            trial.code.eqbench_revision, trial.code.latent_backend_sha256,
            OptionFilesText(trial.code.option_files_sha256))
      .Run();

  detail::Statement& insert_window = db.Cached(kInsertWindow);
  for (const WindowRecord& w : windows) {
    if (!w.IsValid(&problem))
      ThrowInvalid(path, fmt::format("trial {}: window (unit {}, offset {})", trial.run_id, w.unit, w.offset), problem);
    insert_window
        .Bind(trial.run_id, w.unit, w.offset, w.raw_area_mv_ps, w.equalized_area_mv_ps, w.improvement_percent,
              w.raw_mask_pass, w.equalized_mask_pass, w.params, w.evaluations, w.time_us,
              detail::TraceToDoubles(w.best_so_far))
        .Run();
  }
  detail::Statement& insert_point =
      db.Cached("INSERT INTO training_curve (run_id, metric, step, value) VALUES (?, ?, ?, ?)");
  for (const CurvePoint& point : curve) {
    if (!point.IsValid(&problem))
      ThrowInvalid(path, fmt::format("trial {}: training curve step {}", trial.run_id, point.step), problem);
    insert_point.Bind(trial.run_id, point.metric, point.step, point.value).Run();  // NaN is stored as NULL
  }
  if (!deployment.empty()) {
    detail::Statement& insert_deployment = db.Cached(kInsertDeployment);
    for (const DeploymentRecord& d : deployment) {
      if (!d.IsValid(&problem))
        ThrowInvalid(path, fmt::format("trial {}: deployment (unit {}, offset {})", trial.run_id, d.unit, d.offset),
                     problem);
      insert_deployment
          .Bind(trial.run_id, d.unit, d.offset, d.sigma_unc, d.expected_improvement_percent, d.draws, d.scored_draws,
                d.cvar05_percent, d.cvar10_percent, d.worst_percent, d.mean_percent)
          .Run();
    }
  }
  transaction.Commit();
}

std::optional<RunRecord> Store::Impl::ReadRun() {
  detail::Statement& query =
      db.Cached("SELECT experiment_name, experiment_text, experiment_sha256, created_at FROM run").Bind();
  std::optional<RunRecord> run;
  while (query.Step()) {
    const std::string created_at = query.Text(3);
    const std::optional<Timestamp> time = detail::ParseTimestamp(created_at);
    if (!time) throw InputError(db.path().string(), fmt::format("run: unreadable created_at '{}'", created_at));
    run = RunRecord{query.Text(0), query.Text(1), query.Text(2), *time};
  }
  return run;
}

std::vector<ExperimentVersion> Store::Impl::ReadExperimentVersions() {
  // A store older than version 3 ran the one text of its run row.
  detail::Statement& query =
      db.Cached(version < 3 ? "SELECT experiment_sha256, experiment_text FROM run"
                            : "SELECT v.experiment_sha256, v.experiment_text FROM experiment_version v LEFT JOIN "
                              "session s USING (experiment_sha256) GROUP BY v.experiment_sha256 "
                              "ORDER BY min(s.session_id) NULLS LAST, v.experiment_sha256")
          .Bind();
  std::vector<ExperimentVersion> versions;
  while (query.Step()) versions.push_back({query.Text(0), query.Text(1)});
  return versions;
}

std::vector<SessionRecord> Store::Impl::ReadSessions() {
  std::map<std::int64_t, SessionRecord> sessions;
  detail::Statement& query =
      db.Cached(version < 3 ? "SELECT session_id, started_at, (SELECT experiment_sha256 FROM run) FROM session"
                            : "SELECT session_id, started_at, experiment_sha256 FROM session")
          .Bind();
  while (query.Step()) {
    const std::string started_at = query.Text(1);
    const std::optional<Timestamp> time = detail::ParseTimestamp(started_at);
    if (!time) throw InputError(db.path().string(), fmt::format("session: unreadable started_at '{}'", started_at));
    sessions[query.Int(0)] = {query.Int(0), *time, query.IsNull(2) ? std::string() : query.Text(2), {}};
  }
  detail::Statement& entries = db.Cached("SELECT session_id, key, value FROM provenance").Bind();
  while (entries.Step()) sessions[entries.Int(0)].provenance[entries.Text(1)] = entries.Text(2);
  std::vector<SessionRecord> ordered;
  for (auto& [id, session] : sessions) ordered.push_back(std::move(session));
  return ordered;
}

std::vector<StoredTrial> Store::Impl::ReadTrials() {
  std::vector<StoredTrial> trials;
  detail::Statement& query =
      db.Cached(fmt::format("SELECT {} FROM trial ORDER BY run_id", TrialSelectColumns(version))).Bind();
  while (query.Step()) trials.push_back(TrialFromRow(query, db));
  return trials;
}

std::optional<StoredTrial> Store::Impl::ReadTrial(std::string_view run_id) {
  detail::Statement& query =
      db.Cached(fmt::format("SELECT {} FROM trial WHERE run_id = ?", TrialSelectColumns(version))).Bind(run_id);
  std::optional<StoredTrial> trial;
  while (query.Step()) trial = TrialFromRow(query, db);
  return trial;
}

std::vector<WindowRecord> Store::Impl::ReadWindows(std::string_view run_id) {
  std::vector<WindowRecord> windows;
  detail::Statement& query =
      db.Cached(fmt::format("SELECT {} FROM window_result WHERE run_id = ? ORDER BY unit, offset",
                            WindowSelectColumns(version)))
          .Bind(run_id);
  while (query.Step()) {
    WindowRecord w;
    w.unit = static_cast<int>(query.Int(0));
    w.offset = query.Int(1);
    w.raw_area_mv_ps = query.Real(2);
    w.equalized_area_mv_ps = query.Real(3);
    if (!query.IsNull(4)) w.improvement_percent = query.Real(4);
    w.raw_mask_pass = query.Int(5) != 0;
    w.equalized_mask_pass = query.Int(6) != 0;
    std::optional<std::vector<double>> values = detail::DoublesFromBlob(query.Blob(7));
    if (!values) Unreadable(db, run_id, "params", fmt::format("BLOB of {} bytes", query.Blob(7).size()));
    w.params = std::move(*values);
    w.evaluations = query.Int(8);
    w.time_us = query.Real(9);
    std::optional<std::vector<TracePoint>> trace = detail::TraceFromBlob(query.Blob(10));
    if (!trace) Unreadable(db, run_id, "best_so_far", fmt::format("BLOB of {} bytes", query.Blob(10).size()));
    w.best_so_far = std::move(*trace);
    windows.push_back(std::move(w));
  }
  return windows;
}

std::vector<CurvePoint> Store::Impl::ReadCurve(std::string_view run_id) {
  std::vector<CurvePoint> curve;
  detail::Statement& query =
      db.Cached("SELECT step, metric, value FROM training_curve WHERE run_id = ? ORDER BY metric, step").Bind(run_id);
  while (query.Step())
    curve.push_back(
        {query.Int(0), query.Text(1), query.IsNull(2) ? std::numeric_limits<double>::quiet_NaN() : query.Real(2)});
  return curve;
}

std::vector<DeploymentRecord> Store::Impl::ReadDeployment(std::string_view run_id) {
  std::vector<DeploymentRecord> rows;
  if (version < 2) return rows;
  detail::Statement& query =
      db.Cached(
            fmt::format("SELECT {} FROM deployment_window WHERE run_id = ? ORDER BY unit, offset", kDeploymentColumns))
          .Bind(run_id);
  auto optional = [&](int column) { return query.IsNull(column) ? std::nullopt : std::optional(query.Real(column)); };
  while (query.Step())
    rows.push_back({.unit = static_cast<int>(query.Int(0)),
                    .offset = query.Int(1),
                    .sigma_unc = query.Real(2),
                    .expected_improvement_percent = optional(3),
                    .draws = query.Int(4),
                    .scored_draws = query.Int(5),
                    .cvar05_percent = optional(6),
                    .cvar10_percent = optional(7),
                    .worst_percent = optional(8),
                    .mean_percent = optional(9)});
  return rows;
}

Store::Store(std::unique_ptr<Impl> impl) : impl_(std::move(impl)) {}
Store::Store(Store&&) noexcept = default;
Store& Store::operator=(Store&&) noexcept = default;
Store::~Store() = default;

Store Store::Open(const fs::path& path, OpenMode mode) { return Store(std::make_unique<Impl>(path, mode)); }

const fs::path& Store::path() const { return impl_->db.path(); }

RunRecord Store::BeginRun(std::string_view experiment_name, std::string_view experiment_text) {
  impl_->RequireWritable("BeginRun");
  const std::string sha256 = Sha256OfBytes(std::as_bytes(std::span(experiment_text.data(), experiment_text.size())));
  detail::Transaction transaction(impl_->db);
  std::optional<RunRecord> run = impl_->ReadRun();
  if (!run) {
    run = RunRecord{std::string(experiment_name), std::string(experiment_text), sha256, Now()};
    impl_->InsertRun(*run);
  } else if (run->experiment_name != experiment_name) {
    throw InputError(path().string(), fmt::format("holds experiment '{}', not '{}'; use another output folder",
                                                  run->experiment_name, experiment_name));
  } else if (run->experiment_sha256 != sha256) {
    // An edited file of the same experiment: its text becomes the current one (cells are keyed by
    // run_id, so the unchanged ones are reused and the others stay in the store).
    run->experiment_text = experiment_text;
    run->experiment_sha256 = sha256;
    impl_->db.Cached("UPDATE run SET experiment_text = ?, experiment_sha256 = ?")
        .Bind(run->experiment_text, run->experiment_sha256)
        .Run();
  }
  impl_->InsertExperimentVersion({sha256, std::string(experiment_text)});
  const std::int64_t session = impl_->InsertSession(Now(), sha256);
  transaction.Commit();
  impl_->session_id = session;
  return *run;
}

void Store::RecordProvenance(const std::map<std::string, std::string>& entries) {
  const std::int64_t session = impl_->CurrentSession("RecordProvenance");
  detail::Transaction transaction(impl_->db);
  impl_->InsertProvenance(session, entries);
  transaction.Commit();
}

void Store::StartTrial(const TrialRecord& cell) {
  impl_->ReplaceTrial(InFlight(cell), impl_->CurrentSession("StartTrial"), {}, {}, {});
}

void Store::RestartTrial(const TrialRecord& cell) {
  impl_->ReplaceTrial(InFlight(cell), impl_->CurrentSession("RestartTrial"), {}, {}, {}, /*replace_finished=*/true);
}

void Store::WriteTrial(const TrialRecord& trial, std::span<const WindowRecord> windows,
                       std::span<const CurvePoint> curve, std::span<const DeploymentRecord> deployment) {
  impl_->ReplaceTrial(trial, impl_->CurrentSession("WriteTrial"), windows, curve, deployment);
}

void Store::MarkIncomplete(std::string_view run_id, std::string_view reason) {
  impl_->RequireWritable("MarkIncomplete");
  detail::Transaction transaction(impl_->db);
  const std::optional<StoredTrial> trial = impl_->ReadTrial(run_id);
  if (!trial)
    throw std::invalid_argument(fmt::format("{}: MarkIncomplete: trial {} was never started", path().string(), run_id));
  if (trial->record.status == TrialStatus::kIncomplete)
    impl_->db.Cached("UPDATE trial SET error = ?, finished_at = ? WHERE run_id = ?")
        .Bind(reason, detail::FormatTimestamp(Now()), run_id)
        .Run();
  transaction.Commit();
}

std::optional<RunRecord> Store::Run() const { return impl_->ReadRun(); }
std::vector<ExperimentVersion> Store::ExperimentVersions() const { return impl_->ReadExperimentVersions(); }
std::vector<SessionRecord> Store::Sessions() const { return impl_->ReadSessions(); }

std::set<std::string> Store::FinishedRunIds() const {
  std::set<std::string> finished;
  detail::Statement& query = impl_->db.Cached("SELECT run_id FROM trial WHERE status IN ('ok', 'failed')").Bind();
  while (query.Step()) finished.insert(query.Text(0));
  return finished;
}

std::vector<TrialRecord> Store::Trials() const {
  std::vector<TrialRecord> trials;
  for (StoredTrial& stored : impl_->ReadTrials()) trials.push_back(std::move(stored.record));
  return trials;
}

std::vector<WindowRecord> Store::WindowResults(std::string_view run_id) const { return impl_->ReadWindows(run_id); }
std::vector<CurvePoint> Store::TrainingCurve(std::string_view run_id) const { return impl_->ReadCurve(run_id); }
std::vector<DeploymentRecord> Store::Deployment(std::string_view run_id) const { return impl_->ReadDeployment(run_id); }

}  // namespace eqbench::store
