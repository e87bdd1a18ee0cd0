#include "core/dicom/generic_header.h"

#include "core/error/error.h"

namespace divitor::dicom {

namespace {
struct SourceName {
  GeometrySource source;
  const char* name;
};
constexpr SourceName kSourceNames[] = {
    {GeometrySource::Missing, "missing"},
    {GeometrySource::Standard, "standard"},
    {GeometrySource::RetiredAcrNema, "acr-nema-retired"},
    {GeometrySource::ImagerPixelSpacing, "imager-pixel-spacing"},
    {GeometrySource::FunctionalGroups, "functional-groups"},
    {GeometrySource::SliceLocation, "slice-location"},
};
}  // namespace

const char* geometrySourceName(GeometrySource source) {
  for (const auto& s : kSourceNames)
    if (s.source == source) return s.name;
  return "missing";
}

GeometrySource geometrySourceFromName(const std::string& name) {
  for (const auto& s : kSourceNames)
    if (name == s.name) return s.source;
  throwBadInput("", "unknown geometry source '" + name + "'");
}

}  // namespace divitor::dicom
