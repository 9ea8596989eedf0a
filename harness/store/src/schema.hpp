// The store's tables (version kSchemaVersion) and the checks made when a file is opened.
#pragma once

#include "eqbench/store/store.hpp"
#include "sqlite.hpp"

namespace eqbench::store::detail {

// Refuses a file that is not an eqbench store or has a schema version this build cannot read,
// creates the tables in a new (empty) file opened for writing and migrates an older one opened
// for writing. Throws InputError naming the file.
void PrepareSchema(Database& db, OpenMode mode);
// The file's schema version: below kSchemaVersion only for an older store opened read-only
// (never migrated), which lacks the tables and columns of the later versions.
std::int64_t SchemaVersion(Database& db);

}  // namespace eqbench::store::detail
