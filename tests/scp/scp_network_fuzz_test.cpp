// The network path fuzzed: the real divitor-scp gets sessions of mutated PDUs
// (tests/scp/network_mutator.h) from four peers at once, while a fifth checks that it still
// answers a C-ECHO. Afterwards it must still store a valid series, stop cleanly, leave
// nothing half-received, and have stored only files DIVITOR's reader opens.
//   DIVITOR_NETFUZZ_SESSIONS=N  sessions (default 1200, the CI run; bench/netfuzz runs more)
//   DIVITOR_NETFUZZ_SECONDS=S   or run for S seconds instead
//   DIVITOR_NETFUZZ_SEED=N      first session seed (session i uses N + i)
#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdlib>
#include <fstream>
#include <iostream>
#include <mutex>
#include <thread>

#include "core/dicom/instance_file.h"
#include "core/error/error.h"
#include "tests/ingest/nested_dataset.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/scp/network_mutator.h"
#include "tests/scp/raw_peer.h"
#include "tests/scp/scp_harness.h"

namespace divitor::scp::testing {

namespace {

using Clock = std::chrono::steady_clock;

std::uint64_t envNumber(const char* name, std::uint64_t fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::strtoull(v, nullptr, 10) : fallback;
}

// An association, a C-ECHO and the release, as a scanner's echoscu would: "" when all
// were answered, else what went wrong.
std::string rawEcho(int port) {
  RawPeer peer(port);
  if (!peer.connected()) return "cannot connect";
  if (!peer.send(RawPeer::associateRequest("CT01", "DIVITOR"))) return "cannot send A-ASSOCIATE-RQ";
  if (const int t = peer.receivePduType(); t != 0x02) return "A-ASSOCIATE-RQ answered by PDU type " + std::to_string(t);
  if (!peer.send(RawPeer::pdv(0x03, RawPeer::cEchoCommand()))) return "cannot send C-ECHO-RQ";
  if (const int t = peer.receivePduType(); t != 0x04) return "C-ECHO-RQ answered by PDU type " + std::to_string(t);
  if (!peer.send(RawPeer::releaseRequest())) return "cannot send A-RELEASE-RQ";
  if (const int t = peer.receivePduType(); t != 0x06) return "A-RELEASE-RQ answered by PDU type " + std::to_string(t);
  return "";
}

std::string tail(const std::string& text, std::size_t n) { return text.size() > n ? text.substr(text.size() - n) : text; }

// The dataset of a Part 10 file (explicit VR little endian): what follows its meta group.
std::string datasetOf(const fs::path& file) {
  const std::string bytes = divitor::testing::readFile(file);
  if (bytes.size() < 144 || bytes.compare(128, 4, "DICM") != 0) throw std::runtime_error("not Part 10: " + file.string());
  const auto at = [&](std::size_t i) { return static_cast<std::uint32_t>(static_cast<unsigned char>(bytes[i])); };
  const std::uint32_t metaLength = at(140) | (at(141) << 8) | (at(142) << 16) | (at(143) << 24);  // (0002,0000) UL
  return bytes.substr(144 + metaLength);
}

// The sessions' valid transcripts before mutation: a C-ECHO, a C-STORE of a CT slice (one
// of 16, so some arrive twice and meet the duplicate policy), or of a private dataset with
// sequences nested 1-4 deep.
class Transcripts {
 public:
  explicit Transcripts(const fs::path& dir) {
    ingest::testing::SyntheticSeries ct;
    ct.studyUid = "1.2.826.0.1.3680043.10.78";
    ct.seriesUid = ct.studyUid + ".2";
    ct.slices = 16;
    for (int k = 0; k < ct.slices; ++k) {
      const fs::path file = ingest::testing::writeSyntheticInstance(ct, k, dir / ("ct" + std::to_string(k) + ".dcm"));
      ct_.push_back({ct.sopUid(k), datasetOf(file)});
    }
  }
  std::vector<std::string> of(std::uint64_t seed) const {
    if (seed % 3 == 0) return echoTranscript();
    if (seed % 3 == 1) {
      const auto& [uid, dataset] = ct_[(seed / 3) % ct_.size()];
      return storeTranscript("1.2.840.10008.5.1.4.1.1.2", uid, dataset);
    }
    ingest::testing::NestedSpec spec;
    spec.depth = 1 + static_cast<int>(seed % 4);
    spec.definedLengths = seed % 2 == 0;
    spec.sopInstanceUid = "1.2.826.0.1.3680043.10.78.1." + std::to_string(seed);
    spec.studyUid = "1.2.826.0.1.3680043.10.78";
    spec.seriesUid = "1.2.826.0.1.3680043.10.78.1";
    return storeTranscript(spec.sopClassUid, spec.sopInstanceUid, ingest::testing::nestedDatasetBytes(spec));
  }

 private:
  std::vector<std::pair<std::string, std::string>> ct_;  // SOP instance UID, dataset
};

// Sends the session, reads whatever the server answers until it closes or is silent for
// 50 ms, then closes.
void runSession(int port, const MutatedSession& s) {
  RawPeer peer(port);
  if (!peer.connected()) return;
  std::size_t at = 0;
  for (const std::size_t n : s.chunks) {
    if (!peer.send(s.bytes.substr(at, n))) break;
    at += n;
  }
  peer.drain(std::chrono::milliseconds(50));
}

std::uint64_t residentKiB(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/status");
  std::string line;
  while (std::getline(in, line))
    if (line.rfind("VmRSS:", 0) == 0) return std::strtoull(line.c_str() + 6, nullptr, 10);
  return 0;
}

}  // namespace

// DCMTK allocates a command element's value for its claimed length before the bytes arrive
// (DcmElement::newValueField: 4 GiB for a length of 0xfffffffe). Outside the sanitizers that
// is virtual memory nobody touches; under ASan the allocation and its shadow take seconds and
// gigabytes. Sanitized, such allocations fail instead (as on a host with a memory limit), and
// DCMTK's nothrow new turns that into a failed read of the command: the path under test.
#if defined(__SANITIZE_ADDRESS__)
constexpr bool kSanitized = true;
#else
constexpr bool kSanitized = false;
#endif

TEST(ScpNetworkFuzz, MutatedSessionsNeverStopTheServerNorLeaveWrongData) {
  if (kSanitized) {
    const char* given = std::getenv("ASAN_OPTIONS");
    ::setenv("ASAN_OPTIONS", (std::string(given ? given : "") + ":allocator_may_return_null=1:max_allocation_size_mb=256").c_str(), 1);
  }
  ScpUnderTest scp({"stable-seconds=\"1\" max-connections-per-host=\"64\" artim-timeout=\"2s\" idle-timeout=\"2s\"", ""});
  scp.start();
  ASSERT_EQ(rawEcho(scp.port()), "") << scp.log();
  const std::uint64_t sessions = envNumber("DIVITOR_NETFUZZ_SESSIONS", 1200);
  const std::uint64_t seconds = envNumber("DIVITOR_NETFUZZ_SECONDS", 0);
  const std::uint64_t firstSeed = envNumber("DIVITOR_NETFUZZ_SEED", 1);
  const auto deadline = Clock::now() + std::chrono::seconds(seconds);
  const int pid = scp.pid();
  const Transcripts transcripts(scp.dir());

  std::atomic<std::uint64_t> next{0}, sent{0}, bytes{0};
  std::atomic<bool> stop{false};
  std::vector<std::thread> peers;
  for (int t = 0; t < 4; ++t)
    peers.emplace_back([&] {
      while (!stop) {
        const std::uint64_t i = next++;
        if (seconds ? Clock::now() >= deadline : i >= sessions) break;
        const MutatedSession s = mutateSession(transcripts.of(firstSeed + i), firstSeed + i);
        runSession(scp.port(), s);
        ++sent;
        bytes += s.bytes.size();
      }
    });

  // Meanwhile: the server answers a C-ECHO every second, and its memory stays flat.
  std::uint64_t checks = 0, lastChecked = 0, rssFirst = 0, rssMax = 0;
  double worstEcho = 0;
  std::string failure;
  while (true) {
    const bool finished = seconds ? Clock::now() >= deadline : next.load() >= sessions;
    if (!scp.running()) {
      failure = "the server died after session seeds " + std::to_string(firstSeed + lastChecked) + ".." +
                std::to_string(firstSeed + next.load());
      break;
    }
    const auto t0 = Clock::now();
    if (const std::string echo = rawEcho(scp.port()); !echo.empty()) {
      failure = "C-ECHO check: " + echo + ", after session seeds " + std::to_string(firstSeed + lastChecked) + ".." +
                std::to_string(firstSeed + next.load());
      break;
    }
    worstEcho = std::max(worstEcho, std::chrono::duration<double>(Clock::now() - t0).count());
    lastChecked = next.load();
    const std::uint64_t rss = residentKiB(pid);
    if (++checks == 3) rssFirst = rss;  // after the first sessions' allocations
    rssMax = std::max(rssMax, rss);
    if (finished) break;
    std::this_thread::sleep_for(std::chrono::seconds(1));
  }
  stop = true;
  for (auto& t : peers) t.join();
  std::cout << "network fuzz: " << sent << " sessions, " << bytes / 1024 << " KiB sent, seeds " << firstSeed << ".."
            << firstSeed + sent - 1 << "; " << checks << " C-ECHO checks, worst " << worstEcho
            << " s; server RSS " << rssFirst / 1024 << " MiB after the start, " << rssMax / 1024 << " MiB at most\n";
  ASSERT_TRUE(failure.empty()) << failure << "\n" << tail(scp.log(), 30000);
  EXPECT_LT(worstEcho, 5.0) << "a C-ECHO waited behind the fuzzing peers";
  // Flat memory: a leak per session would grow with the number of sessions. (Not under
  // ASan: its quarantine keeps freed memory on purpose; LeakSanitizer checks leaks there.)
  if (!kSanitized) {
    EXPECT_LT(rssMax, rssFirst + 64 * 1024) << "RSS grew from " << rssFirst << " KiB to " << rssMax << " KiB\n"
                                          << tail(scp.log(), 30000);
  }

  // Still a working node: a valid series is stored whole.
  ingest::testing::SyntheticSeries valid;
  valid.studyUid = "1.2.826.0.1.3680043.10.79";
  valid.seriesUid = valid.studyUid + ".1";
  valid.slices = 3;
  const RunResult store = scp.storescu(ingest::testing::writeSyntheticSeries(valid, scp.dir() / "valid"));
  const auto statuses = storeResponses(store.out + store.err);
  EXPECT_EQ(std::count(statuses.begin(), statuses.end(), "Success"), 3) << store.err;
  EXPECT_EQ(scp.stop(), 0) << "a clean stop\n" << tail(scp.log(), 30000);

  // Nothing half-received is left. The SCP stores what parses as received (a mutated
  // dataset may still be valid DICOM); DIVITOR's image reader then opens each stored file
  // or refuses it with an error naming it, never anything else.
  EXPECT_EQ(countFiles(scp.archive() / "incoming"), 0u);
  size_t stored = 0, images = 0;
  for (const auto& e : fs::recursive_directory_iterator(scp.archive() / "dicom")) {
    if (!e.is_regular_file()) continue;
    ++stored;
    try {
      dicom::InstanceFile::open(e.path()).header();
      ++images;
    } catch (const Error& error) {
      EXPECT_NE(std::string(error.what()).find(e.path().string()), std::string::npos) << error.what();
    }
  }
  EXPECT_GE(images, 3u);
  std::cout << "network fuzz: " << stored << " instances stored, " << images
            << " of them images DIVITOR reads (the valid series, CT slices whose mutation left them valid)\n";
}

}  // namespace divitor::scp::testing
