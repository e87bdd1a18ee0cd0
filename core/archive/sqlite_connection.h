#pragma once
// A thin RAII layer over one sqlite3 connection: cached prepared statements with typed
// binds and columns, and IMMEDIATE transactions. Values only ever travel through binds.
// Not thread-safe: SqliteIndex serialises access.
#include <cstdint>
#include <filesystem>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

struct sqlite3;
struct sqlite3_stmt;

namespace divitor::archive {

class SqliteConnection;

// What one cached statement has cost since it was prepared (sqlite3_stmt_status): how
// often it ran, its virtual machine steps, the rows it stepped through in full scans of a
// table or index, its sorts and the automatic indexes it built. Steps per run that grow
// with the index's size mean a scan where a search was meant.
struct SqliteStatementStats {
  std::string sql;
  std::int64_t runs = 0;
  std::int64_t vmSteps = 0;
  std::int64_t fullScanSteps = 0;
  std::int64_t sorts = 0;
  std::int64_t autoIndexes = 0;
};

// A prepared statement in use: binds by 1-based index; reset when it goes out of scope.
class Statement {
 public:
  Statement(SqliteConnection& db, sqlite3_stmt* stmt);
  ~Statement();
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;

  Statement& bind(int index, std::int64_t value);
  Statement& bind(int index, int value) { return bind(index, static_cast<std::int64_t>(value)); }
  Statement& bind(int index, std::string_view value);
  Statement& bind(int index, const std::string& value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, const char* value) { return bind(index, std::string_view(value)); }
  Statement& bind(int index, std::nullopt_t);
  template <typename T>
  Statement& bind(int index, const std::optional<T>& value) {
    return value ? bind(index, *value) : bind(index, std::nullopt);
  }

  bool step();  // true: a row is available
  void run();   // steps to completion, ignoring rows
  int changes() const;

  std::int64_t int64(int column) const;
  int int32(int column) const { return static_cast<int>(int64(column)); }
  std::string text(int column) const;
  bool isNull(int column) const;
  std::optional<std::int64_t> optionalInt64(int column) const;
  std::optional<std::string> optionalText(int column) const;

 private:
  friend class SqliteConnection;  // switchToWal() needs the raw step code
  SqliteConnection& db_;
  sqlite3_stmt* stmt_;
};

class SqliteConnection {
 public:
  SqliteConnection(const std::filesystem::path& path, int busyTimeoutMs);
  ~SqliteConnection();
  SqliteConnection(const SqliteConnection&) = delete;
  SqliteConnection& operator=(const SqliteConnection&) = delete;

  // The statement for this SQL, prepared once and cached. SQL must not carry values.
  Statement prepare(const std::string& sql);
  // For fixed DDL and pragmas only (no values).
  void execute(const char* sql);
  // PRAGMA journal_mode = WAL, retried up to the busy timeout: while another connection
  // holds the write lock, SQLite answers the switch BUSY without calling the busy handler
  // (waiting on our shared lock would deadlock).
  void switchToWal();
  // Every cached statement's costs (see SqliteStatementStats), in SQL order.
  std::vector<SqliteStatementStats> statementStats() const;
  std::int64_t lastInsertRowId() const;
  int changes() const;
  const std::filesystem::path& path() const { return path_; }
  [[noreturn]] void fail(const std::string& what) const;  // BadInput for a corrupt file, else Io

 private:
  std::filesystem::path path_;
  sqlite3* db_ = nullptr;
  int busyTimeoutMs_ = 0;
  std::map<std::string, sqlite3_stmt*> cache_;
};

// BEGIN IMMEDIATE (the write lock up front, so that a writer waits on busy_timeout rather
// than failing on upgrade); rolled back unless commit() is called.
class Transaction {
 public:
  explicit Transaction(SqliteConnection& db, bool immediate = true);
  ~Transaction();
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;
  void commit();

 private:
  SqliteConnection& db_;
  bool open_ = true;
};

}  // namespace divitor::archive
