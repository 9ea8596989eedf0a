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
  started_at TEXT NOT NULL,
  experiment_sha256 TEXT NOT NULL DEFAULT ''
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
  finished_at TEXT,
  training_windows INTEGER NOT NULL DEFAULT 0,
  plugin_version TEXT NOT NULL DEFAULT '',
  plugin_sha256 TEXT NOT NULL DEFAULT '',
  eqbench_sha256 TEXT NOT NULL DEFAULT '',
  eqbench_revision TEXT NOT NULL DEFAULT '',
  latent_backend_sha256 TEXT NOT NULL DEFAULT '',
  option_files_sha256 TEXT NOT NULL DEFAULT '{}'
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
  best_so_far BLOB NOT NULL DEFAULT x'',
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
) WITHOUT ROWID;
)sql"
                                     // Version 3 (with the columns of kVersion3Columns): every text of the experiment
                                     // the store has run (a migrated store: its one text).
                                     R"sql(CREATE TABLE experiment_version (
  experiment_sha256 TEXT PRIMARY KEY,
  experiment_text TEXT NOT NULL
) WITHOUT ROWID;
INSERT INTO experiment_version SELECT experiment_sha256, experiment_text FROM run;)sql";
// Where the tables a version-1 (version-2) store lacks begin.
constexpr std::size_t kVersion2Start = std::string_view(kTables).find("CREATE TABLE deployment_window");
constexpr std::size_t kVersion3Start = std::string_view(kTables).find("CREATE TABLE experiment_version");

// Version 2 -> 3: the code identity and training windows of every trial (empty and 0 for the
// trials of older files), the experiment version of every session, and the experiment texts.
constexpr std::string_view kVersion3Columns =
    R"sql(ALTER TABLE trial ADD COLUMN training_windows INTEGER NOT NULL DEFAULT 0;
ALTER TABLE trial ADD COLUMN plugin_version TEXT NOT NULL DEFAULT '';
ALTER TABLE trial ADD COLUMN plugin_sha256 TEXT NOT NULL DEFAULT '';
ALTER TABLE trial ADD COLUMN eqbench_sha256 TEXT NOT NULL DEFAULT '';
ALTER TABLE trial ADD COLUMN eqbench_revision TEXT NOT NULL DEFAULT '';
ALTER TABLE trial ADD COLUMN latent_backend_sha256 TEXT NOT NULL DEFAULT '';
ALTER TABLE session ADD COLUMN experiment_sha256 TEXT NOT NULL DEFAULT '';
UPDATE session SET experiment_sha256 = coalesce((SELECT experiment_sha256 FROM run), '');
)sql";

// Version 3 -> 4: the SHA-256s of every trial's option files (none for the trials of older files).
constexpr std::string_view kVersion4Columns =
    R"sql(ALTER TABLE trial ADD COLUMN option_files_sha256 TEXT NOT NULL DEFAULT '{}';
)sql";

// Version 4 -> 5: the best-so-far trace of every window (none for the windows of older files).
constexpr std::string_view kVersion5Columns =
    R"sql(ALTER TABLE window_result ADD COLUMN best_so_far BLOB NOT NULL DEFAULT x'';
)sql";

std::int64_t QueryInt(Database& db, std::string_view sql) {
  Statement& query = db.Cached(sql).Bind();
  std::int64_t value = 0;
  while (query.Step()) value = query.Int(0);
  return value;
}

// Version 1, 2, 3 or 4 -> 5, in one transaction. A file opened read-only is not changed: it reads as
// having no deployment rows (version 1), trials without code identity (before 3), without option
// files (before 4) and windows without a best-so-far trace (before 5) (SchemaVersion).
void MigrateToCurrent(Database& db, std::int64_t version) {
  Transaction transaction(db);
  if (version < 2) db.Execute(kTables.substr(kVersion2Start, kVersion3Start - kVersion2Start));
  if (version < 3) {
    db.Execute(kVersion3Columns);
    db.Execute(kTables.substr(kVersion3Start));
  }
  if (version < 4) db.Execute(kVersion4Columns);
  db.Execute(kVersion5Columns);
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
    throw InputError(
        where, fmt::format("cannot switch to WAL mode (journal mode stays '{}'); use a local disk", journal_mode));
  if (empty) CreateTables(db);
  if (migrate) MigrateToCurrent(db, version);
}

std::int64_t SchemaVersion(Database& db) { return QueryInt(db, "PRAGMA user_version"); }

}  // namespace eqbench::store::detail
