#pragma once
// What a DICOM UID is, for every reader of one (received instances, the config's SOP
// classes, render batch files). UIDs become path parts (archive/dicom/<study>/<series>/
// <sop>.dcm), so they are checked before any path is built from them: nothing else can
// traverse or escape.
#include <string_view>

namespace divitor::vocabulary {

// PS3.5 9.1: 1..64 characters, digits and dots only, no empty component (no leading,
// trailing or doubled dot). Leading zeros inside a component are tolerated (scanners send them).
bool isValidUid(std::string_view uid);

}  // namespace divitor::vocabulary
