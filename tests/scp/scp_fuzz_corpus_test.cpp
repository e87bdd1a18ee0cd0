// The fuzzers' corpora (fuzz/corpus) replayed through their entry functions under the
// normal build: every recorded session and every dataset seed (findings' reproducers
// included) runs without a crash or a broken promise, and the real captures do what they
// did against the daemon.
#include <gtest/gtest.h>

#include <cstdlib>
#include <optional>
#include <span>

#include <algorithm>
#include <filesystem>
#include <string>
#include <vector>

#include "fuzz/received_dataset.h"
#include "fuzz/scp_session.h"
#include "core/dicom/associate_request.h"
#include "tests/scp/raw_peer.h"
#include "tests/testing/testing.h"

namespace {

namespace fs = std::filesystem;
using divitor::fuzz::ReceivedDataset;
using divitor::fuzz::ScpSession;

std::vector<fs::path> corpus(const std::string& name) {
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(divitor::testing::sourceDir() / "fuzz" / "corpus" / name)) {
    if (entry.is_regular_file()) files.push_back(entry.path());
  }
  std::sort(files.begin(), files.end());
  return files;
}

std::vector<std::uint8_t> bytesOf(const fs::path& file) {
  const std::string s = divitor::testing::readFile(file);
  return {s.begin(), s.end()};
}

fs::path seed(const std::string& corpusName, const std::string& file) {
  return divitor::testing::sourceDir() / "fuzz" / "corpus" / corpusName / file;
}

class FuzzCorpus : public ::testing::Test {
 protected:
  divitor::testing::TempDir dir_{"divitor-fuzz-corpus"};
};

TEST_F(FuzzCorpus, EverySessionRunsThroughTheScpAndLeavesNothingBehind) {
  ScpSession session(dir_ / "scp");
  const std::vector<fs::path> files = corpus("scp-session");
  ASSERT_GE(files.size(), 10u);
  for (const fs::path& file : files) {
    const std::vector<std::uint8_t> bytes = bytesOf(file);
    const divitor::fuzz::SessionResult result = session.run(bytes);
    EXPECT_EQ(result.violation, "") << file.filename();
  }
}

TEST_F(FuzzCorpus, TheRecordedEchoIsAcceptedAnsweredAndReleased) {
  ScpSession session(dir_ / "scp");
  const divitor::fuzz::SessionResult result = session.run(bytesOf(seed("scp-session", "echoscu")));
  EXPECT_EQ(result.violation, "");
  // A-ASSOCIATE-AC, the C-ECHO-RSP in one P-DATA-TF, A-RELEASE-RP.
  EXPECT_EQ(result.answerPduTypes(), (std::vector<int>{0x02, 0x04, 0x06}));
}

TEST_F(FuzzCorpus, TheRecordedEchoToAnotherCalledAeIsRejected) {
  ScpSession session(dir_ / "scp");
  const divitor::fuzz::SessionResult result = session.run(bytesOf(seed("scp-session", "echoscu-wrong-called-ae")));
  EXPECT_EQ(result.answerPduTypes(), (std::vector<int>{0x03}));
}

TEST_F(FuzzCorpus, EachRecordedStoreIsStoredOnceAndRemovedAfterTheSession) {
  ScpSession session(dir_ / "scp");
  for (const char* name : {"storescu-ct16", "storescu-ct16-implicit", "storescu-ct16-big-endian", "storescu-ct16-deflate",
                           "storescu-ct16-jpeg-lossless", "storescu-ct16x2-rle"}) {
    const divitor::fuzz::SessionResult result = session.run(bytesOf(seed("scp-session", name)));
    EXPECT_EQ(result.violation, "") << name;
    EXPECT_EQ(result.stored, 1) << name;
  }
  // Sent again: stored again, because the harness emptied the archive after each session.
  EXPECT_EQ(session.run(bytesOf(seed("scp-session", "storescu-ct16"))).stored, 1);
  EXPECT_EQ(session.run(bytesOf(seed("scp-session", "storescu-two-files-pdu-4096"))).stored, 2);
}

TEST_F(FuzzCorpus, ASocketDcmtkCannotSetUpIsClosedNotLeaked) {
  // DCMTK returns before it takes the socket over when a setsockopt or getpeername fails
  // (on TCP: a peer that resets right after its request). With TCP_NODELAY set, its
  // setsockopt fails on the harness's socket pair every time: the server must close the
  // socket itself (it used to leak it, and the peer waited for an end that never came).
  ScpSession session(dir_ / "scp");
  ::setenv("TCP_NODELAY", "1", 1);
  const divitor::fuzz::SessionResult result = session.run(bytesOf(seed("scp-session", "echoscu")));
  ::unsetenv("TCP_NODELAY");
  EXPECT_EQ(result.violation, "");
  EXPECT_EQ(result.answerBytes, 0u);
  EXPECT_EQ(session.run(bytesOf(seed("scp-session", "echoscu"))).answerPduTypes(), (std::vector<int>{0x02, 0x04, 0x06}));
}

TEST_F(FuzzCorpus, AMalformedAssociateRequestIsAbortedBeforeDcmtkParsesIt) {
  // The session fuzzer's first finding: a presentation context whose sub-items run past it,
  // which DCMTK 3.6.7 refuses leaking 32 bytes per request (LeakSanitizer, in LST_Create
  // under DUL_ReceiveAssociationRQ). It is now refused with an A-ABORT before DCMTK.
  ScpSession session(dir_ / "scp");
  // The second: a presentation context holding a sub-item of type 0x00 (272 bytes leaked).
  // The third: a calling AE title of NULs and control characters, which DCMTK reads as ''
  // and accepts, then leaks 64 bytes failing to acknowledge (DUL_AcknowledgeAssociationRQ).
  for (const char* name : {"finding-dcmtk-leak-malformed-presentation-context",
                           "finding-dcmtk-leak-unknown-presentation-context-sub-item",
                           "finding-dcmtk-leak-calling-ae-without-a-title"}) {
    const divitor::fuzz::SessionResult result = session.run(bytesOf(seed("scp-session", name)));
    EXPECT_EQ(result.violation, "") << name;
    EXPECT_EQ(result.answerPduTypes(), (std::vector<int>{0x07})) << name;
  }
}

TEST(AssociateRequestDefect, EveryRecordedRequestIsWellFormed) {
  // Every A-ASSOCIATE-RQ the recorded echoscu and storescu sessions start with (up to 128
  // presentation contexts, user information with maximum length, implementation UID and
  // version name) passes the check; a false refusal would lock a real scanner out.
  for (const fs::path& file : corpus("scp-session")) {
    const std::string name = file.filename().string();
    if (name.rfind("echoscu", 0) != 0 && name.rfind("storescu", 0) != 0) continue;  // the recorded ones
    const std::vector<std::uint8_t> bytes = bytesOf(file);
    ASSERT_GE(bytes.size(), 6u);
    const std::size_t length = (std::size_t{bytes[2]} << 24) | (std::size_t{bytes[3]} << 16) | (std::size_t{bytes[4]} << 8) | bytes[5];
    ASSERT_LE(length + 6, bytes.size()) << file.filename();
    const std::span<const std::uint8_t> pdu(bytes.data(), length + 6);
    EXPECT_EQ(divitor::dicom::associateRequestProblem(pdu), "") << file.filename();
  }
}

TEST(AssociateRequestDefect, AeTitlesAndItemsThatDoNotNestAreNamed) {
  using divitor::scp::testing::RawPeer;
  const std::string good = RawPeer::associateRequest("CT01", "DIVITOR");
  const auto check = [](const std::string& pdu) {
    return divitor::dicom::associateRequestProblem(
        std::span<const unsigned char>(reinterpret_cast<const unsigned char*>(pdu.data()), pdu.size()));
  };
  EXPECT_EQ(check(good), "");
  // The presentation context item (0x20) follows the 21-byte application context item.
  const std::size_t context = 6 + 68 + 4 + 21;
  ASSERT_EQ(static_cast<unsigned char>(good[context]), 0x20);
  std::string longer = good;
  longer[context + 3] = static_cast<char>(longer[context + 3] + 1);  // one byte more than there is before the next item
  EXPECT_NE(check(longer).find("a truncated item header in a presentation context"), std::string::npos) << check(longer);
  // A presentation context starts with its abstract syntax (0x30): here it is made a
  // transfer syntax (0x40), as the second fuzzer finding had a sub-item of type 0x00.
  std::string transferFirst = good;
  ASSERT_EQ(static_cast<unsigned char>(transferFirst[context + 8]), 0x30);
  transferFirst[context + 8] = '\x40';
  EXPECT_NE(check(transferFirst).find("0 abstract syntax(es)"), std::string::npos) << check(transferFirst);
  std::string unknownSub = good;
  unknownSub[context + 8] = '\x00';
  EXPECT_NE(check(unknownSub).find("holds sub-item 0x00"), std::string::npos) << check(unknownSub);
  // AE titles (the third finding): not all spaces, no control characters; the called AE
  // title is PDU bytes 10-25, the calling AE title 26-41.
  std::string blankCalling = good;
  blankCalling.replace(26, 16, std::string(16, ' '));
  EXPECT_NE(check(blankCalling).find("the calling AE title is all spaces"), std::string::npos) << check(blankCalling);
  std::string nulCalled = good;
  nulCalled[12] = '\0';
  EXPECT_NE(check(nulCalled).find("the called AE title holds byte 0x00 at byte 12"), std::string::npos) << check(nulCalled);
  std::string backslash = good;
  backslash[27] = '\\';
  EXPECT_NE(check(backslash).find("the calling AE title holds byte 0x5c"), std::string::npos) << check(backslash);
}

TEST_F(FuzzCorpus, ATruncatedStoreStoresNothing) {
  ScpSession session(dir_ / "scp");
  std::vector<std::uint8_t> bytes = bytesOf(seed("scp-session", "storescu-ct16"));
  bytes.resize(bytes.size() - 200);  // the end of the dataset and the release never come
  const divitor::fuzz::SessionResult result = session.run(bytes);
  EXPECT_EQ(result.violation, "");
  EXPECT_EQ(result.stored, 0);
}

TEST_F(FuzzCorpus, EveryDatasetSeedRunsThroughTheStoreAndLeavesNothingBehind) {
  ReceivedDataset target(dir_ / "dataset");
  const std::vector<fs::path> files = corpus("received-dataset");
  ASSERT_GE(files.size(), 40u);
  for (const fs::path& file : files) {
    const divitor::fuzz::DatasetResult result = target.run(bytesOf(file));
    EXPECT_EQ(result.violation, "") << file.filename();
  }
}

TEST_F(FuzzCorpus, GeneratedDatasetSeedsMeetTheirOutcomes) {
  ReceivedDataset target(dir_ / "dataset");
  const auto outcome = [&](const std::string& name) { return target.run(bytesOf(seed("received-dataset", name))); };
  for (const char* name : {"valid-explicit", "valid-implicit", "valid-big-endian", "valid-deflated", "nested-64-at-the-limit",
                           "file-ct16", "dataset-ct16"}) {
    EXPECT_EQ(outcome(name).outcome, "stored") << name << ": " << outcome(name).message;
  }
  for (const char* name : {"nested-65-past-the-limit", "nested-65-implicit", "nested-300-big-endian", "un-sequence-65-deep"}) {
    const divitor::fuzz::DatasetResult r = outcome(name);
    EXPECT_EQ(r.outcome, "unreadable") << name;
    EXPECT_NE(r.message.find("depth"), std::string::npos) << name << ": " << r.message;
  }
  for (const char* name : {"length-near-4-gib", "length-past-the-end", "implicit-length-past-the-end", "unclosed-sequence",
                           "uid-with-nul", "uid-empty-study"}) {
    EXPECT_EQ(outcome(name).outcome, "unreadable") << name << ": " << outcome(name).message;
  }
  EXPECT_EQ(outcome("uid-outside-alphabet").outcome, "cannot-understand");
}

}  // namespace
