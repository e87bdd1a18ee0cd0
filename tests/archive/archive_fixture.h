#pragma once
// Shared by the archive tests: a fresh index in a temporary folder and arrivals to feed it.
#include <memory>
#include <string>

#include "core/archive/sqlite_index.h"
#include "tests/testing/testing.h"

namespace divitor::archive {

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

class IndexTest : public ::testing::Test {
 protected:
  testing::TempDir dir{"divitor-index"};
  std::filesystem::path path = dir / "index.sqlite";
  std::unique_ptr<SqliteIndex> index = std::make_unique<SqliteIndex>(path);

  void reopen() {
    index.reset();
    index = std::make_unique<SqliteIndex>(path);
  }
};

}  // namespace divitor::archive
