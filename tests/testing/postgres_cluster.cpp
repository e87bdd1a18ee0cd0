#include "tests/testing/postgres_cluster.h"

#include <fcntl.h>
#include <libpq-fe.h>
#include <pwd.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>

#include <cstdlib>
#include <memory>
#include <stdexcept>
#include <vector>

#include "tests/testing/testing.h"

namespace divitor::testing {

namespace {

const std::filesystem::path kBin = "/usr/lib/postgresql/15/bin";

// PostgreSQL refuses root: run its tools as the postgres user the package creates.
std::vector<std::string> asServerUser(std::vector<std::string> argv) {
  if (::geteuid() != 0) return argv;
  argv.insert(argv.begin(), {"runuser", "-u", "postgres", "--"});
  return argv;
}

void require(const RunResult& r, const std::string& what) {
  if (r.exitCode != 0) throw std::runtime_error("PostgreSQL test cluster: " + what + " failed: " + r.out + r.err);
}

// Runs a command that leaves a daemon behind (pg_ctl start) to completion, its output
// into logFile and every other descriptor closed: testing::run()'s pipes would be
// inherited by the server and never reach end-of-file.
int runLeavingDaemon(const std::vector<std::string>& argv, const std::filesystem::path& logFile) {
  std::vector<char*> cArgv;
  for (const std::string& a : argv) cArgv.push_back(const_cast<char*>(a.c_str()));
  cArgv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("PostgreSQL test cluster: fork failed");
  if (pid == 0) {
    const int in = ::open("/dev/null", O_RDONLY);
    const int out = ::open(logFile.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0644);
    ::dup2(in, 0);
    ::dup2(out, 1);
    ::dup2(out, 2);
    for (int fd = 3; fd < 1024; ++fd) ::close(fd);
    ::execvp(cArgv[0], cArgv.data());
    ::_exit(127);
  }
  int status = 0;
  while (::waitpid(pid, &status, 0) < 0 && errno == EINTR) {
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Stops the cluster and removes its folder once the test process is gone, however it
// ended. Its output goes to /dev/null so that it holds no pipe of the test runner.
void startWatchdog(const std::filesystem::path& dir) {
  const pid_t parent = ::getpid();
  std::string stop;
  for (const std::string& a : asServerUser({(kBin / "pg_ctl").string(), "-D", (dir / "data").string(), "stop", "-m",
                                            "immediate"}))
    stop += "'" + a + "' ";
  const std::string script = "while kill -0 " + std::to_string(parent) + " 2>/dev/null; do sleep 1; done; " + stop +
                             ">/dev/null 2>&1; rm -rf '" + dir.string() + "'";
  const pid_t pid = ::fork();
  if (pid < 0) throw std::runtime_error("PostgreSQL test cluster: fork failed");
  if (pid > 0) return;
  ::setsid();
  const int devnull = ::open("/dev/null", O_RDWR);
  for (int fd = 0; fd < 3; ++fd) ::dup2(devnull, fd);
  for (int fd = 3; fd < 1024; ++fd) ::close(fd);
  ::execl("/bin/sh", "sh", "-c", script.c_str(), static_cast<char*>(nullptr));
  ::_exit(127);
}

struct PgConnCloser {
  void operator()(PGconn* c) const { PQfinish(c); }
};
struct PgResultCloser {
  void operator()(PGresult* r) const { PQclear(r); }
};

std::string query(const std::string& connection, const std::string& sql, bool wantValue) {
  std::unique_ptr<PGconn, PgConnCloser> conn(PQconnectdb(connection.c_str()));
  if (PQstatus(conn.get()) != CONNECTION_OK)
    throw std::runtime_error("PostgreSQL test cluster: connect: " + std::string(PQerrorMessage(conn.get())));
  std::unique_ptr<PGresult, PgResultCloser> r(PQexec(conn.get(), sql.c_str()));
  const auto status = PQresultStatus(r.get());
  if (status != PGRES_COMMAND_OK && status != PGRES_TUPLES_OK)
    throw std::runtime_error("PostgreSQL test cluster: " + sql + ": " + PQresultErrorMessage(r.get()));
  if (!wantValue) return "";
  if (PQntuples(r.get()) != 1 || PQnfields(r.get()) != 1)
    throw std::runtime_error("PostgreSQL test cluster: " + sql + ": expected one value");
  return PQgetvalue(r.get(), 0, 0);
}

}  // namespace

PostgresCluster& PostgresCluster::shared() {
  static PostgresCluster* cluster = [] {
    auto* c = new PostgresCluster();  // never destroyed: atexit stops it, before statics go
    std::atexit([] { shared().stop(); });
    return c;
  }();
  return *cluster;
}

PostgresCluster::PostgresCluster() {
  if (!std::filesystem::exists(kBin / "initdb"))
    throw std::runtime_error("PostgreSQL test cluster: " + (kBin / "initdb").string() +
                             " is missing; install postgresql-15 (scripts/setup)");
  char pattern[] = "/tmp/divitor-pg-XXXXXX";
  if (!::mkdtemp(pattern)) throw std::runtime_error("PostgreSQL test cluster: mkdtemp failed");
  dir_ = pattern;
  startWatchdog(dir_);
  if (::geteuid() == 0) {
    const passwd* pw = ::getpwnam("postgres");
    if (!pw) throw std::runtime_error("PostgreSQL test cluster: no postgres system user (install postgresql-15)");
    if (::chown(dir_.c_str(), pw->pw_uid, pw->pw_gid) != 0)
      throw std::runtime_error("PostgreSQL test cluster: chown " + dir_.string() + " failed");
  }
  const std::string data = (dir_ / "data").string();
  require(run(asServerUser({(kBin / "initdb").string(), "-D", data, "-U", "postgres", "--auth-local=trust", "--auth-host=scram-sha-256", "-E", "UTF8",
                            "--locale=C", "--no-sync"}),
              std::chrono::seconds(120)),
          "initdb");
  // Durability is not under test here: fsync off makes CREATE DATABASE and commits fast.
  tcpPort_ = freeLoopbackPort();
  const std::string options = "-c listen_addresses=127.0.0.1 -k " + dir_.string() + " -p " + std::to_string(tcpPort_) +
                              " -c fsync=off -c synchronous_commit=off -c full_page_writes=off -c max_connections=200";
  const std::filesystem::path log = dir_ / "pg_ctl.log";
  if (runLeavingDaemon(asServerUser({(kBin / "pg_ctl").string(), "-D", data, "-l", (dir_ / "server.log").string(), "-w",
                                     "-t", "60", "-o", options, "start"}),
                       log) != 0)
    throw std::runtime_error("PostgreSQL test cluster: pg_ctl start failed: " + readFile(log) +
                             readFile(dir_ / "server.log"));
  running_ = true;
}

void PostgresCluster::stop() {
  if (!running_) return;
  running_ = false;
  run(asServerUser({(kBin / "pg_ctl").string(), "-D", (dir_ / "data").string(), "stop", "-m", "fast", "-w"}),
      std::chrono::seconds(60));
  std::error_code ec;
  std::filesystem::remove_all(dir_, ec);
}

std::string PostgresCluster::connection(const std::string& name) const {
  return "host=" + dir_.string() + " port=" + std::to_string(tcpPort_) + " user=postgres dbname=" + name;
}

std::string PostgresCluster::createDatabase() {
  const std::string name = "t" + std::to_string(::getpid()) + "_" + std::to_string(++databases_);
  execute("postgres", "CREATE DATABASE " + name);
  return name;
}

void PostgresCluster::execute(const std::string& name, const std::string& sql) const {
  query(connection(name), sql, false);
}

std::string PostgresCluster::scalar(const std::string& name, const std::string& sql) const {
  return query(connection(name), sql, true);
}

}  // namespace divitor::testing
