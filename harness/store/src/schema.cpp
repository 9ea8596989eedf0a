#include "schema.hpp"

#include <fmt/format.h>

#include <string>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::store::detail {

namespace {

// Written to the file header's application_id ("EQBS"): tells an eqbench store from any other
// SQLite database.
constexpr std::int64_t kApplicationId = 0x45514253;

// docs/store.md describes every column. Times are ISO 8601 UTC text; booleans 0/1.
constexpr std::string_view kTables = R"sql(CREATE TABLE run (
  id INTEGER PRIMARY KEY CHECK (id = 1),
  experiment_name TEXT NOT NULL,
  experiment_text TEXT NOT NULL,
  experiment_sha256 TEXT NOT NULL,
  created_at TEXT NOT NULL
);
CREATE TABLE session (
  session_id INTEGER PRIMARY KEY,
  started_at TEXT NOT NULL
);
CREATE TABLE provenance (
  session_id INTEGER NOT NULL REFERENCES session (session_id),
  key TEXT NOT NULL,
  value TEXT NOT NULL,
  PRIMARY KEY (session_id, key)
) WITHOUT ROWID;
CREATE TABLE trial (
  run_id TEXT PRIMARY KEY,
  session_id INTEGER NOT NULL REFERENCES session (session_id),
  method_label TEXT NOT NULL,
  plugin TEXT NOT NULL,
  options_json TEXT NOT NULL,
  equalizer TEXT NOT NULL,
  evaluator TEXT NOT NULL,
  scoring_evaluator TEXT NOT NULL,
  data_split TEXT NOT NULL,
  repetition INTEGER NOT NULL,
  seed INTEGER NOT NULL,
  status TEXT NOT NULL CHECK (status IN ('ok', 'failed', 'incomplete')),
  error TEXT NOT NULL,
  fit_time_s REAL NOT NULL,
  total_time_s REAL NOT NULL,
  evaluations INTEGER NOT NULL,
  started_at TEXT NOT NULL,
  finished_at TEXT
) WITHOUT ROWID;
CREATE INDEX trial_by_session ON trial (session_id);
CREATE TABLE window_result (
  run_id TEXT NOT NULL REFERENCES trial (run_id) ON DELETE CASCADE,
  unit INTEGER NOT NULL,
  offset INTEGER NOT NULL,
  raw_area_mv_ps REAL NOT NULL,
  equalized_area_mv_ps REAL NOT NULL,
  improvement_percent REAL,
  raw_mask_pass INTEGER NOT NULL CHECK (raw_mask_pass IN (0, 1)),
  equalized_mask_pass INTEGER NOT NULL CHECK (equalized_mask_pass IN (0, 1)),
  params BLOB NOT NULL,
  evaluations INTEGER NOT NULL,
  time_us REAL NOT NULL,
  PRIMARY KEY (run_id, unit, offset)
) WITHOUT ROWID;
CREATE TABLE training_curve (
  run_id TEXT NOT NULL REFERENCES trial (run_id) ON DELETE CASCADE,
  metric TEXT NOT NULL,
  step INTEGER NOT NULL,
  value REAL,
  PRIMARY KEY (run_id, metric, step)
) WITHOUT ROWID;
)sql"
    // Version 2. Also what MigrateToCurrent adds to a version-1 file.
    R"sql(CREATE TABLE deployment_window (
  run_id TEXT NOT NULL REFERENCES trial (run_id) ON DELETE CASCADE,
  unit INTEGER NOT NULL,
  offset INTEGER NOT NULL,
  sigma_unc REAL NOT NULL,
  expected_improvement_percent REAL,
  draws INTEGER NOT NULL,
  scored_draws INTEGER NOT NULL,
  cvar05_percent REAL,
  cvar10_percent REAL,
  worst_percent REAL,
  mean_percent REAL,
  PRIMARY KEY (run_id, unit, offset)
) WITHOUT ROWID;)sql";
// The tables a version-1 store lacks.
constexpr std::size_t kVersion2Start = std::string_view(kTables).find("CREATE TABLE deployment_window");

std::int64_t QueryInt(Database& db, std::string_view sql) {
  Statement& query = db.Cached(sql).Bind();
  std::int64_t value = 0;
  while (query.Step()) value = query.Int(0);
  return value;
}

// Version 1 -> 2: add the deployment table. A file opened read-only is not changed: it reads as
// having no deployment rows (HasDeploymentTable).
void MigrateToCurrent(Database& db) {
  Transaction transaction(db);
  db.Execute(kTables.substr(kVersion2Start));
  db.Execute(fmt::format("PRAGMA user_version = {};", kSchemaVersion));
  transaction.Commit();
}

void CreateTables(Database& db) {
  Transaction transaction(db);
  db.Execute(kTables);
  db.Execute(fmt::format("PRAGMA application_id = {}; PRAGMA user_version = {};", kApplicationId, kSchemaVersion));
  transaction.Commit();
}

}  // namespace

void PrepareSchema(Database& db, OpenMode mode) {
  const std::int64_t application_id = QueryInt(db, "PRAGMA application_id");
  const std::int64_t version = QueryInt(db, "PRAGMA user_version");
  const std::int64_t objects = QueryInt(db, "SELECT count(*) FROM sqlite_schema");
  const std::string where = db.path().string();
  const bool empty = application_id == 0 && version == 0 && objects == 0;
  if (!empty && application_id != kApplicationId)
    throw InputError(where, "is an SQLite database but not an eqbench result store");
  if (empty && mode == OpenMode::kReadOnly) throw InputError(where, "is empty, not an eqbench result store");
  // Older versions this build migrates (or reads as they are, read-only).
  constexpr std::int64_t kOldestReadable = 1;
  const bool migrate = !empty && version >= kOldestReadable && version < kSchemaVersion;
  if (!empty && version != kSchemaVersion && !migrate)
    throw InputError(where, fmt::format("store schema version {}, but this eqbench reads version {} (written by {} "
                                        "eqbench; use a matching build or a new --out folder)",
                                        version, kSchemaVersion, version > kSchemaVersion ? "a newer" : "an older"));
  if (mode == OpenMode::kReadOnly) return;

  // Page size and WAL are properties of the file, set before the first table. 16 KiB pages: a
  // trial's ~300 window rows take a few pages, so its commit writes few WAL frames (each frame
  // is a system call; with 4 KiB pages they were a quarter of the time per window). WAL needs
  // shared memory, which some network file systems lack.
  if (empty) db.Execute("PRAGMA page_size = 16384");
  Statement& journal = db.Cached("PRAGMA journal_mode = WAL").Bind();
  std::string journal_mode;
  while (journal.Step()) journal_mode = journal.Text(0);
  if (journal_mode != "wal")
    throw InputError(where, fmt::format("cannot switch to WAL mode (journal mode stays '{}'); use a local disk",
                                        journal_mode));
  if (empty) CreateTables(db);
  if (migrate) MigrateToCurrent(db);
}

bool HasDeploymentTable(Database& db) {
  return QueryInt(db, "SELECT count(*) FROM sqlite_schema WHERE type = 'table' AND name = 'deployment_window'") > 0;
}

}  // namespace eqbench::store::detail
