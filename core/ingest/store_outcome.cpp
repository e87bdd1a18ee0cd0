#include "core/ingest/store_outcome.h"

namespace divitor::ingest {

const char* storeOutcomeName(StoreOutcome outcome) {
  switch (outcome) {
    case StoreOutcome::Stored: return "stored";
    case StoreOutcome::DuplicateIdentical: return "duplicate-identical";
    case StoreOutcome::Replaced: return "replaced";
    case StoreOutcome::DuplicateRejected: return "duplicate-rejected";
    case StoreOutcome::OutOfResources: return "out-of-resources";
    case StoreOutcome::SopMismatch: return "sop-mismatch";
    case StoreOutcome::CannotUnderstand: return "cannot-understand";
  }
  return "?";
}

std::uint16_t dimseStatus(StoreOutcome outcome) {
  switch (outcome) {
    case StoreOutcome::Stored:
    case StoreOutcome::DuplicateIdentical:
    case StoreOutcome::Replaced: return 0x0000;
    case StoreOutcome::DuplicateRejected: return 0xB006;
    case StoreOutcome::OutOfResources: return 0xA700;
    case StoreOutcome::SopMismatch: return 0xA900;
    case StoreOutcome::CannotUnderstand: return 0xC000;
  }
  return 0xC000;
}

bool isAcknowledged(StoreOutcome outcome) {
  return outcome == StoreOutcome::Stored || outcome == StoreOutcome::DuplicateIdentical ||
         outcome == StoreOutcome::Replaced;
}

}  // namespace divitor::ingest
