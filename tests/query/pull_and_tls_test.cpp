// `divitor query` and `divitor pull` against the real divitor-scp: the pull resumes after
// the server is killed in the middle of a download; HTTPS with a certificate made here.
#include <gtest/gtest.h>

#include <cstring>
#include <random>

#include "core/archive/sha256.h"
#include "core/protocol/exam_manifest.h"
#include "tests/query/live_archive.h"

namespace divitor::testing {
namespace {

std::string randomBytes(std::size_t n) {
  std::mt19937_64 random(42);
  std::string bytes(n, '\0');
  for (std::size_t i = 0; i < n; i += 8) {
    const std::uint64_t v = random();
    std::memcpy(&bytes[i], &v, std::min<std::size_t>(8, n - i));
  }
  return bytes;
}

std::vector<std::string> divitor(std::vector<std::string> args) {
  args.insert(args.begin(), binaryPath("divitor").string());
  return args;
}

TEST(DivitorPull, ResumesAfterTheServerIsKilledMidDownload) {
  LiveArchive live;
  const std::string key = live.addKey("clinic-a");
  indexExam(live.index(), "BIG1", "clinic-a", "P1", "20261201");
  const std::string big = randomBytes(24 << 20);
  const protocol::ExamManifest manifest =
      writeExamFolder(live.examsDir(), "BIG1", {{"combined.stl", big}, {"measurements.xml", "<m/>"}});
  live.start();
  const std::filesystem::path out = live.dir() / "pulled";
  const std::filesystem::path part = out / "BIG1" / "combined.stl.part";
  const auto pull = divitor({"pull", "--server", live.url(), "--key", key, "BIG1", "-o", out.string(),
                             "--limit-rate", "6000000"});
  {
    Process first(pull, {}, live.dir() / "pull1.log");
    const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(20);
    std::error_code ec;
    while (std::chrono::steady_clock::now() < deadline &&
           (!std::filesystem::exists(part, ec) || std::filesystem::file_size(part, ec) < (3u << 20)))
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    live.kill9();  // the server dies in the middle of the download
    EXPECT_NE(first.stop(std::chrono::seconds(20)), 0);
  }
  const auto partial = std::filesystem::file_size(part);
  EXPECT_GE(partial, 3u << 20);
  EXPECT_LT(partial, big.size());
  EXPECT_FALSE(std::filesystem::exists(out / "BIG1" / "combined.stl"));

  live.start();
  const RunResult second =
      run(divitor({"pull", "--server", live.url(), "--key", key, "BIG1", "-o", out.string()}), std::chrono::seconds(60));
  ASSERT_EQ(second.exitCode, 0) << second.err;
  EXPECT_NE(second.err.find("resuming at byte"), std::string::npos) << second.err;
  EXPECT_FALSE(std::filesystem::exists(part));
  EXPECT_EQ(archive::sha256FileHex(out / "BIG1" / "combined.stl"), archive::sha256Hex(big));
  EXPECT_EQ(readFile(out / "BIG1" / "measurements.xml"), "<m/>");
  EXPECT_EQ(protocol::readExamManifest(out / "BIG1").files, manifest.files);

  // Everything there and verified: nothing is downloaded again.
  const RunResult third =
      run(divitor({"pull", "--server", live.url(), "--key", key, "BIG1", "-o", out.string()}), std::chrono::seconds(60));
  EXPECT_EQ(third.exitCode, 0) << third.err;
  EXPECT_NE(third.err.find("combined.stl: already there, verified"), std::string::npos) << third.err;

  // A corrupted local copy is fetched again.
  writeFile(out / "BIG1" / "measurements.xml", "<x/>");
  const RunResult fourth =
      run(divitor({"pull", "--server", live.url(), "--key", key, "BIG1", "-o", out.string()}), std::chrono::seconds(60));
  EXPECT_EQ(fourth.exitCode, 0) << fourth.err;
  EXPECT_EQ(readFile(out / "BIG1" / "measurements.xml"), "<m/>");
}

TEST(DivitorPull, OtherClinicsExamFailsWithoutWritingAnything) {
  LiveArchive live;
  const std::string keyA = live.addKey("clinic-a");
  live.addKey("clinic-b");
  indexExam(live.index(), "B1", "clinic-b", "P1", "20261201");
  writeExamFolder(live.examsDir(), "B1", {{"maxillary.stl", "b"}});
  live.start();
  const std::filesystem::path out = live.dir() / "pulled";
  const RunResult r = run(divitor({"pull", "--server", live.url(), "--key", keyA, "B1", "-o", out.string()}));
  EXPECT_EQ(r.exitCode, 1);
  EXPECT_NE(r.err.find("not-found"), std::string::npos) << r.err;
  EXPECT_FALSE(std::filesystem::exists(out / "B1"));
  const RunResult wrongKey = run(divitor({"query", "--server", live.url(), "--key", "nope"}));
  EXPECT_EQ(wrongKey.exitCode, 1);
  EXPECT_NE(wrongKey.err.find("unauthorized"), std::string::npos) << wrongKey.err;
}

TEST(DivitorQuery, ListsTheClinicsExamsAndAManifest) {
  LiveArchive live;
  const std::string key = live.addKey("clinic-a");
  indexExam(live.index(), "A1", "clinic-a", "PA1", "20261201");
  indexExam(live.index(), "A2", "clinic-a", "PA2", "20261205");
  writeExamFolder(live.examsDir(), "A1", {{"maxillary.stl", "m"}}, {{"overjet", "3.1", "mm", 0, "", ""}});
  live.start();
  const RunResult list = run(divitor({"query", "--server", live.url(), "--key", key}));
  ASSERT_EQ(list.exitCode, 0) << list.err;
  EXPECT_LT(list.out.find("A2 "), list.out.find("A1 "));
  EXPECT_NE(list.out.find("2 of 2 exam(s)"), std::string::npos) << list.out;
  const RunResult since = run(divitor({"query", "--server", live.url(), "--key", key, "--from", "20261203"}));
  EXPECT_NE(since.out.find("1 of 1 exam(s)"), std::string::npos) << since.out;
  const RunResult manifest = run(divitor({"query", "--server", live.url(), "--key", key, "--manifest", "A1"}));
  ASSERT_EQ(manifest.exitCode, 0) << manifest.err;
  EXPECT_NE(manifest.out.find("file maxillary.stl  1 bytes  sha256 " + archive::sha256Hex("m")), std::string::npos)
      << manifest.out;
  EXPECT_NE(manifest.out.find("measurement overjet = 3.1 mm"), std::string::npos);
  const RunResult bad = run(divitor({"query", "--server", live.url(), "--key", key, "--from", "2026-12-01"}));
  EXPECT_EQ(bad.exitCode, 1);
  EXPECT_NE(bad.err.find("date-from"), std::string::npos) << bad.err;
}

TEST(QueryHttps, WithACertificateMadeDuringTheTest) {
  TempDir certs("divitor-tls");
  const RunResult made = run({"openssl", "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-days", "1", "-subj",
                              "/CN=127.0.0.1", "-addext", "subjectAltName=IP:127.0.0.1,DNS:localhost", "-keyout",
                              (certs / "key.pem").string(), "-out", (certs / "cert.pem").string()});
  ASSERT_EQ(made.exitCode, 0) << made.err;
  LiveArchive live("tls-cert=\"" + (certs / "cert.pem").string() + "\" tls-key=\"" + (certs / "key.pem").string() + "\"");
  const std::string key = live.addKey("clinic-a");
  indexExam(live.index(), "A1", "clinic-a", "PA1", "20261201");
  writeExamFolder(live.examsDir(), "A1", {{"maxillary.stl", randomBytes(300000)}});
  live.start();

  const std::string xml = "<divitor-request version=\"1\"><query-exams/></divitor-request>";
  writeFile(live.dir() / "q.xml", xml);
  const CurlResult ok = live.curl("/v1/xml", {"--cacert", (certs / "cert.pem").string(), "-H", "Authorization: Bearer " + key,
                                              "--data-binary", "@" + (live.dir() / "q.xml").string()}, true);
  EXPECT_EQ(ok.status, 200) << ok.err;
  EXPECT_NE(ok.body.find("code=\"A1\""), std::string::npos);
  const CurlResult untrusted = live.curl("/v1/xml", {"-H", "Authorization: Bearer " + key}, true);
  EXPECT_EQ(untrusted.status, 0);  // curl refuses the self-signed certificate
  const CurlResult plain = live.curl("/v1/xml", {"-H", "Authorization: Bearer " + key}, false);
  EXPECT_NE(plain.status, 200);

  const RunResult query = run(divitor({"query", "--server", live.url(true), "--key", key, "--cacert",
                                       (certs / "cert.pem").string()}));
  EXPECT_EQ(query.exitCode, 0) << query.err;
  EXPECT_NE(query.out.find("A1"), std::string::npos);
  const RunResult refused = run(divitor({"query", "--server", live.url(true), "--key", key}));
  EXPECT_EQ(refused.exitCode, 1);
  const RunResult insecure = run(divitor({"query", "--server", live.url(true), "--key", key, "--insecure"}));
  EXPECT_EQ(insecure.exitCode, 0) << insecure.err;
  const std::filesystem::path out = live.dir() / "pulled";
  const RunResult pull = run(divitor({"pull", "--server", live.url(true), "--key", key, "--cacert",
                                      (certs / "cert.pem").string(), "A1", "-o", out.string()}));
  ASSERT_EQ(pull.exitCode, 0) << pull.err;
  EXPECT_EQ(archive::sha256FileHex(out / "A1" / "maxillary.stl"), archive::sha256Hex(randomBytes(300000)));
}

}  // namespace
}  // namespace divitor::testing
