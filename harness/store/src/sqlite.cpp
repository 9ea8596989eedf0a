#include "sqlite.hpp"

#include <fmt/format.h>

#include "eqbench/datasets/input_error.hpp"

namespace eqbench::store::detail {

namespace {

// The start of a statement for error messages: one line, short.
std::string Abbreviated(std::string_view sql) {
  constexpr std::size_t kLength = 48;
  std::string line(sql.substr(0, kLength));
  for (char& c : line)
    if (c == '\n') c = ' ';
  return sql.size() > kLength ? line + "..." : line;
}

}  // namespace

Statement::Statement(Database& db, std::string_view sql) : db_(&db) {
  sqlite3_stmt* statement = nullptr;
  if (sqlite3_prepare_v3(db.handle(), sql.data(), static_cast<int>(sql.size()), SQLITE_PREPARE_PERSISTENT, &statement,
                         nullptr) != SQLITE_OK)
    db.Fail(fmt::format("preparing \"{}\"", Abbreviated(sql)));
  statement_.reset(statement);
}

bool Statement::Step() {
  const int code = sqlite3_step(statement_.get());
  if (code == SQLITE_ROW) return true;
  if (code == SQLITE_DONE) {
    Reset();
    return false;
  }
  Reset();
  db_->Fail(fmt::format("running \"{}\"", Abbreviated(sqlite3_sql(statement_.get()))));
}

void Statement::Run() {
  while (Step()) {
  }
}

void Statement::Reset() {
  sqlite3_reset(statement_.get());
  sqlite3_clear_bindings(statement_.get());
}

bool Statement::IsNull(int column) const { return sqlite3_column_type(statement_.get(), column) == SQLITE_NULL; }
std::int64_t Statement::Int(int column) const { return sqlite3_column_int64(statement_.get(), column); }
double Statement::Real(int column) const { return sqlite3_column_double(statement_.get(), column); }

std::string Statement::Text(int column) const {
  const auto* text = reinterpret_cast<const char*>(sqlite3_column_text(statement_.get(), column));
  return text ? std::string(text, static_cast<std::size_t>(sqlite3_column_bytes(statement_.get(), column)))
              : std::string();
}

std::span<const std::byte> Statement::Blob(int column) const {
  const void* bytes = sqlite3_column_blob(statement_.get(), column);
  const auto size = static_cast<std::size_t>(sqlite3_column_bytes(statement_.get(), column));
  return {static_cast<const std::byte*>(bytes), bytes ? size : 0};
}

void Statement::BindOne(int index, std::span<const double> values) {
  // SQLite binds a null pointer as NULL: an empty array is a zero-length BLOB.
  if (values.empty()) return Check(sqlite3_bind_zeroblob(statement_.get(), index, 0), "binding");
  Check(sqlite3_bind_blob64(statement_.get(), index, values.data(), values.size_bytes(), SQLITE_STATIC), "binding");
}

void Statement::BindOne(int index, std::int64_t value) {
  Check(sqlite3_bind_int64(statement_.get(), index, value), "binding");
}
void Statement::BindOne(int index, double value) {
  Check(sqlite3_bind_double(statement_.get(), index, value), "binding");
}
void Statement::BindOne(int index, std::nullopt_t) { Check(sqlite3_bind_null(statement_.get(), index), "binding"); }

void Statement::BindOne(int index, std::string_view value) {
  Check(sqlite3_bind_text64(statement_.get(), index, value.data(), value.size(), SQLITE_STATIC, SQLITE_UTF8),
        "binding");
}

void Statement::Check(int code, std::string_view doing) const {
  if (code != SQLITE_OK) db_->Fail(fmt::format("{} \"{}\"", doing, Abbreviated(sqlite3_sql(statement_.get()))));
}

Database::Database(const std::filesystem::path& path, int flags, int busy_timeout_ms) : path_(path) {
  const int code = sqlite3_open_v2(path.c_str(), &handle_, flags, nullptr);
  if (code != SQLITE_OK) {
    const std::string message = handle_ ? sqlite3_errmsg(handle_) : sqlite3_errstr(code);
    sqlite3_close_v2(handle_);
    handle_ = nullptr;
    throw InputError(path.string(), "cannot open: " + message);
  }
  sqlite3_busy_timeout(handle_, busy_timeout_ms);
}

Database::~Database() {
  cache_.clear();  // statements are finalized before the connection closes
  sqlite3_close_v2(handle_);
}

void Database::Execute(std::string_view sql) {
  const std::string text(sql);  // sqlite3_exec needs a terminated string
  if (sqlite3_exec(handle_, text.c_str(), nullptr, nullptr, nullptr) != SQLITE_OK)
    Fail(fmt::format("running \"{}\"", Abbreviated(sql)));
}

Statement& Database::Cached(std::string_view sql) {
  auto [entry, inserted] = cache_.try_emplace(std::string(sql));
  if (inserted) {
    try {
      entry->second = std::make_unique<Statement>(*this, sql);
    } catch (...) {
      cache_.erase(entry);
      throw;
    }
  }
  return *entry->second;
}

std::int64_t Database::Changes() const { return sqlite3_changes64(handle_); }

void Database::Fail(std::string_view doing) const {
  throw InputError(path_.string(), fmt::format("{}: {}", doing, sqlite3_errmsg(handle_)));
}

Transaction::Transaction(Database& db) : db_(db) { db_.Execute("BEGIN IMMEDIATE"); }

Transaction::~Transaction() {
  if (open_) sqlite3_exec(db_.handle(), "ROLLBACK", nullptr, nullptr, nullptr);
}

void Transaction::Commit() {
  db_.Execute("COMMIT");
  open_ = false;
}

}  // namespace eqbench::store::detail
