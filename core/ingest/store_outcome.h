#pragma once
// The outcome of one C-STORE as the store sees it, and the DIMSE status it is answered with.
#include <cstdint>

namespace divitor::ingest {

enum class StoreOutcome {
  Stored,              // new instance: on disk, fsynced, indexed            → 0000
  DuplicateIdentical,  // same SOP Instance UID, same dataset: not stored twice → 0000
  Replaced,            // same UID, different dataset, policy keep-newer        → 0000 (logged)
  DuplicateRejected,   // same UID, different dataset, policy reject            → B006 warning (elements discarded)
  OutOfResources,      // disk full, any write/fsync/rename/index failure      → A700
  SopMismatch,         // dataset's SOP class/instance differs from the request → A900
  CannotUnderstand,    // not a parsable dataset, missing or invalid UIDs       → C000
};

const char* storeOutcomeName(StoreOutcome outcome);  // "stored", "duplicate-identical", ...
std::uint16_t dimseStatus(StoreOutcome outcome);
bool isAcknowledged(StoreOutcome outcome);  // the instance is in the archive after this answer

}  // namespace divitor::ingest
