// divitor-scp under attack: one dataset must not kill it, one socket must not
// block it. The real binary, storescu/echoscu, and a raw-socket peer for what the tools
// never do on purpose.
#include <gtest/gtest.h>

#include <chrono>
#include <iostream>
#include <memory>
#include <thread>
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

// The attack as an attacker sends it: a raw C-STORE of the dataset's bytes (storescu would
// parse and re-encode the file first, itself recursively and slowly). Returns the status.
int rawStore(const ScpUnderTest& scp, const NestedSpec& spec) {
  RawPeer peer(scp.port());
  if (!peer.send(RawPeer::associateRequest("CT01", "DIVITOR", spec.sopClassUid, spec.transferSyntax())) ||
      peer.receivePduType() != 0x02)
    return -1;
  return peer.cStore(spec.sopClassUid, spec.sopInstanceUid, ingest::testing::nestedDatasetBytes(spec));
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

// The time a C-ECHO takes, printed for the record (the figures of the report).
double echoSeconds(const ScpUnderTest& scp, const char* after, int* exitCode = nullptr) {
  const auto start = Clock::now();
  const RunResult r = scp.echoscu();
  if (exitCode) *exitCode = r.exitCode;
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  std::cout << "C-ECHO after " << after << ": " << seconds << " s, exit " << r.exitCode << "\n";
  return seconds;
}

}  // namespace

TEST(ScpAttack, AnEightThousandDeepDatasetIsRefusedAndTheServerKeepsServing) {
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start();
  NestedSpec attack;
  attack.depth = 8000;
  ASSERT_GT(ingest::testing::nestedDatasetBytes(attack).size(), 400000u);
  EXPECT_EQ(rawStore(scp, attack), 0xC000);  // before: the server died of a stack overflow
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
  EXPECT_EQ(rawStore(scp, legit), 0x0000) << scp.log();
  NestedSpec attack;
  attack.depth = 8000;
  attack.sopInstanceUid += ".8";
  EXPECT_EQ(rawStore(scp, attack), 0xC000);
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
  // Time for the server to finish with the refused association: the old listener then tore
  // it down itself, in DCMTK's drop that waits up to 180 s for the peer to close.
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_LT(echoSeconds(scp, "a refusal whose peer holds its socket"), 5.0);  // the bug: up to 180 s (DCMTK's drop waits for the peer)

  RawPeer released(scp.port());
  ASSERT_TRUE(released.send(RawPeer::associateRequest("CT01", "DIVITOR")));
  ASSERT_EQ(released.receivePduType(), 0x02);  // A-ASSOCIATE-AC
  ASSERT_TRUE(released.send(RawPeer::releaseRequest()));
  ASSERT_EQ(released.receivePduType(), 0x06);  // A-RELEASE-RP; the socket is kept open
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  int code = -1;
  EXPECT_LT(echoSeconds(scp, "a release whose peer holds its socket", &code), 5.0);
  EXPECT_EQ(code, 0);
  // Both are closed by the server after its short teardown grace, not 180 s later.
  EXPECT_TRUE(refused.closedByServerWithin(std::chrono::seconds(10)));
  EXPECT_TRUE(released.closedByServerWithin(std::chrono::seconds(10)));
}

// A request whose items do not frame (a sub-item longer than its presentation context) is
// refused before DCMTK's parser sees it (that parser leaks what it built when it fails
// part-way), named in the log, and the server goes on serving.
TEST(ScpAttack, AMalformedAssociateRequestIsRefusedBeforeDcmtkParsesIt) {
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start();
  std::string request = RawPeer::associateRequest("CT01", "DIVITOR");
  const std::size_t abstract = request.find(std::string("\x30\x00", 2));
  ASSERT_NE(abstract, std::string::npos);
  request[abstract + 3] = static_cast<char>(request[abstract + 3] + 40);  // past its context's end
  for (int i = 0; i < 20; ++i) {
    RawPeer peer(scp.port());
    ASSERT_TRUE(peer.send(request));
    EXPECT_EQ(peer.receivePduType(), 0x07);  // A-ABORT, then the close
    EXPECT_TRUE(peer.closedByServerWithin(std::chrono::seconds(10)));
  }
  int code = -1;
  EXPECT_LT(echoSeconds(scp, "20 malformed requests", &code), 5.0);
  EXPECT_EQ(code, 0);
  const std::string log = scp.log();
  EXPECT_NE(log.find("closed before any association: a malformed A-ASSOCIATE-RQ: item 0x30 at byte"), std::string::npos)
      << log;
  EXPECT_EQ(log.find("dropped before any association"), std::string::npos) << "DCMTK never parsed one\n" << log;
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
  EXPECT_LT(echoSeconds(scp, "three silent connections", &code), 5.0);  // the bug: 3 x network-timeout (90 s by default), queued
  EXPECT_EQ(code, 0);
  for (auto& peer : idle) EXPECT_TRUE(peer->closedByServerWithin(std::chrono::seconds(10)));
  EXPECT_NE(scp.log().find("closed before any association: no whole A-ASSOCIATE-RQ before the ARTIM timeout"),
            std::string::npos) << scp.log();
}

TEST(ScpAttack, APeerThatStopsSendingInTheMiddleOfItsRequestIsDroppedAtOnce) {
  // Half an A-ASSOCIATE-RQ, then the peer's FIN: the rest can never come. The ARTIM wait
  // used to spin on the readable socket until the timeout (a core's worth of CPU for 10 s
  // per connection); now the connection ends as soon as the FIN is read.
  ScpUnderTest scp({"stable-seconds=\"60\" artim-timeout=\"10s\"", ""});
  scp.start();
  const std::string request = RawPeer::associateRequest("CT01", "DIVITOR");
  std::vector<std::unique_ptr<RawPeer>> peers;
  const auto start = Clock::now();
  for (int i = 0; i < 4; ++i) {
    peers.push_back(std::make_unique<RawPeer>(scp.port()));
    ASSERT_TRUE(peers.back()->send(request.substr(0, i == 0 ? 3 : request.size() / 2)));
    peers.back()->finishSending();
  }
  for (auto& peer : peers) EXPECT_TRUE(peer->closedByServerWithin(std::chrono::seconds(3)));
  EXPECT_LT(std::chrono::duration<double>(Clock::now() - start).count(), 3.0);
  EXPECT_TRUE(eventually([&] { return scp.log().find("the peer stopped sending in the middle of its A-ASSOCIATE-RQ") != std::string::npos; },
                         std::chrono::seconds(2))) << scp.log();
  EXPECT_EQ(scp.echoscu().exitCode, 0);
}

TEST(ScpAttack, AMalformedAssociateRequestIsAbortedAndLoggedWithWhatIsWrong) {
  // A presentation context whose sub-items run one byte past it: DCMTK 3.6.7 refuses such
  // a request leaking what it parsed so far (the session fuzzer's finding), so the server
  // refuses it first, with an A-ABORT, and serves on.
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start();
  std::string request = RawPeer::associateRequest("CT01", "DIVITOR");
  const std::size_t context = 6 + 68 + 4 + 21;  // after the application context item
  ASSERT_EQ(static_cast<unsigned char>(request[context]), 0x20);
  request[context + 3] = static_cast<char>(request[context + 3] + 1);
  for (int i = 0; i < 3; ++i) {
    RawPeer peer(scp.port());
    ASSERT_TRUE(peer.send(request));
    EXPECT_EQ(peer.receivePduType(), 0x07);  // A-ABORT
    EXPECT_TRUE(peer.closedByServerWithin(std::chrono::seconds(3)));
  }
  EXPECT_TRUE(eventually([&] {
    return scp.log().find("closed before any association: a malformed A-ASSOCIATE-RQ: a truncated item header in a presentation context") !=
           std::string::npos;
  }, std::chrono::seconds(2))) << scp.log();
  EXPECT_EQ(scp.echoscu().exitCode, 0);
}

TEST(ScpAttack, OneAddressBeyondItsConnectionLimitIsRefusedAndIdleAssociationsEnd) {
  ScpUnderTest scp({"stable-seconds=\"60\" max-connections-per-host=\"2\" idle-timeout=\"2s\"", ""});
  scp.start();
  // Two associations accepted, then silent. The harness's own port probe may still count
  // against the address for a moment after start: try again until it has gone.
  std::vector<std::unique_ptr<RawPeer>> idle;
  ASSERT_TRUE(eventually(
      [&] {
        idle.clear();
        for (int i = 0; i < 2; ++i) {
          idle.push_back(std::make_unique<RawPeer>(scp.port()));
          if (!idle.back()->send(RawPeer::associateRequest("CT01", "DIVITOR")) || idle.back()->receivePduType() != 0x02)
            return false;
        }
        return true;
      },
      std::chrono::seconds(10)))
      << scp.log();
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

namespace divitor::scp::testing {

namespace {

SyntheticSeries castSeries(const std::string& studyUid, const std::string& seriesUid, const std::string& description) {
  SyntheticSeries s;
  s.studyUid = studyUid;
  s.seriesUid = seriesUid;
  s.accession = "ACC1901";
  s.slices = 12;
  s.description = description;
  s.blocks = {{1, 11}};
  return s;
}

}  // namespace

TEST(ScpAttack, ASeriesOfAnotherStudyDoesNotChangeTheExamUnlessItsSenderIsTrusted) {
  ScpUnderTest scp({"stable-seconds=\"1\"", "<trusted-resender calling-aet=\"PACS1\"/>"});
  scp.start();
  const std::string study = "1.2.826.0.1.3680043.10.1901";
  const SyntheticSeries upper = castSeries(study, study + ".1", "Maxillary cast");
  const SyntheticSeries lower = castSeries(study, study + ".2", "Mandible cast");
  EXPECT_EQ(successCount(scp.storescu(ingest::testing::writeSyntheticSeries(upper, scp.dir() / "u"))), 12u);
  EXPECT_EQ(successCount(scp.storescu(ingest::testing::writeSyntheticSeries(lower, scp.dir() / "l"))), 12u);
  const fs::path batchFile = scp.archive() / "spool" / "pending" / "ACC1901.render.xml";
  ASSERT_TRUE(eventually([&] { return fs::exists(batchFile); }, std::chrono::seconds(15))) << scp.log();
  const std::string before = divitor::testing::readFile(batchFile);

  // Same accession number and description, another study, an untrusted sender.
  const std::string otherStudy = "1.2.826.0.1.3680043.10.1902";
  const SyntheticSeries foreign = castSeries(otherStudy, otherStudy + ".1", "Maxillary cast");
  EXPECT_EQ(successCount(scp.storescu(ingest::testing::writeSyntheticSeries(foreign, scp.dir() / "f"))), 12u);
  ASSERT_TRUE(eventually([&] { return scp.log().find("exam-conflict: exam ACC1901 is study " + study) != std::string::npos; },
                         std::chrono::seconds(15))) << scp.log();
  EXPECT_NE(scp.log().find("series " + foreign.seriesUid + ": failed: "), std::string::npos);
  EXPECT_EQ(divitor::testing::readFile(batchFile), before);  // the batch file is not changed
  EXPECT_EQ(countFiles(scp.archive() / "dicom" / otherStudy, ".dcm"), 12u);  // stored all the same
  auto index = scp.openIndex();
  EXPECT_EQ(index->listExamSeries("ACC1901").size(), 2u);

  // A trusted re-sender's series of another study joins (and, the latest maxillary, is rendered).
  const std::string resentStudy = "1.2.826.0.1.3680043.10.1903";
  const SyntheticSeries resent = castSeries(resentStudy, resentStudy + ".1", "Maxillary cast");
  EXPECT_EQ(successCount(scp.storescu(ingest::testing::writeSyntheticSeries(resent, scp.dir() / "r"), {}, "PACS1")), 12u);
  EXPECT_TRUE(eventually([&] { return divitor::testing::readFile(batchFile).find(resent.seriesUid) != std::string::npos; },
                         std::chrono::seconds(15))) << scp.log();
}

}  // namespace divitor::scp::testing

namespace divitor::scp::testing {

namespace {

// A self-signed certificate and key (PEM) made with openssl for the test.
void makeCertificate(const fs::path& dir, const std::string& name) {
  const RunResult made = divitor::testing::run({"openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1",
                                                "-subj", "/CN=" + name, "-keyout", (dir / (name + "-key.pem")).string(),
                                                "-out", (dir / (name + "-cert.pem")).string()});
  ASSERT_EQ(made.exitCode, 0) << made.err;
}

// echoscu over TLS with `client`'s certificate, trusting the server's.
RunResult tlsEchoscu(int port, const fs::path& dir, const std::string& client) {
  return divitor::testing::run({"echoscu", "-v", "-aet", "CT01", "-aec", "DIVITOR", "+tls",
                                (dir / (client + "-key.pem")).string(), (dir / (client + "-cert.pem")).string(), "+cf",
                                (dir / "server-cert.pem").string(), "127.0.0.1", std::to_string(port)},
                               std::chrono::seconds(30), {"TCP_NODELAY=1"});
}

}  // namespace

TEST(ScpTls, EchoAndStoreOverDicomTlsOnItsOwnPortWithAnOptionalClientCertificateCheck) {
  divitor::testing::TempDir certs("divitor-dicom-tls");
  for (const char* name : {"server", "scanner", "stranger"}) makeCertificate(certs.path(), name);
  const int tlsPort = divitor::testing::freeLoopbackPort();
  const std::string tls = "tls-port=\"" + std::to_string(tlsPort) + "\" tls-cert=\"" +
                          (certs.path() / "server-cert.pem").string() + "\" tls-key=\"" +
                          (certs.path() / "server-key.pem").string() + "\"";
  {
    ScpUnderTest scp({"stable-seconds=\"60\" " + tls, ""});
    scp.start();
    const RunResult echo = tlsEchoscu(tlsPort, certs.path(), "scanner");
    EXPECT_EQ(echo.exitCode, 0) << echo.out << echo.err << scp.log();
    SyntheticSeries s;
    s.studyUid = "1.2.826.0.1.3680043.10.1950";
    s.seriesUid = s.studyUid + ".1";
    s.slices = 3;
    const std::vector<fs::path> files = ingest::testing::writeSyntheticSeries(s, scp.dir() / "tls");
    std::vector<std::string> argv{"storescu", "-v", "-aet", "CT01", "-aec", "DIVITOR", "+tls",
                                  (certs.path() / "scanner-key.pem").string(), (certs.path() / "scanner-cert.pem").string(),
                                  "+cf", (certs.path() / "server-cert.pem").string(), "127.0.0.1", std::to_string(tlsPort)};
    for (const fs::path& f : files) argv.push_back(f.string());
    const RunResult store = divitor::testing::run(argv, std::chrono::seconds(60), {"TCP_NODELAY=1"});
    EXPECT_EQ(successCount(store), 3u) << store.out << store.err;
    EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 3u);
    // Plain DICOM on the TLS port fails; the plain port still serves plain DICOM.
    EXPECT_NE(divitor::testing::run({"echoscu", "-aec", "DIVITOR", "127.0.0.1", std::to_string(tlsPort)},
                                    std::chrono::seconds(30), {"TCP_NODELAY=1"}).exitCode, 0);
    EXPECT_EQ(scp.echoscu().exitCode, 0);
  }
  {
    // tls-ca: only a client certificate signed by it (here: the scanner's own) is accepted.
    ScpUnderTest scp({"stable-seconds=\"60\" " + tls + " tls-ca=\"" + (certs.path() / "scanner-cert.pem").string() + "\"", ""});
    scp.start();
    const RunResult trusted = tlsEchoscu(tlsPort, certs.path(), "scanner");
    EXPECT_EQ(trusted.exitCode, 0) << trusted.out << trusted.err << scp.log();
    EXPECT_NE(tlsEchoscu(tlsPort, certs.path(), "stranger").exitCode, 0);
    EXPECT_EQ(scp.echoscu().exitCode, 0);
  }
}

}  // namespace divitor::scp::testing
