// divitor-scp under attack (issue 19): one dataset must not kill it, one socket must not
// block it. The real binary, storescu/echoscu, and a raw-socket peer for what the tools
// never do on purpose.
#include <gtest/gtest.h>

#include <chrono>
#include <memory>
#include <vector>

#include "tests/ingest/nested_dataset.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/scp/raw_peer.h"
#include "tests/scp/scp_harness.h"

namespace divitor::scp::testing {

namespace {

using ingest::testing::NestedSpec;
using ingest::testing::SyntheticSeries;
using Clock = std::chrono::steady_clock;

// storescu parses the file it sends with DCMTK's recursive reader too: it gets a stack
// that does not end (the attack needs a sender that survives its own file).
RunResult storescuUnlimitedStack(const ScpUnderTest& scp, const fs::path& file) {
  return divitor::testing::run({"sh", "-c",
                                "ulimit -s unlimited && exec storescu -v -aet CT01 -aec DIVITOR 127.0.0.1 " +
                                    std::to_string(scp.port()) + " '" + file.string() + "'"},
                               std::chrono::seconds(120), {"TCP_NODELAY=1"});
}

size_t successCount(const RunResult& r) {
  const auto statuses = storeResponses(r.out + r.err);
  return static_cast<size_t>(std::count(statuses.begin(), statuses.end(), "Success"));
}

void expectServing(ScpUnderTest& scp, int study) {
  SyntheticSeries s;
  s.studyUid = "1.2.826.0.1.3680043.10.19." + std::to_string(study);
  s.seriesUid = s.studyUid + ".1";
  s.slices = 3;
  const RunResult store = scp.storescu(ingest::testing::writeSyntheticSeries(s, scp.dir() / ("ok" + std::to_string(study))));
  EXPECT_EQ(successCount(store), 3u) << store.err;
  EXPECT_EQ(scp.echoscu().exitCode, 0);
  EXPECT_TRUE(scp.running());
}

double echoSeconds(const ScpUnderTest& scp, int* exitCode = nullptr) {
  const auto start = Clock::now();
  const RunResult r = scp.echoscu();
  if (exitCode) *exitCode = r.exitCode;
  return std::chrono::duration<double>(Clock::now() - start).count();
}

}  // namespace

TEST(ScpAttack, AnEightThousandDeepDatasetIsRefusedAndTheServerKeepsServing) {
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start();
  NestedSpec attack;
  attack.depth = 8000;
  const fs::path file = ingest::testing::writeNestedDataset(attack, scp.dir() / "deep.dcm");
  ASSERT_GT(fs::file_size(file), 400000u);
  const RunResult sent = storescuUnlimitedStack(scp, file);
  const auto statuses = storeResponses(sent.out + sent.err);
  ASSERT_EQ(statuses.size(), 1u) << sent.out << sent.err;
  EXPECT_NE(statuses[0].find("Error: CannotUnderstand"), std::string::npos) << statuses[0];
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 0u);
  const std::string log = scp.log();
  EXPECT_NE(log.find("sequences nested deeper than max-dataset-depth 64"), std::string::npos) << log;
  EXPECT_NE(log.find("assoc 1 CT01@127.0.0.1: C-STORE " + attack.sopInstanceUid + ": cannot-understand"),
            std::string::npos) << log;
  expectServing(scp, 1);
}

TEST(ScpAttack, DeepNestingUnderARaisedLimitIsStoredOnTheSizedParserStack) {
  // max-dataset-depth 6000: 5,000 levels are stored (the parser's stack is sized for
  // 6,000), 8,000 are refused; both leave the server serving.
  ScpUnderTest scp({"stable-seconds=\"60\" max-dataset-depth=\"6000\"", ""});
  scp.start();
  NestedSpec legit;
  legit.depth = 5000;
  const RunResult stored = storescuUnlimitedStack(scp, ingest::testing::writeNestedDataset(legit, scp.dir() / "5000.dcm"));
  EXPECT_EQ(successCount(stored), 1u) << stored.out << stored.err;
  NestedSpec attack;
  attack.depth = 8000;
  attack.sopInstanceUid += ".8";
  const RunResult refused = storescuUnlimitedStack(scp, ingest::testing::writeNestedDataset(attack, scp.dir() / "8000.dcm"));
  EXPECT_EQ(successCount(refused), 0u);
  EXPECT_NE(scp.log().find("max-dataset-depth 6000"), std::string::npos);
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 1u);
  expectServing(scp, 2);
}

TEST(ScpAttack, AUidHoldingANulIsRefusedNotTruncated) {
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start();
  NestedSpec nul;
  nul.depth = 1;
  nul.sopInstanceUid = std::string("1.2.3.4\0/../../y", 16);
  const RunResult sent = scp.storescu({ingest::testing::writeNestedDataset(nul, scp.dir() / "nul.dcm")});
  EXPECT_EQ(successCount(sent), 0u) << sent.out << sent.err;
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 0u);
  EXPECT_FALSE(scp.openIndex()->findInstance("1.2.3.4").has_value());
  EXPECT_NE(scp.log().find("SOPInstanceUID: holds a NUL byte"), std::string::npos) << scp.log();
  expectServing(scp, 3);
}

TEST(ScpAttack, APeerHoldingItsSocketAfterRefusalOrReleaseDoesNotDelayTheNextEcho) {
  ScpUnderTest scp;
  scp.start();
  RawPeer refused(scp.port());
  ASSERT_TRUE(refused.send(RawPeer::associateRequest("CT01", "NOTUS")));
  ASSERT_EQ(refused.receivePduType(), 0x03);  // A-ASSOCIATE-RJ; the socket is kept open
  EXPECT_LT(echoSeconds(scp), 5.0);            // the bug: up to 180 s (DCMTK's drop waits for the peer)

  RawPeer released(scp.port());
  ASSERT_TRUE(released.send(RawPeer::associateRequest("CT01", "DIVITOR")));
  ASSERT_EQ(released.receivePduType(), 0x02);  // A-ASSOCIATE-AC
  ASSERT_TRUE(released.send(RawPeer::releaseRequest()));
  ASSERT_EQ(released.receivePduType(), 0x06);  // A-RELEASE-RP; the socket is kept open
  int code = -1;
  EXPECT_LT(echoSeconds(scp, &code), 5.0);
  EXPECT_EQ(code, 0);
  // Both are closed by the server after its short teardown grace, not 180 s later.
  EXPECT_TRUE(refused.closedByServerWithin(std::chrono::seconds(10)));
  EXPECT_TRUE(released.closedByServerWithin(std::chrono::seconds(10)));
}

TEST(ScpAttack, SilentConnectionsDoNotDelayAnEchoAndEndAtTheArtimTimeout) {
  ScpUnderTest scp({"stable-seconds=\"60\" artim-timeout=\"3s\"", ""});
  scp.start();
  std::vector<std::unique_ptr<RawPeer>> idle;
  for (int i = 0; i < 3; ++i) {
    idle.push_back(std::make_unique<RawPeer>(scp.port()));
    ASSERT_TRUE(idle.back()->connected());
  }
  int code = -1;
  EXPECT_LT(echoSeconds(scp, &code), 5.0);  // the bug: 3 x network-timeout (90 s by default), queued
  EXPECT_EQ(code, 0);
  for (auto& peer : idle) EXPECT_TRUE(peer->closedByServerWithin(std::chrono::seconds(10)));
  EXPECT_NE(scp.log().find("closed before any association: no whole A-ASSOCIATE-RQ before the ARTIM timeout"),
            std::string::npos) << scp.log();
}

TEST(ScpAttack, OneAddressBeyondItsConnectionLimitIsRefusedAndIdleAssociationsEnd) {
  ScpUnderTest scp({"stable-seconds=\"60\" max-connections-per-host=\"2\" idle-timeout=\"2s\"", ""});
  scp.start();
  std::vector<std::unique_ptr<RawPeer>> idle;
  for (int i = 0; i < 2; ++i) {
    idle.push_back(std::make_unique<RawPeer>(scp.port()));
    ASSERT_TRUE(idle.back()->send(RawPeer::associateRequest("CT01", "DIVITOR")));
    ASSERT_EQ(idle.back()->receivePduType(), 0x02);  // accepted, then silent
  }
  const RunResult third = scp.echoscu();
  EXPECT_NE(third.exitCode, 0);
  EXPECT_NE((third.out + third.err).find("Transient"), std::string::npos) << third.out << third.err;
  EXPECT_NE(scp.log().find("more than 2 connections from this address (max-connections-per-host)"), std::string::npos)
      << scp.log();
  // The idle associations are aborted after idle-timeout, and the address has room again.
  for (auto& peer : idle) EXPECT_EQ(peer->receivePduType(), 0x07);  // A-ABORT
  EXPECT_TRUE(eventually([&] { return scp.echoscu().exitCode == 0; }, std::chrono::seconds(10)));
  EXPECT_NE(scp.log().find("(idle-timeout): aborting the association"), std::string::npos) << scp.log();
}

}  // namespace divitor::scp::testing
