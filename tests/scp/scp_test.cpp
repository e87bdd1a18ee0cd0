// Integration tests of divitor-scp: the real binary on a free loopback port, DCMTK's
// storescu/echoscu as the scanner.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <netinet/tcp.h>
#include <sys/stat.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <cerrno>
#include <cstdio>
#include <cstring>
#include <fstream>
#include <sstream>

#include <algorithm>
#include <chrono>
#include <future>
#include <optional>
#include <random>

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmnet/scu.h>

#include "core/dicom/instance_writer.h"
#include "core/ingest/dataset_fingerprint.h"
#include "core/ingest/received_instance.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/scp/raw_peer.h"
#include "tests/scp/scp_harness.h"

namespace divitor::scp::testing {

namespace {

using ingest::testing::SyntheticSeries;

SyntheticSeries seriesNumbered(int n, int slices = 10, const std::string& description = "plaster") {
  SyntheticSeries s;
  s.studyUid = "1.2.826.0.1.3680043.10.9." + std::to_string(n);
  s.seriesUid = s.studyUid + ".1";
  s.accession = "ACC" + std::to_string(n);
  s.slices = slices;
  s.description = description;
  s.blocks = {{slices > 2 ? 1 : 0, slices > 2 ? slices - 1 : slices}};
  return s;
}

fs::path instancePath(const fs::path& archive, const SyntheticSeries& s, int k) {
  return archive / "dicom" / s.studyUid / s.seriesUid / (s.sopUid(k) + ".dcm");
}

size_t successes(const std::vector<std::string>& statuses) {
  return static_cast<size_t>(std::count(statuses.begin(), statuses.end(), "Success"));
}

// Sends raw bytes to the port and closes.
void sendRaw(int port, const std::string& bytes) {
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  ASSERT_EQ(::connect(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::send(fd, bytes.data(), bytes.size(), MSG_NOSIGNAL), static_cast<ssize_t>(bytes.size()));
  char buf[256];
  timeval tv{3, 0};
  ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  (void)::recv(fd, buf, sizeof buf, 0);  // an A-ABORT / A-ASSOCIATE-RJ or the close
  ::close(fd);
}

}  // namespace

TEST(Scp, CheckConfigValidatesAndRefuses) {
  ScpUnderTest scp;
  const RunResult ok = divitor::testing::run({divitor::testing::binaryPath("divitor-scp").string(), "--config",
                                              scp.config().string(), "--check-config"});
  EXPECT_EQ(ok.exitCode, 0) << ok.err;
  divitor::testing::writeFile(scp.dir() / "bad.xml", "<divitor><scp port=\"99999\"/></divitor>");
  const RunResult bad = divitor::testing::run({divitor::testing::binaryPath("divitor-scp").string(), "--config",
                                               (scp.dir() / "bad.xml").string(), "--check-config"});
  EXPECT_EQ(bad.exitCode, 1);
  EXPECT_NE(bad.err.find("bad.xml:1"), std::string::npos) << bad.err;
  const RunResult usage = divitor::testing::run({divitor::testing::binaryPath("divitor-scp").string(), "--bogus"});
  EXPECT_EQ(usage.exitCode, 2);
  // No --config: $DIVITOR_CONFIG (here absent on disk), named in the error.
  const RunResult absent = divitor::testing::run({divitor::testing::binaryPath("divitor-scp").string(), "--check-config"},
                                                 std::chrono::seconds(30), {"DIVITOR_CONFIG=" + (scp.dir() / "none.xml").string()});
  EXPECT_EQ(absent.exitCode, 1);
  EXPECT_NE(absent.err.find("none.xml: cannot open the config file"), std::string::npos) << absent.err;
  const RunResult viaEnv = divitor::testing::run({divitor::testing::binaryPath("divitor-scp").string(), "--check-config"},
                                                 std::chrono::seconds(30), {"DIVITOR_CONFIG=" + scp.config().string()});
  EXPECT_EQ(viaEnv.exitCode, 0) << viaEnv.err;
  EXPECT_NE(viaEnv.out.find("DICOM C-STORE: 127.0.0.1:" + std::to_string(scp.port()) + ", AE DIVITOR"), std::string::npos)
      << viaEnv.out;
  EXPECT_NE(viaEnv.out.find("warning: loopback only: a scanner on another machine cannot reach it"), std::string::npos)
      << viaEnv.out;
}

namespace {
// The local addresses on which this machine listens on TCP `port` (from /proc/net/tcp
// and tcp6: hex "0100007F" is 127.0.0.1, "00000000" every interface).
std::vector<std::string> listeningAddresses(int port) {
  std::vector<std::string> out;
  char portHex[8];
  std::snprintf(portHex, sizeof portHex, "%04X", port);
  for (const char* table : {"/proc/net/tcp", "/proc/net/tcp6"}) {
    std::ifstream in(table);
    std::string line;
    std::getline(in, line);
    while (std::getline(in, line)) {
      std::istringstream fields(line);
      std::string slot, local, remote, state;
      fields >> slot >> local >> remote >> state;
      const auto colon = local.rfind(':');
      if (state == "0A" && colon != std::string::npos && local.substr(colon + 1) == portHex)
        out.push_back(local.substr(0, colon));
    }
  }
  return out;
}
}  // namespace

TEST(Scp, ListensOnlyOnTheConfiguredAddress) {
  ScpUnderTest scp;
  scp.start();
  EXPECT_EQ(listeningAddresses(scp.port()), std::vector<std::string>{"0100007F"}) << "bind=127.0.0.1 must not listen elsewhere";
  EXPECT_EQ(scp.echoscu().exitCode, 0);
}

TEST(Scp, APortTakenOnTheAddressIsAClearStartError) {
  ScpUnderTest scp;
  // Another process already listens on 127.0.0.1:port (no SO_REUSEADDR on either side helps).
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  ASSERT_GE(fd, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  addr.sin_port = htons(static_cast<uint16_t>(scp.port()));
  ASSERT_EQ(::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr), 0);
  ASSERT_EQ(::listen(fd, 4), 0);
  const RunResult r = divitor::testing::run(
      {divitor::testing::binaryPath("divitor-scp").string(), "--config", scp.config().string()}, std::chrono::seconds(30));
  ::close(fd);
  EXPECT_NE(r.exitCode, 0);
  EXPECT_NE((r.out + r.err + scp.log()).find("127.0.0.1:" + std::to_string(scp.port()) + ": cannot listen"),
            std::string::npos)
      << r.out << r.err << scp.log();
}

TEST(Scp, EchoAndStoreRoundTripAsReceived) {
  ScpUnderTest scp;
  scp.start();
  const RunResult echo = scp.echoscu();
  EXPECT_EQ(echo.exitCode, 0) << echo.out << echo.err;

  const SyntheticSeries s = seriesNumbered(1, 6);
  std::vector<fs::path> files = ingest::testing::writeSyntheticSeries(s, scp.dir() / "send");
  // One instance compressed (RLE): stored in the transfer syntax it was sent in.
  const SyntheticSeries rle = seriesNumbered(2, 2);
  const fs::path rleFile = scp.dir() / "rle.dcm";
  dicom::writeInstance(rleFile, ingest::testing::seriesHeader(rle), ingest::testing::instanceHeader(rle, 0),
                       ingest::testing::slicePixels(rle, 0), {dicom::WriteSyntax::Rle, false, ""});
  files.push_back(rleFile);

  const RunResult sent = scp.storescu(files, {"-xr"});
  EXPECT_EQ(sent.exitCode, 0) << sent.out << sent.err;
  EXPECT_EQ(successes(storeResponses(sent.out + sent.err)), files.size()) << sent.err;
  for (int k = 0; k < s.slices; ++k) {
    const fs::path stored = instancePath(scp.archive(), s, k);
    ASSERT_TRUE(fs::exists(stored)) << stored;
    const auto a = ingest::readReceivedInstance(files[static_cast<size_t>(k)]);
    const auto b = ingest::readReceivedInstance(stored);
    EXPECT_EQ(ingest::datasetFingerprint(files[static_cast<size_t>(k)], a.datasetOffset), ingest::datasetFingerprint(stored, b.datasetOffset));
  }
  const fs::path storedRle = instancePath(scp.archive(), rle, 0);
  ASSERT_TRUE(fs::exists(storedRle));
  EXPECT_EQ(ingest::readReceivedInstance(storedRle).transferSyntaxUid, "1.2.840.10008.1.2.5");
  const auto a = ingest::readReceivedInstance(rleFile);
  EXPECT_EQ(ingest::datasetFingerprint(rleFile, a.datasetOffset), ingest::datasetFingerprint(storedRle, ingest::readReceivedInstance(storedRle).datasetOffset));

  auto index = scp.openIndex();
  EXPECT_EQ(index->listSeriesInstances(s.seriesUid).size(), 6u);
  // The hash taken while receiving is the hash of the stored dataset, for every syntax.
  for (const auto& row : index->listInstances(0, 100)) {
    const fs::path stored = scp.archive() / row.path;
    EXPECT_EQ(row.fingerprint, ingest::datasetFingerprint(stored, ingest::readReceivedInstance(stored).datasetOffset)) << row.path;
  }
  EXPECT_EQ(countFiles(scp.archive() / "incoming"), 0u);
  EXPECT_EQ(scp.stop(), 0) << scp.log();
  EXPECT_NE(scp.log().find("assoc 2 CT01@127.0.0.1"), std::string::npos) << scp.log();
}

// Nagle's algorithm is off on the server's end of every association (else each C-STORE
// response waits ~40 ms for a delayed ACK; bench/ingest measures the rate): the server's
// socket is duplicated into this process (pidfd_getfd, the server being our child) and its
// TCP_NODELAY read. The server is started without TCP_NODELAY in its environment.
TEST(Scp, NagleIsOffOnTheServersEndOfAnAssociation) {
  ScpUnderTest scp;
  scp.start();
  RawPeer peer(scp.port());
  ASSERT_TRUE(peer.send(RawPeer::associateRequest("CT01", "DIVITOR")));
  ASSERT_EQ(peer.receivePduType(), 0x02) << scp.log();
  const int pidfd = static_cast<int>(::syscall(SYS_pidfd_open, scp.pid(), 0));
  ASSERT_GE(pidfd, 0) << std::strerror(errno);
  std::optional<int> noDelay;
  std::string refused;
  for (const auto& e : fs::directory_iterator("/proc/" + std::to_string(scp.pid()) + "/fd")) {
    std::error_code ec;
    if (fs::read_symlink(e.path(), ec).string().rfind("socket:", 0) != 0) continue;
    const int fd = static_cast<int>(::syscall(SYS_pidfd_getfd, pidfd, std::stoi(e.path().filename().string()), 0));
    if (fd < 0) {
      refused = std::strerror(errno);
      continue;
    }
    sockaddr_in remote{};
    socklen_t length = sizeof remote;
    if (::getpeername(fd, reinterpret_cast<sockaddr*>(&remote), &length) == 0 && remote.sin_family == AF_INET &&
        ntohs(remote.sin_port) == peer.localPort()) {
      int value = 0;
      socklen_t size = sizeof value;
      if (::getsockopt(fd, IPPROTO_TCP, TCP_NODELAY, &value, &size) == 0) noDelay = value;
    }
    ::close(fd);
  }
  ::close(pidfd);
  ASSERT_TRUE(noDelay) << "the server's end of the association was not found" << (refused.empty() ? "" : ": " + refused);
  EXPECT_NE(*noDelay, 0);
  ASSERT_TRUE(peer.send(RawPeer::releaseRequest()));
  EXPECT_EQ(peer.receivePduType(), 0x06);
}

TEST(Scp, EightConcurrentAssociationsStoreEveryInstanceOnce) {
  ScpUnderTest scp;
  scp.start();
  std::vector<SyntheticSeries> series;
  std::vector<std::vector<fs::path>> files;
  for (int i = 0; i < 8; ++i) {
    series.push_back(seriesNumbered(10 + i, 15));
    files.push_back(ingest::testing::writeSyntheticSeries(series.back(), scp.dir() / ("send" + std::to_string(i))));
  }
  std::vector<std::future<RunResult>> runs;
  for (int i = 0; i < 8; ++i) {
    runs.push_back(std::async(std::launch::async, [&, i] { return scp.storescu(files[static_cast<size_t>(i)]); }));
  }
  for (auto& r : runs) {
    const RunResult result = r.get();
    EXPECT_EQ(successes(storeResponses(result.out + result.err)), 15u) << result.err;
  }
  auto index = scp.openIndex();
  for (const SyntheticSeries& s : series) {
    EXPECT_EQ(index->listSeriesInstances(s.seriesUid).size(), 15u);
    for (int k = 0; k < s.slices; ++k) EXPECT_TRUE(fs::exists(instancePath(scp.archive(), s, k)));
  }
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 8u * 15u);
  EXPECT_EQ(scp.stop(), 0);
}

TEST(Scp, WrongCalledAeAndUnlistedCallingAeAreRejectedAndLogged) {
  ScpUnderTest scp({"stable-seconds=\"1\"", "<allow calling-aet=\"CT01\"/><allow calling-aet=\"CT02\" host=\"10.9.9.9\"/>"});
  scp.start();
  const RunResult wrongCalled = scp.echoscu("CT01", "NOTUS");
  EXPECT_NE(wrongCalled.exitCode, 0);
  EXPECT_NE((wrongCalled.out + wrongCalled.err).find("Called AE Title Not Recognized"), std::string::npos) << wrongCalled.err;
  const RunResult unlisted = scp.echoscu("CT99", "DIVITOR");
  EXPECT_NE(unlisted.exitCode, 0);
  EXPECT_NE((unlisted.out + unlisted.err).find("Calling AE Title Not Recognized"), std::string::npos) << unlisted.err;
  const RunResult wrongHost = scp.echoscu("CT02", "DIVITOR");
  EXPECT_NE(wrongHost.exitCode, 0);
  EXPECT_EQ(scp.echoscu("CT01", "DIVITOR").exitCode, 0);
  const std::string log = scp.log();
  EXPECT_NE(log.find("called AE 'NOTUS' is not ours"), std::string::npos) << log;
  EXPECT_NE(log.find("calling AE 'CT99' from host 127.0.0.1 is not in the allow list"), std::string::npos) << log;
  EXPECT_NE(log.find("calling AE 'CT02' is not allowed from host 127.0.0.1"), std::string::npos) << log;
}

TEST(Scp, BeyondMaxAssociationsATransientRejection) {
  ScpUnderTest scp({"stable-seconds=\"1\" max-associations=\"1\"", ""});
  scp.start({"DIVITOR_FAULT=store-delay-ms:200"});
  const SyntheticSeries s = seriesNumbered(20, 15);
  const std::vector<fs::path> files = ingest::testing::writeSyntheticSeries(s, scp.dir() / "send");
  auto slow = std::async(std::launch::async, [&] { return scp.storescu(files); });
  ASSERT_TRUE(eventually([&] { return countFiles(scp.archive() / "dicom", ".dcm") >= 1; }, std::chrono::seconds(10)));
  const RunResult second = scp.echoscu();
  EXPECT_NE(second.exitCode, 0);
  EXPECT_NE((second.out + second.err).find("Transient"), std::string::npos) << second.out << second.err;
  const RunResult slowResult = slow.get();
  EXPECT_EQ(successes(storeResponses(slowResult.out + slowResult.err)), 15u);
  EXPECT_NE(scp.log().find("refused (transient, local limit exceeded)"), std::string::npos) << scp.log();
  EXPECT_EQ(scp.echoscu().exitCode, 0);  // room again
}

TEST(Scp, DuplicatesUnderRejectPolicy) {
  ScpUnderTest scp({"stable-seconds=\"60\" duplicate-policy=\"reject\"", ""});
  scp.start();
  SyntheticSeries s = seriesNumbered(30, 1);
  const fs::path first = ingest::testing::writeSyntheticInstance(s, 0, scp.dir() / "a.dcm");
  s.fill = 1500;
  const fs::path other = ingest::testing::writeSyntheticInstance(s, 0, scp.dir() / "b.dcm");
  EXPECT_EQ(storeResponses(scp.storescu({first}).err), std::vector<std::string>{"Success"});
  EXPECT_EQ(storeResponses(scp.storescu({first}).err), std::vector<std::string>{"Success"});  // identical: acknowledged
  const auto rejected = storeResponses(scp.storescu({other}).err);
  ASSERT_EQ(rejected.size(), 1u);
  EXPECT_NE(rejected[0].find("Warning"), std::string::npos) << rejected[0];
  const fs::path stored = instancePath(scp.archive(), s, 0);
  const auto r = ingest::readReceivedInstance(stored);
  EXPECT_EQ(ingest::datasetFingerprint(stored, r.datasetOffset),
            ingest::datasetFingerprint(first, ingest::readReceivedInstance(first).datasetOffset));
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 1u);
  EXPECT_NE(scp.log().find("new one rejected"), std::string::npos);
}

TEST(Scp, DuplicatesUnderKeepNewerPolicy) {
  ScpUnderTest scp({"stable-seconds=\"60\" duplicate-policy=\"keep-newer\"", ""});
  scp.start();
  SyntheticSeries s = seriesNumbered(31, 1);
  const fs::path first = ingest::testing::writeSyntheticInstance(s, 0, scp.dir() / "a.dcm");
  s.fill = 1500;
  const fs::path other = ingest::testing::writeSyntheticInstance(s, 0, scp.dir() / "b.dcm");
  EXPECT_EQ(storeResponses(scp.storescu({first}).err), std::vector<std::string>{"Success"});
  EXPECT_EQ(storeResponses(scp.storescu({other}).err), std::vector<std::string>{"Success"});
  const fs::path stored = instancePath(scp.archive(), s, 0);
  EXPECT_EQ(ingest::datasetFingerprint(stored, ingest::readReceivedInstance(stored).datasetOffset),
            ingest::datasetFingerprint(other, ingest::readReceivedInstance(other).datasetOffset));
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 1u);
  EXPECT_NE(scp.log().find("replaced by a newer"), std::string::npos);
}

// A console that pauses between instances (DCMTK's DcmSCU in this process keeps the
// association open): after each response incoming/ holds the one empty file prepared for the
// next C-STORE, that C-STORE is received into it, and the release leaves incoming/ empty.
TEST(Scp, BetweenCStoresTheNextIncomingFileIsPreparedAndTheReleaseRemovesIt) {
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start();
  const SyntheticSeries s = seriesNumbered(60, 2);
  const std::vector<fs::path> files = ingest::testing::writeSyntheticSeries(s, scp.dir() / "send");
  const fs::path incoming = scp.archive() / "incoming";
  const auto onlyFile = [&] {
    std::vector<fs::path> all;
    for (const auto& e : fs::directory_iterator(incoming)) all.push_back(e.path());
    return all.size() == 1 ? all.front() : fs::path();
  };

  DcmSCU scu;
  scu.setAETitle("CT01");
  scu.setPeerHostName("127.0.0.1");
  scu.setPeerPort(static_cast<Uint16>(scp.port()));
  scu.setPeerAETitle("DIVITOR");
  scu.addPresentationContext(UID_CTImageStorage, {UID_LittleEndianExplicitTransferSyntax});
  ASSERT_TRUE(scu.initNetwork().good());
  ASSERT_TRUE(scu.negotiateAssociation().good()) << scp.log();
  const T_ASC_PresentationContextID context = scu.findPresentationContextID(UID_CTImageStorage, "");
  ASSERT_NE(context, 0);

  const auto inode = [](const fs::path& p) {
    struct stat st {};
    return ::stat(p.c_str(), &st) == 0 ? st.st_ino : ino_t{0};
  };
  fs::path prepared;
  ino_t preparedInode = 0;
  for (int k = 0; k < 2; ++k) {
    Uint16 status = 0xFFFF;
    ASSERT_TRUE(scu.sendSTORERequest(context, files[static_cast<size_t>(k)].c_str(), nullptr, status).good()) << scp.log();
    EXPECT_EQ(status, 0x0000) << k;
    const fs::path stored = instancePath(scp.archive(), s, k);
    ASSERT_TRUE(fs::exists(stored)) << k;
    // The rename keeps the inode: the second instance is the file prepared after the first response.
    if (k == 1) {
      EXPECT_EQ(inode(stored), preparedInode) << "C-STORE 2 was not received into " << prepared;
    }
    ASSERT_TRUE(eventually([&] { return !onlyFile().empty() && onlyFile() != prepared; }, std::chrono::seconds(10)))
        << "no file prepared after response " << k;
    prepared = onlyFile();
    preparedInode = inode(prepared);
    EXPECT_EQ(fs::file_size(prepared), 0u);
  }
  ASSERT_TRUE(scu.releaseAssociation().good());
  EXPECT_EQ(countFiles(incoming), 0u) << "the release was acknowledged with a prepared file left";
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 2u);
  EXPECT_EQ(scp.stop(), 0) << scp.log();
}

TEST(Scp, KillDuringTransferLosesNothingAcknowledgedAndLeavesNoPartialFile) {
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start({"DIVITOR_FAULT=store-delay-ms:30"});
  const SyntheticSeries s = seriesNumbered(40, 80);
  const std::vector<fs::path> files = ingest::testing::writeSyntheticSeries(s, scp.dir() / "send");
  auto sending = std::async(std::launch::async, [&] { return scp.storescu(files); });
  ASSERT_TRUE(eventually([&] { return countFiles(scp.archive() / "dicom", ".dcm") >= 20; }, std::chrono::seconds(20)));
  scp.kill9();
  const RunResult sent = sending.get();
  const std::vector<std::string> statuses = storeResponses(sent.out + sent.err);
  ASSERT_LT(statuses.size(), files.size()) << "the kill came too late to test anything";
  ASSERT_GE(statuses.size(), 20u);
  for (const std::string& st : statuses) EXPECT_EQ(st, "Success");

  scp.start();
  EXPECT_EQ(countFiles(scp.archive() / "incoming"), 0u);
  auto index = scp.openIndex();
  for (size_t k = 0; k < statuses.size(); ++k) {  // every acknowledged instance: on disk and indexed
    EXPECT_TRUE(fs::exists(instancePath(scp.archive(), s, static_cast<int>(k)))) << k;
    EXPECT_TRUE(index->findInstance(s.sopUid(static_cast<int>(k)))) << k;
  }
  for (const auto& e : fs::recursive_directory_iterator(scp.archive())) {  // no partial file anywhere
    if (!e.is_regular_file()) continue;
    EXPECT_NE(e.path().extension(), ".part") << e.path();
    if (e.path().extension() == ".dcm") {
      EXPECT_NO_THROW(ingest::readReceivedInstance(e.path())) << e.path();
    }
  }
  EXPECT_EQ(index->listSeriesInstances(s.seriesUid).size(), countFiles(scp.archive() / "dicom", ".dcm"));
  // The scanner resends the rest; the series is then whole.
  const RunResult resent = scp.storescu(files);
  EXPECT_EQ(successes(storeResponses(resent.out + resent.err)), files.size());
  EXPECT_EQ(index->listSeriesInstances(s.seriesUid).size(), files.size());
}

TEST(Scp, InjectedWriteFailureAnswersA700AndKeepsServing) {
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start({"DIVITOR_FAULT=write-fail-after:2,write-fail-count:3"});
  const SyntheticSeries s = seriesNumbered(50, 5), t = seriesNumbered(51, 4);
  // -nh: storescu would otherwise stop at the first failure.
  const RunResult first = scp.storescu(ingest::testing::writeSyntheticSeries(s, scp.dir() / "s"), {"-nh"});
  const std::vector<std::string> statuses = storeResponses(first.out + first.err);
  ASSERT_EQ(statuses.size(), 5u) << "exit " << first.exitCode << "\n" << first.out << first.err << scp.log();
  EXPECT_EQ(successes(statuses), 2u);
  for (size_t k = 2; k < 5; ++k) EXPECT_NE(statuses[k].find("Refused: OutOfResources"), std::string::npos) << statuses[k];
  EXPECT_EQ(scp.echoscu().exitCode, 0);
  const RunResult second = scp.storescu(ingest::testing::writeSyntheticSeries(t, scp.dir() / "t"));
  EXPECT_EQ(successes(storeResponses(second.out + second.err)), 4u);
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 6u);
  EXPECT_EQ(countFiles(scp.archive() / "incoming"), 0u);
  EXPECT_NE(scp.log().find("A700"), std::string::npos);
  EXPECT_TRUE(scp.running());
}

TEST(Scp, GarbageOnTheSocketAndMalformedDatasetsDoNotStopIt) {
  ScpUnderTest scp({"stable-seconds=\"60\"", ""});
  scp.start();
  std::mt19937 rng(5);
  std::string garbage(4096, '\0');
  for (char& c : garbage) c = static_cast<char>(rng());
  sendRaw(scp.port(), garbage);
  // An A-ASSOCIATE-RQ header announcing an absurd length, then nothing.
  sendRaw(scp.port(), std::string("\x01\x00\x7f\xff\xff\xff", 6));
  sendRaw(scp.port(), std::string("\x01\x00\x00\x00\x00\x10", 6) + std::string(16, 'A'));
  EXPECT_EQ(scp.echoscu().exitCode, 0);

  // A dataset whose Series Instance UID cannot be a path part, and one without it.
  SyntheticSeries bad = seriesNumbered(60, 1);
  bad.seriesUid = "1.2.3..4";
  const fs::path badUid = ingest::testing::writeSyntheticInstance(bad, 0, scp.dir() / "bad-uid.dcm");
  const auto refused = storeResponses(scp.storescu({badUid}).err);
  ASSERT_EQ(refused.size(), 1u);
  EXPECT_NE(refused[0].find("Error: CannotUnderstand"), std::string::npos) << refused[0];
  EXPECT_EQ(countFiles(scp.archive() / "dicom", ".dcm"), 0u);

  const SyntheticSeries good = seriesNumbered(61, 3);
  const RunResult after = scp.storescu(ingest::testing::writeSyntheticSeries(good, scp.dir() / "good"));
  EXPECT_EQ(successes(storeResponses(after.out + after.err)), 3u);
  EXPECT_TRUE(scp.running());
}

TEST(Scp, GracefulStopOnSigterm) {
  ScpUnderTest scp;
  scp.start();
  EXPECT_EQ(scp.echoscu().exitCode, 0);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(scp.stop(), 0);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(5));
  EXPECT_NE(scp.log().find("stopped"), std::string::npos);
}

TEST(Scp, SeriesCompletionAndBatchForATwoSeriesExam) {
  ScpUnderTest scp;
  scp.start();
  SyntheticSeries upper = seriesNumbered(70, 12, "Maxillary cast"), lower = upper;
  lower.seriesUid = upper.studyUid + ".2";
  lower.description = "Mandible cast";
  const RunResult a = scp.storescu(ingest::testing::writeSyntheticSeries(upper, scp.dir() / "u"));
  const RunResult b = scp.storescu(ingest::testing::writeSyntheticSeries(lower, scp.dir() / "l"));
  ASSERT_EQ(successes(storeResponses(a.err + b.err)), 24u);
  const fs::path batchFile = scp.archive() / "spool" / "pending" / "ACC70.render.xml";
  ASSERT_TRUE(eventually([&] { return fs::exists(batchFile); }, std::chrono::seconds(15))) << scp.log();
  const std::string xml = divitor::testing::readFile(batchFile);
  EXPECT_NE(xml.find("code=\"ACC70\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("role=\"maxillary\" series-uid=\"" + upper.seriesUid + "\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("role=\"mandible\" series-uid=\"" + lower.seriesUid + "\""), std::string::npos) << xml;
  EXPECT_TRUE(fs::exists(scp.archive() / "dicom" / upper.studyUid / upper.seriesUid / "series.xml"));
  auto index = scp.openIndex();  // the job row follows the batch file
  EXPECT_TRUE(eventually([&] { return index->listRenderJobs(archive::JobState::Pending).size() == 1; },
                         std::chrono::seconds(5)));
}

// The phantom exam as the lab scans it (`divitor phantom --pair` / `--single-series`).
fs::path phantomExam(const ScpUnderTest& scp, const std::string& mode) {
  fs::path divitor;
  try {
    divitor = divitor::testing::binaryPath("divitor");
  } catch (const std::exception&) {
    return {};
  }
  const fs::path out = scp.dir() / ("phantom" + mode);
  const RunResult made = divitor::testing::run({divitor.string(), "phantom", mode, "--size", "256", "--spacing", "0.8",
                                                "--out", out.string()});
  EXPECT_EQ(made.exitCode, 0) << made.err;
  return out;
}

std::vector<fs::path> dicomFilesUnder(const fs::path& dir) {
  std::vector<fs::path> files;
  for (const auto& e : fs::recursive_directory_iterator(dir)) {
    if (e.is_regular_file() && e.path().extension() == ".dcm") files.push_back(e.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::string pendingBatch(const ScpUnderTest& scp) {
  const fs::path pending = scp.archive() / "spool" / "pending";
  if (!fs::exists(pending)) return {};
  for (const auto& e : fs::directory_iterator(pending)) {
    if (e.path().extension() == ".xml") return divitor::testing::readFile(e.path());
  }
  return {};
}

// Sends a phantom exam written by `divitor phantom MODE` and returns the batch file the
// SCP writes for it.
std::string batchForPhantom(ScpUnderTest& scp, const char* mode) {
  const fs::path exam = phantomExam(scp, mode);
  EXPECT_FALSE(exam.empty()) << "divitor phantom " << mode << " failed";
  if (exam.empty()) return {};
  scp.start();
  const std::vector<fs::path> files = dicomFilesUnder(exam);
  const RunResult sent = scp.storescu(files);
  EXPECT_EQ(successes(storeResponses(sent.out + sent.err)), files.size()) << sent.err;
  std::string xml;
  EXPECT_TRUE(eventually([&] { return !(xml = pendingBatch(scp)).empty(); }, std::chrono::seconds(60))) << scp.log();
  return xml;
}

TEST(Scp, PhantomPairBecomesATwoSeriesBatch) {
  ScpUnderTest scp;
  const std::string xml = batchForPhantom(scp, "--pair");
  EXPECT_NE(xml.find("role=\"maxillary\""), std::string::npos) << xml;
  EXPECT_NE(xml.find("role=\"mandible\""), std::string::npos) << xml;
  EXPECT_EQ(xml.find("role=\"both\""), std::string::npos) << xml;
}

TEST(Scp, PhantomSingleSeriesIsSplitAtTheAirGap) {
  ScpUnderTest scp;
  const std::string xml = batchForPhantom(scp, "--single-series");
  EXPECT_NE(xml.find("role=\"both\""), std::string::npos) << xml;
  EXPECT_NE(scp.log().find("split at slice"), std::string::npos) << scp.log();
}

TEST(Scp, ARestartBetweenLastInstanceAndStableTimeStillCompletesTheSeries) {
  ScpUnderTest scp({"stable-seconds=\"2\"", ""});
  scp.start();
  const SyntheticSeries s = seriesNumbered(80, 10, "Mandible");
  ASSERT_EQ(successes(storeResponses(scp.storescu(ingest::testing::writeSyntheticSeries(s, scp.dir() / "s")).err)), 10u);
  scp.kill9();  // before the 2 s have passed
  {
    auto index = scp.openIndex();
    ASSERT_EQ(index->findSeries(s.seriesUid)->state, archive::SeriesState::Receiving);
  }
  scp.start();
  const fs::path header = scp.archive() / "dicom" / s.studyUid / s.seriesUid / "series.xml";
  EXPECT_TRUE(eventually([&] { return fs::exists(header); }, std::chrono::seconds(15))) << scp.log();
  auto index = scp.openIndex();
  EXPECT_EQ(index->findSeries(s.seriesUid)->state, archive::SeriesState::Complete);
}

}  // namespace divitor::scp::testing
