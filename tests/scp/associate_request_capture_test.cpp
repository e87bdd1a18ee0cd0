// The framing check the SCP puts before DCMTK's A-ASSOCIATE-RQ parser
// (core/dicom/associate_request.h) on the requests real clients send: DCMTK's SCUs of every
// kind (verification, storage with many transfer syntaxes, query/retrieve, C-GET with its
// SCP/SCU role selection items), each captured on a loopback listener of the test's own.
#include <arpa/inet.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdint>
#include <filesystem>
#include <string>
#include <thread>
#include <vector>

#include "core/dicom/associate_request.h"
#include "tests/ingest/synthetic_series.h"
#include "tests/testing/testing.h"

namespace divitor::testing {
namespace {

namespace fs = std::filesystem;

// The first PDU a client sends to a listener that never answers; "" when none came.
std::vector<unsigned char> captureRequest(const std::vector<std::string>& client) {
  const int listener = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
  socklen_t len = sizeof addr;
  if (::bind(listener, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(listener, 1) != 0 ||
      ::getsockname(listener, reinterpret_cast<sockaddr*>(&addr), &len) != 0) {
    ::close(listener);
    return {};
  }
  std::vector<std::string> argv = client;
  for (std::string& a : argv)
    if (a == "PORT") a = std::to_string(ntohs(addr.sin_port));
  std::thread peer([argv] { run(argv, std::chrono::seconds(20), {"TCP_NODELAY=1"}); });
  std::vector<unsigned char> pdu;
  timeval tv{15, 0};
  ::setsockopt(listener, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
  const int fd = ::accept(listener, nullptr, nullptr);
  if (fd >= 0) {
    ::setsockopt(fd, SOL_SOCKET, SO_RCVTIMEO, &tv, sizeof tv);
    auto readExactly = [&](std::size_t n) {
      const std::size_t at = pdu.size();
      pdu.resize(at + n);
      for (std::size_t got = 0; got < n;) {
        const ssize_t r = ::recv(fd, pdu.data() + at + got, n - got, 0);
        if (r <= 0) return false;
        got += static_cast<std::size_t>(r);
      }
      return true;
    };
    if (readExactly(6)) {
      const std::uint32_t length = (std::uint32_t{pdu[2]} << 24) | (std::uint32_t{pdu[3]} << 16) |
                                   (std::uint32_t{pdu[4]} << 8) | pdu[5];
      if (length > 1u << 20 || !readExactly(length)) pdu.clear();
    } else {
      pdu.clear();
    }
    ::close(fd);  // the client gives up: nothing answered
  }
  ::close(listener);
  peer.join();
  return pdu;
}

// The user information sub-item types of a well-framed request.
std::vector<unsigned> userItemTypes(const std::vector<unsigned char>& pdu) {
  std::vector<unsigned> types;
  auto length = [&](std::size_t at) { return (std::size_t{pdu[at + 2]} << 8) | pdu[at + 3]; };
  for (std::size_t at = 74; at + 4 <= pdu.size(); at += 4 + length(at))
    if (pdu[at] == 0x50)
      for (std::size_t sub = at + 4; sub + 4 <= at + 4 + length(at); sub += 4 + length(sub)) types.push_back(pdu[sub]);
  return types;
}

TEST(AssociateRequestCapture, EveryDcmtkClientsRequestIsWellFramed) {
  TempDir dir;
  ingest::testing::SyntheticSeries ct;
  ct.studyUid = "1.2.826.0.1.3680043.10.80";
  ct.seriesUid = ct.studyUid + ".1";
  ct.slices = 1;
  const fs::path file = ingest::testing::writeSyntheticInstance(ct, 0, dir.path() / "ct.dcm");
  const std::vector<std::vector<std::string>> clients{
      {"echoscu", "-aec", "DIVITOR", "127.0.0.1", "PORT"},
      {"storescu", "-aec", "DIVITOR", "127.0.0.1", "PORT", file.string()},
      {"storescu", "-xb", "-aec", "DIVITOR", "127.0.0.1", "PORT", file.string()},   // every uncompressed syntax
      {"storescu", "-xv", "-aec", "DIVITOR", "127.0.0.1", "PORT", file.string()},   // JPEG 2000 lossless
      {"storescu", "-R", "-aec", "DIVITOR", "127.0.0.1", "PORT", file.string()},    // only the file's classes
      {"storescu", "--propose-lossless", "-aec", "DIVITOR", "127.0.0.1", "PORT", file.string()},
      {"findscu", "-S", "-aec", "DIVITOR", "-k", "QueryRetrieveLevel=STUDY", "127.0.0.1", "PORT"},
      {"movescu", "-S", "-aec", "DIVITOR", "-k", "QueryRetrieveLevel=STUDY", "127.0.0.1", "PORT"},
      {"getscu", "-S", "-aec", "DIVITOR", "-k", "QueryRetrieveLevel=STUDY", "127.0.0.1", "PORT"},  // role selection
  };
  for (const auto& client : clients) {
    const std::vector<unsigned char> pdu = captureRequest(client);
    ASSERT_GT(pdu.size(), 74u) << client[0] << " " << client[1];
    EXPECT_EQ(pdu[0], 0x01) << client[0];
    EXPECT_EQ(dicom::associateRequestProblem(pdu), "") << client[0] << " " << client[1];
    if (client[0] == "getscu") {  // the role selection items are in the capture
      const auto types = userItemTypes(pdu);
      EXPECT_NE(std::find(types.begin(), types.end(), 0x54u), types.end());
    }
  }
}

}  // namespace
}  // namespace divitor::testing
