#include "fuzz/received_dataset.h"

#include <dcmtk/config/osconfig.h>
#include <dcmtk/dcmdata/dcdeftag.h>
#include <dcmtk/dcmdata/dcmetinf.h>
#include <dcmtk/dcmdata/dcostrmb.h>
#include <dcmtk/dcmdata/dcuid.h>
#include <dcmtk/dcmdata/dcxfer.h>
#include <dcmtk/oflog/oflog.h>

#include <fstream>
#include <stdexcept>
#include <vector>

#include "core/archive/sqlite_index.h"
#include "core/config/config.h"
#include "core/error/error.h"
#include "core/ingest/dataset_fingerprint.h"
#include "core/ingest/durable_store.h"
#include "core/ingest/received_instance.h"
#include "scp/storage_server.h"
#include "fuzz/fuzz_archive.h"

namespace divitor::fuzz {

namespace fs = std::filesystem;

namespace {

// The SCP's own limits as shipped: the fuzzer checks the defaults, not smaller ones.
ingest::DatasetLimits shippedLimits() {
  const config::ScpConfig scp;
  return {scp.maxDatasetDepth, scp.maxDatasetElements, scp.maxElementLength, scp.maxInflatedSize};
}

void writeFile(const fs::path& path, const std::string& bytes) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  if (!out.flush()) throw std::runtime_error("cannot write " + path.string());
}

}  // namespace

std::string ReceivedDataset::receivedFile(const std::string& transferSyntax, std::span<const std::uint8_t> dataset) {
  // As DIMSE_createFilestream fills it: the request's SOP class and instance (here fixed:
  // the store reads the dataset's own), the transfer syntax, DCMTK's implementation and the
  // calling AE; written with its group length in explicit VR little endian.
  DcmMetaInfo meta;
  const Uint8 version[2] = {0, 1};
  meta.putAndInsertUint8Array(DCM_FileMetaInformationVersion, version, 2);
  meta.putAndInsertString(DCM_MediaStorageSOPClassUID, UID_CTImageStorage);
  meta.putAndInsertString(DCM_MediaStorageSOPInstanceUID, "1.2.826.0.1.3680043.10.1234.1");
  meta.putAndInsertString(DCM_TransferSyntaxUID, transferSyntax.c_str());
  meta.putAndInsertString(DCM_ImplementationClassUID, OFFIS_IMPLEMENTATION_CLASS_UID);
  meta.putAndInsertString(DCM_ImplementationVersionName, OFFIS_DTK_IMPLEMENTATION_VERSION_NAME);
  meta.putAndInsertString(DCM_SourceApplicationEntityTitle, "FUZZ");
  meta.putAndInsertUint32(DCM_FileMetaInformationGroupLength, 0);
  meta.computeGroupLengthAndPadding(EGL_recalcGL, EPD_noChange, EXS_LittleEndianExplicit, EET_ExplicitLength);
  std::vector<char> buffer(4096);
  DcmOutputBufferStream out(buffer.data(), static_cast<offile_off_t>(buffer.size()));
  meta.transferInit();
  const OFCondition cond = meta.write(out, EXS_LittleEndianExplicit, EET_ExplicitLength, nullptr);
  meta.transferEnd();
  if (cond.bad()) throw std::runtime_error(std::string("meta header: ") + cond.text());
  void* written = nullptr;
  offile_off_t length = 0;
  out.flushBuffer(written, length);
  std::string file(static_cast<const char*>(written), static_cast<std::size_t>(length));
  if (file.size() < 132 || file.compare(128, 4, "DICM") != 0) throw std::runtime_error("meta header written without preamble");
  file.append(reinterpret_cast<const char*>(dataset.data()), dataset.size());
  return file;
}

struct ReceivedDataset::Impl {
  explicit Impl(const fs::path& root)
      : archive(fuzzArchive(root)), index(archive.indexPath()), store(archive, index, config::DuplicatePolicy::Reject) {
    store.setDatasetLimits(limits);
    store.recover();
    for (const std::string& ts : scp::acceptedTransferSyntaxes()) syntaxes.push_back(ts);
  }
  void removeStored() { removeStoredInstances(index, archive); }

  const ingest::DatasetLimits limits = shippedLimits();
  config::ArchiveConfig archive;
  archive::SqliteIndex index;
  ingest::DurableStore store;
  std::vector<std::string> syntaxes;
};

ReceivedDataset::ReceivedDataset(const fs::path& root) {
  OFLog::configure(OFLogger::FATAL_LOG_LEVEL);
  impl_ = std::make_unique<Impl>(root);
}

ReceivedDataset::~ReceivedDataset() = default;

DatasetResult ReceivedDataset::run(std::span<const std::uint8_t> input) {
  DatasetResult result;
  if (input.empty()) return result;
  const std::span<const std::uint8_t> rest = input.subspan(1);
  const bool wholeFile = (input[0] & 0x80) != 0;
  const std::string bytes =
      wholeFile ? std::string(reinterpret_cast<const char*>(rest.data()), rest.size())
                : receivedFile(impl_->syntaxes[input[0] % impl_->syntaxes.size()], rest);
  // The fingerprint the SCP takes while the dataset streams in (DatasetOutputStream).
  std::string fingerprint;
  if (!wholeFile) {
    ingest::DatasetFingerprint print;
    print.update(rest.data(), rest.size());
    fingerprint = print.value();
  }

  // The request's SOP UIDs are the dataset's own, so that a readable dataset gets past the
  // request/dataset comparison to the index and the rename (the session fuzzer sends
  // requests that disagree with their datasets).
  const fs::path probe = impl_->archive.root / "probe.dcm";
  writeFile(probe, bytes);
  ingest::ReceivedInstance instance;
  try {
    instance = ingest::readReceivedInstance(probe, impl_->limits);
  } catch (const Error& e) {
    result.outcome = "unreadable";
    result.message = e.what();
  }
  fs::remove(probe);
  if (!result.outcome.empty()) return result;  // the store would read it the same way and refuse it

  const auto storeOnce = [&] {
    const fs::path incoming = impl_->store.newIncomingPath();
    writeFile(incoming, bytes);
    const ingest::StoreResult stored =
        impl_->store.store({incoming, instance.sopClassUid, instance.sopInstanceUid, "FUZZ", fingerprint});
    if (fs::exists(incoming)) result.violation = "the store left its incoming file " + incoming.string() + " behind";
    return stored;
  };
  const ingest::StoreResult first = storeOnce();
  result.outcome = ingest::storeOutcomeName(first.outcome);
  result.message = first.message;
  if (result.violation.empty() && first.outcome == ingest::StoreOutcome::Stored) {
    if (!fs::exists(impl_->archive.root / first.path)) {
      result.violation = "stored, but " + first.path.string() + " is not in the archive";
    } else {
      const ingest::StoreResult again = storeOnce();
      if (result.violation.empty() && again.outcome != ingest::StoreOutcome::DuplicateIdentical) {
        result.violation = std::string("the same bytes sent again: ") + ingest::storeOutcomeName(again.outcome) + " (" +
                           again.message + "), not an identical duplicate";
      }
    }
  }
  if (first.outcome == ingest::StoreOutcome::Stored) impl_->removeStored();
  return result;
}

}  // namespace divitor::fuzz
