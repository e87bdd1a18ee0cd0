#pragma once
// The query endpoint's logic without the network: authenticates a key, answers one
// request, and resolves an artifact download, enforcing access_rules.h. The HTTP server
// (scp/query) parses and writes the bytes; this decides what they say.
#include <cstdint>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "core/archive/archive_index.h"
#include "core/protocol/access_rules.h"
#include "core/protocol/messages.h"

namespace divitor::protocol {

struct ServiceOptions {
  std::filesystem::path examsDir;  // archive/exams
  int pageSize = 100;              // limit when a query gives none
  int maxPageSize = 1000;          // larger limits are cut to this
};

// denial: non-empty when access was refused to something that exists or was asked for
// outside the caller's rights; the server logs it (it is never sent to the client).
struct Answer {
  Response response;
  std::string denial;
};

struct ArtifactFile {
  std::filesystem::path path;
  std::uint64_t size = 0;
  std::string sha256;
  std::string name;  // the manifest's name
};

struct ArtifactLookup {
  std::optional<ArtifactFile> file;  // nullopt: answer 404
  std::string denial;                // as in Answer
};

// Every file of a published exam, in the manifest's order (the exam's ZIP).
struct ExamFilesLookup {
  std::optional<std::vector<ArtifactFile>> files;  // nullopt: answer 404
  std::string exam;                                // the exam's code when found
  std::string denial;                              // as in Answer
};

class ExamService {
 public:
  ExamService(archive::ArchiveIndex& index, ServiceOptions options,
              std::function<archive::Timestamp()> clock = archive::systemNow);

  // The caller a key belongs to (looked up by its SHA-256); nullopt for an unknown or revoked key.
  std::optional<Caller> authenticate(std::string_view key);
  // Never throws divitor::Error: index and file errors become an ErrorResponse.
  Answer answer(const Caller& caller, const Request& request);
  // Only names the exam's manifest lists, of an exam the caller may see, whose file on
  // disk still has the manifest's size. Never throws divitor::Error.
  ArtifactLookup findArtifact(const Caller& caller, std::string_view exam, std::string_view name);
  // Every file of the manifest of an exam the caller may see, each still of the manifest's
  // size (else nullopt with a denial naming it). Never throws divitor::Error.
  ExamFilesLookup findExamFiles(const Caller& caller, std::string_view exam);

 private:
  archive::ArchiveIndex& index_;
  ServiceOptions options_;
  std::function<archive::Timestamp()> clock_;

  Answer queryExams(const Caller& caller, const QueryExamsRequest& request);
  Answer examManifest(const Caller& caller, const ExamManifestRequest& request);
  Answer registerReceipt(const Caller& caller, const RegisterReceiptRequest& request);
  Answer setFields(const Caller& caller, const SetFieldsRequest& request);
};

}  // namespace divitor::protocol
