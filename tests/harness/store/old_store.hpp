// Test helper: turns a store written by this build into one of an older schema version, with
// SQLite directly, as the older build wrote it (the later columns and tables removed).
#pragma once

#include <gtest/gtest.h>
#include <sqlite3.h>

#include <filesystem>
#include <string>

namespace eqbench::store::testing {

inline void ExecSql(const std::filesystem::path& file, const std::string& sql) {
  sqlite3* db = nullptr;
  ASSERT_EQ(sqlite3_open(file.c_str(), &db), SQLITE_OK);
  char* message = nullptr;
  const int rc = sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message);
  const std::string error = message != nullptr ? message : "";
  sqlite3_free(message);
  sqlite3_close(db);
  ASSERT_EQ(rc, SQLITE_OK) << error;
}

// The file's PRAGMA user_version.
inline int UserVersion(const std::filesystem::path& file) {
  sqlite3* db = nullptr;
  EXPECT_EQ(sqlite3_open_v2(file.c_str(), &db, SQLITE_OPEN_READONLY, nullptr), SQLITE_OK);
  sqlite3_stmt* statement = nullptr;
  sqlite3_prepare_v2(db, "PRAGMA user_version", -1, &statement, nullptr);
  const int version = sqlite3_step(statement) == SQLITE_ROW ? sqlite3_column_int(statement, 0) : -1;
  sqlite3_finalize(statement);
  sqlite3_close(db);
  return version;
}

// `version` 1 to 4: version 4 had no best-so-far trace per window; version 3 also no option files;
// version 2 also no code identity, training windows, session experiment or experiment_version
// table; version 1 also no deployment_window table.
inline void MakeOldStore(const std::filesystem::path& file, int version) {
  std::string sql = "ALTER TABLE window_result DROP COLUMN best_so_far;";
  if (version < 4) sql += "ALTER TABLE trial DROP COLUMN option_files_sha256;";
  if (version < 3) sql += "DROP TABLE experiment_version; ALTER TABLE session DROP COLUMN experiment_sha256;";
  for (const char* column : {"training_windows", "plugin_version", "plugin_sha256", "eqbench_sha256",
                             "eqbench_revision", "latent_backend_sha256"})
    if (version < 3) sql += std::string("ALTER TABLE trial DROP COLUMN ") + column + ";";
  if (version < 2) sql += "DROP TABLE deployment_window;";
  sql += "PRAGMA user_version = " + std::to_string(version) + ";";
  ExecSql(file, sql);
}

}  // namespace eqbench::store::testing
