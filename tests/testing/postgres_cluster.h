#pragma once
// A private PostgreSQL 15 server for one test process (Debian's postgresql-15): a fresh
// cluster made by initdb in a temporary folder, listening on a unix socket in that folder
// (trusted: the superuser postgres) and on a free 127.0.0.1 port (passwords checked,
// scram-sha-256, for the password tests), run as the `postgres` system user when the tests run as root
// (PostgreSQL refuses to run as root). Started on first use, stopped and removed at exit;
// a watchdog process stops and removes it too when the test process dies (SIGKILL, abort).
// Each test takes a fresh database (CREATE DATABASE is fast with fsync off).
#include <filesystem>
#include <string>

namespace divitor::testing {

class PostgresCluster {
 public:
  // The process's cluster, started on the first call (fails the test run with a message
  // naming the missing package when postgresql-15 is not installed).
  static PostgresCluster& shared();

  // A new empty database; returns its name.
  std::string createDatabase();
  // The connection string of database `name` (superuser postgres, trust auth on the socket).
  std::string connection(const std::string& name) const;
  // Runs SQL (no result rows expected) on database `name`; throws with the server's message.
  void execute(const std::string& name, const std::string& sql) const;
  // The single value of a one-row, one-column query.
  std::string scalar(const std::string& name, const std::string& sql) const;
  const std::filesystem::path& socketDir() const { return dir_; }
  int tcpPort() const { return tcpPort_; }

  void stop();  // idempotent; also called at exit

 private:
  PostgresCluster();
  std::filesystem::path dir_;
  int databases_ = 0;
  int tcpPort_ = 0;
  bool running_ = false;
};

}  // namespace divitor::testing
