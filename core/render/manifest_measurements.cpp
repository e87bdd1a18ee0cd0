#include "core/render/manifest_measurements.h"

#include <string>

#include <pugixml.hpp>

#include "core/error/error.h"

namespace divitor::render {

namespace {

protocol::Measurement readOne(pugi::xml_node node, const std::string& arch, const std::string& where) {
  protocol::Measurement m;
  m.name = node.attribute("name").value();
  m.arch = arch;
  m.tooth = node.attribute("tooth").as_int(0);
  m.unit = node.attribute("unit").value();
  const pugi::xml_attribute value = node.attribute("value"), absent = node.attribute("absent");
  const std::string line = " (measurement " + m.name + (m.tooth ? " tooth " + std::to_string(m.tooth) : "") + ")";
  if (m.name.empty()) throwBadInput(where, "a <measurement> without a name");
  if (static_cast<bool>(value) == static_cast<bool>(absent) || (value && !*value.value()) ||
      (absent && !*absent.value()))
    throwBadInput(where, "a <measurement> needs either a value or absent=\"reason\"" + line);
  m.value = value.value();
  m.absent = absent.value();
  return m;
}

}  // namespace

std::vector<protocol::Measurement> readManifestMeasurements(const std::filesystem::path& file) {
  const std::string where = file.string();
  pugi::xml_document doc;
  const pugi::xml_parse_result parsed = doc.load_file(file.c_str());
  if (!parsed) throwBadInput(where, std::string("cannot be parsed: ") + parsed.description());
  const pugi::xml_node root = doc.child("measurements");
  if (!root || std::string(root.attribute("format").value()) != "divitor-measurements")
    throwBadInput(where, "not a <measurements format=\"divitor-measurements\"> document");
  std::vector<protocol::Measurement> out;
  for (pugi::xml_node arch : root.children("arch"))
    for (pugi::xml_node m : arch.children("measurement")) out.push_back(readOne(m, arch.attribute("name").value(), where));
  for (pugi::xml_node m : root.child("exam").children("measurement")) out.push_back(readOne(m, "both", where));
  return out;
}

}  // namespace divitor::render
