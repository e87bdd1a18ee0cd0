#include "core/ingest/prepared_incoming.h"

#include <gtest/gtest.h>

#include "core/archive/sqlite_index.h"
#include "core/error/error.h"
#include "core/ingest/durable_store.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/testing/testing.h"

namespace divitor::ingest {

namespace fs = std::filesystem;

namespace {

using divitor::testing::countFiles;

// A store over a fresh archive, as divitor-scp runs it.
class PreparedIncomingTest : public ::testing::Test {
 protected:
  divitor::testing::TempDir tmp{"divitor-prepared"};
  config::ArchiveConfig archive{tmp.path() / "archive"};
  bool rootMade = fs::create_directories(archive.root);  // before the index opens its file there
  archive::SqliteIndex index{archive.indexPath()};
  DurableStore store{archive, index, config::DuplicatePolicy::Reject};

  void SetUp() override { store.recover(); }
};

}  // namespace

TEST_F(PreparedIncomingTest, IsAnEmptyFileInIncomingThatAStoreConsumes) {
  PreparedIncoming prepared = store.prepareIncoming();
  ASSERT_FALSE(prepared.empty());
  ASSERT_EQ(countFiles(archive.incomingDir()), 1u);
  const fs::path file = prepared.take();
  ASSERT_FALSE(file.empty());
  EXPECT_TRUE(prepared.empty());
  EXPECT_EQ(file.parent_path(), archive.incomingDir());
  EXPECT_EQ(fs::file_size(file), 0u);

  // The network layer receives into it (truncating, as DCMTK opens it) and the store consumes it.
  testing::SyntheticSeries series;
  testing::writeSyntheticInstance(series, 0, file);
  const StoreResult r = store.store({file, "1.2.840.10008.5.1.4.1.1.2", series.sopUid(0), "CT01", ""});
  EXPECT_EQ(r.outcome, StoreOutcome::Stored) << r.message;
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
  EXPECT_TRUE(index.findInstance(series.sopUid(0)));
}

TEST_F(PreparedIncomingTest, OneNotTakenIsRemovedWhenDroppedOrReplaced) {
  {
    PreparedIncoming first = store.prepareIncoming();
    PreparedIncoming moved = std::move(first);  // the moved-from one owns nothing
    EXPECT_TRUE(first.empty());
    EXPECT_EQ(countFiles(archive.incomingDir()), 1u);
    moved = store.prepareIncoming();  // replacing drops the older file
    EXPECT_EQ(countFiles(archive.incomingDir()), 1u);
  }
  EXPECT_EQ(countFiles(archive.incomingDir()), 0u);
}

TEST_F(PreparedIncomingTest, ACreationTheDiskRefusesIsAnIoErrorNamingTheFile) {
  fs::remove_all(archive.incomingDir());  // as a full or failing disk refuses the create
  try {
    store.prepareIncoming();
    FAIL() << "prepared a file in a folder that is gone";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::Io) << e.what();
    EXPECT_NE(std::string(e.what()).find(archive.incomingDir().string()), std::string::npos) << e.what();
  }
}

}  // namespace divitor::ingest
