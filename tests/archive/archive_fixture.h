#pragma once
// Shared by the archive tests: a fresh index of either backend (a temporary SQLite file or
// a fresh database on the test process's PostgreSQL cluster) and arrivals to feed it. The
// suites are value-parameterised on the backend: every test runs on both.
#include <memory>
#include <string>

#include "core/archive/pg_index.h"
#include "core/archive/sqlite_index.h"
#include "tests/testing/postgres_cluster.h"
#include "tests/testing/testing.h"

namespace divitor::archive {

enum class Backend { Sqlite, Postgresql };

inline std::string backendName(const ::testing::TestParamInfo<Backend>& info) {
  return info.param == Backend::Sqlite ? "Sqlite" : "Postgresql";
}

// Where one test's index lives; open() gives a new connection to it each time.
class IndexStore {
 public:
  explicit IndexStore(Backend backend) : backend_(backend) {
    if (backend_ == Backend::Postgresql) database_ = testing::PostgresCluster::shared().createDatabase();
  }
  std::unique_ptr<ArchiveIndex> open() const {
    if (backend_ == Backend::Sqlite) return std::make_unique<SqliteIndex>(dir_ / "index.sqlite");
    return std::make_unique<PgIndex>(settings());
  }
  PgSettings settings() const { return {testing::PostgresCluster::shared().connection(database_), {}}; }
  const std::string& database() const { return database_; }
  const testing::TempDir& dir() const { return dir_; }

 private:
  Backend backend_;
  testing::TempDir dir_{"divitor-index"};
  std::string database_;
};

#define DIVITOR_ON_BOTH_BACKENDS(Suite) \
  INSTANTIATE_TEST_SUITE_P(Backends, Suite, ::testing::Values(Backend::Sqlite, Backend::Postgresql), backendName)

inline InstanceArrival makeArrival(const std::string& study, const std::string& series, const std::string& sop,
                                   Timestamp at) {
  InstanceArrival a;
  a.patientId = "P1";
  a.patientName = "Doe^Jane";
  a.patientBirthDate = "19800101";
  a.patientSex = "F";
  a.studyUid = study;
  a.studyDate = "20260101";
  a.studyTime = "101010";
  a.accessionNumber = "ACC1";
  a.studyDescription = "Plaster";
  a.seriesUid = series;
  a.modality = "CT";
  a.seriesDescription = "Maxilla";
  a.seriesNumber = 1;
  a.seriesDirectory = "dicom/" + study + "/" + series;
  a.sopInstanceUid = sop;
  a.sopClassUid = "1.2.840.10008.5.1.4.1.1.2";
  a.transferSyntaxUid = "1.2.840.10008.1.2.1";
  a.path = a.seriesDirectory + "/" + sop + ".dcm";
  a.size = 1000;
  a.fingerprint = "xxh3-128:" + std::string(32, 'a');
  a.callingAe = "CT01";
  a.receivedAt = at;
  return a;
}

class IndexTest : public ::testing::TestWithParam<Backend> {
 protected:
  IndexStore store{GetParam()};
  std::unique_ptr<ArchiveIndex> index = store.open();

  // Another connection to the same index (as another daemon or node would have).
  std::unique_ptr<ArchiveIndex> openAnother() const { return store.open(); }
  void reopen() {
    index.reset();
    index = store.open();
  }
};

}  // namespace divitor::archive
