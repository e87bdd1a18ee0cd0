#pragma once
// Which jaw a series shows: a plaster box holds both arches, scanned as two series
// (one per arch) or as one series holding both.
#include <optional>
#include <string>
#include <string_view>

namespace divitor::batch {

enum class Arch { Maxillary, Mandible, Both };

const char* archName(Arch arch);  // "maxillary", "mandible", "both"
// nullopt for anything but the three names above (exact, lower case).
std::optional<Arch> archFromName(std::string_view name);

}  // namespace divitor::batch
