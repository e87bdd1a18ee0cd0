// divitor pull --server URL --key KEY EXAM... -o DIR: downloads every file of each exam
// into DIR/EXAM/, verifying each against the manifest's SHA-256. An interrupted download
// is kept as NAME.part and resumed with a Range request; files already there and
// verified are skipped.
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <vector>

#include "cli/args.h"
#include "cli/command.h"
#include "cli/http_client.h"
#include "core/archive/sha256.h"
#include "core/batch/exam_code.h"
#include "core/error/error.h"
#include "core/protocol/exam_manifest.h"

namespace divitor::cli {

namespace {

namespace fs = std::filesystem;

const std::string kUsage = std::string(
    "usage: divitor pull --server URL --key KEY EXAM... -o DIR [--limit-rate BYTES]\n"
    "\n"
    "Downloads every file of each EXAM into DIR/EXAM/ (and the exam's manifest.xml),\n"
    "verifying sizes and SHA-256. Run it again after an interruption: a partial NAME.part\n"
    "is resumed where it stopped, verified files are skipped. Exit status 1 when any file\n"
    "could not be fetched or verified.\n"
    "\n"
    "  -o, --out DIR       where the exams go (created)\n"
    "  --limit-rate BYTES  at most this many bytes per second per download\n") + kClientOptionsUsage;

std::uint64_t fileSizeOr0(const fs::path& p) {
  std::error_code ec;
  const auto size = fs::file_size(p, ec);
  return ec ? 0 : size;
}

bool verified(const fs::path& file, const protocol::Artifact& a) {
  std::error_code ec;
  if (!fs::is_regular_file(file, ec) || fileSizeOr0(file) != static_cast<std::uint64_t>(a.size)) return false;
  return archive::sha256FileHex(file) == a.sha256;
}

// Appends the server's bytes to NAME.part from where a previous attempt stopped (a 200
// instead of the 206 asked for restarts it). Throws Io when the connection breaks.
void fetchPart(HttpClient& client, const std::string& exam, const protocol::Artifact& a, const fs::path& part,
               std::uint64_t rate) {
  const auto expected = static_cast<std::uint64_t>(a.size);
  std::uint64_t have = fileSizeOr0(part);
  if (have >= expected && have > 0) {
    fs::remove(part);  // complete but unverified (we only get here when it failed): start over
    have = 0;
  }
  if (have > 0)
    std::fprintf(stderr, "%s/%s: resuming at byte %llu of %llu\n", exam.c_str(), a.name.c_str(),
                 static_cast<unsigned long long>(have), static_cast<unsigned long long>(expected));
  std::ofstream out;
  DownloadSink sink;
  sink.begin = [&](int status, const std::string& contentRange) {
    const bool resumed = status == 206 && have > 0;
    if (resumed && contentRange.rfind("bytes " + std::to_string(have) + "-", 0) != 0)
      throwBadInput(exam + "/" + a.name, "server resumed at the wrong offset (" + contentRange + ")");
    out.open(part, std::ios::binary | (resumed ? std::ios::app : std::ios::trunc));
    if (!out) throwIo(part.string(), "cannot write");
  };
  sink.write = [&](const char* data, std::size_t n) {
    out.write(data, static_cast<std::streamsize>(n));
    if (!out) throwIo(part.string(), "write failed");
  };
  const std::optional<std::uint64_t> from = have > 0 ? std::optional<std::uint64_t>(have) : std::nullopt;
  // Flushes what arrived even when the connection breaks: that is what a resume needs.
  HttpResult result;
  try {
    result = client.download("/v1/exams/" + exam + "/files/" + a.name, from, sink, rate);
  } catch (...) {
    out.close();
    throw;
  }
  out.close();
  if (result.status != 200 && result.status != 206)
    throwBadInput(exam + "/" + a.name, "server answered HTTP " + std::to_string(result.status));
}

// One file: skipped when already there and verified, else fetched (resuming), verified
// and renamed into place. Returns false (after saying why) when it could not be.
bool pullFile(HttpClient& client, const std::string& exam, const protocol::Artifact& a, const fs::path& dir,
              std::uint64_t rate) {
  const fs::path target = dir / a.name;
  const fs::path part = dir / (a.name + ".part");
  if (verified(target, a)) {
    std::fprintf(stderr, "%s/%s: already there, verified\n", exam.c_str(), a.name.c_str());
    return true;
  }
  fs::create_directories(target.parent_path());
  if (verified(part, a)) {  // fetched whole before an interruption, not yet renamed
    fs::rename(part, target);
    return true;
  }
  for (int attempt = 0; attempt < 2; ++attempt) {
    fetchPart(client, exam, a, part, rate);
    if (verified(part, a)) {
      fs::rename(part, target);
      std::fprintf(stderr, "%s/%s: %lld bytes, sha256 verified\n", exam.c_str(), a.name.c_str(),
                   static_cast<long long>(a.size));
      return true;
    }
    std::fprintf(stderr, "%s/%s: SHA-256 or size mismatch; downloading it again from the start\n", exam.c_str(),
                 a.name.c_str());
    fs::remove(part);
  }
  std::fprintf(stderr, "%s/%s: failed verification twice\n", exam.c_str(), a.name.c_str());
  return false;
}

bool pullExam(HttpClient& client, const std::string& exam, const fs::path& outDir, std::uint64_t rate) {
  if (!batch::isValidExamCode(exam)) throwUsage("'" + exam + "' is not a valid exam code");
  const protocol::Response response = sendRequest(client, protocol::ExamManifestRequest{exam});
  const auto* manifest = std::get_if<protocol::ManifestResponse>(&response);
  if (!manifest) throwBadInput("server", "no manifest in the answer for exam " + exam);
  if (manifest->files.empty()) {
    std::fprintf(stderr, "%s: no files yet (state %s)\n", exam.c_str(), archive::examStateName(manifest->exam.state));
    return false;
  }
  const fs::path dir = outDir / exam;
  fs::create_directories(dir);
  bool ok = true;
  for (const protocol::Artifact& a : manifest->files) {
    // Names come from the server: never trusted as paths until checked.
    if (!protocol::isValidArtifactName(a.name)) {
      std::fprintf(stderr, "%s: refusing file name '%s'\n", exam.c_str(), a.name.c_str());
      ok = false;
      continue;
    }
    try {
      ok = pullFile(client, exam, a, dir, rate) && ok;
    } catch (const Error& e) {
      std::fprintf(stderr, "%s/%s: %s\n", exam.c_str(), a.name.c_str(), e.what());
      ok = false;
    }
  }
  protocol::writeExamManifest(dir, protocol::ExamManifest{exam, manifest->measurements, manifest->files, manifest->missing});
  return ok;
}

int runPull(const std::vector<std::string>& argv) {
  const Args args(argv, {"server", "key", "cacert", "out", "limit-rate"}, {"insecure", "help"});
  if (args.has("help")) {
    std::fputs(kUsage.c_str(), stdout);
    return 0;
  }
  if (args.positionals().empty()) throwUsage("which EXAM?\n" + kUsage);
  const fs::path outDir = args.required("out");
  const double rate = args.number("limit-rate", 0);
  if (rate < 0) throwUsage("--limit-rate must be >= 0");
  HttpClient client = clientFromArgs(args);
  fs::create_directories(outDir);
  bool ok = true;
  for (const std::string& exam : args.positionals()) ok = pullExam(client, exam, outDir, static_cast<std::uint64_t>(rate)) && ok;
  return ok ? 0 : 1;
}

const Registration reg{"pull", "download finished exams from the lab, verified and resumable", runPull};

}  // namespace

}  // namespace divitor::cli
