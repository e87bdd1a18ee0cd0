#include "core/batch/arch.h"

namespace divitor::batch {

const char* archName(Arch arch) {
  switch (arch) {
    case Arch::Maxillary: return "maxillary";
    case Arch::Mandible: return "mandible";
    case Arch::Both: return "both";
  }
  return "?";
}

std::optional<Arch> archFromName(std::string_view name) {
  for (Arch a : {Arch::Maxillary, Arch::Mandible, Arch::Both})
    if (name == archName(a)) return a;
  return std::nullopt;
}

}  // namespace divitor::batch
