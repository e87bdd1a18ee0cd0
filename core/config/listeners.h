#pragma once
// Where each listener of a config binds, said out loud (--check-config and the start-up
// log): a loopback address is reachable from this machine only, so the scanner (DICOM)
// or the clinics (query endpoint) on other machines cannot reach it.
#include <string>
#include <vector>

#include "core/config/config.h"

namespace divitor::config {

struct ListenerNote {
  std::string line;     // "DICOM C-STORE: 127.0.0.1:11112, AE DIVITOR"
  std::string warning;  // empty, or why others cannot reach it
};

std::vector<ListenerNote> describeListeners(const Config& cfg);

}  // namespace divitor::config
