#pragma once
// What divitor-scp does with a received instance's bytes once DIMSE has written them to
// incoming/, for the received-dataset fuzzer and its corpus test: the file as
// DIMSE_createFilestream writes it (preamble, a meta header naming the presentation
// context's transfer syntax, then the dataset bytes exactly as the peer sent them) goes to
// DurableStore::store, the same call StorageWorker makes: the bounds scanner, DCMTK's parse
// on a stack sized for the limits, the header's UIDs and text decoded and validated, the
// fingerprint, the index row, the rename into dicom/. A stored instance is then sent again
// byte for byte and must come back as an identical duplicate, and is removed afterwards.
//
// The input's first byte chooses: high bit clear, its low bits pick one of the transfer
// syntaxes the SCP accepts and the rest is the dataset; high bit set, the rest is the
// whole file (as recovery reads files already under dicom/).
#include <cstdint>
#include <filesystem>
#include <memory>
#include <span>
#include <string>

namespace divitor::fuzz {

struct DatasetResult {
  std::string outcome;    // the first store's (storeOutcomeName), or "unreadable" before the store
  std::string message;    // the store's or the reader's message
  std::string violation;  // empty, or which promise was broken
};

class ReceivedDataset {
 public:
  explicit ReceivedDataset(const std::filesystem::path& root);  // an empty folder (created when missing)
  ~ReceivedDataset();
  ReceivedDataset(const ReceivedDataset&) = delete;
  ReceivedDataset& operator=(const ReceivedDataset&) = delete;

  DatasetResult run(std::span<const std::uint8_t> input);

  // The Part 10 file the SCP would write for these dataset bytes in transfer syntax ts.
  static std::string receivedFile(const std::string& transferSyntax, std::span<const std::uint8_t> dataset);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace divitor::fuzz
