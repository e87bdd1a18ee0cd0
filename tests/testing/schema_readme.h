#pragma once
// Keeps the README's reference tables true to the XML schemas in config/: every attribute a
// schema declares must be named in a table row of the README section that documents it.
#include <pugixml.hpp>

#include <filesystem>
#include <regex>
#include <string>
#include <vector>

#include "tests/testing/testing.h"

namespace divitor::testing {

struct SchemaAttribute {
  std::string element;  // the declaring element's name
  std::string attribute;
};

inline void collectSchemaAttributes(pugi::xml_node element, std::vector<SchemaAttribute>& out) {
  const std::string name = element.attribute("name").value();
  for (const pugi::xpath_node& a : element.select_nodes("./xs:complexType/xs:attribute[@name]"))
    out.push_back({name, a.node().attribute("name").value()});
  for (const pugi::xpath_node& child : element.select_nodes("./xs:complexType/*/xs:element[@name]"))
    collectSchemaAttributes(child.node(), out);
}

// "<element attribute=...>" for each attribute of the schema's root element `root` (and of
// the elements inside it) that no row of README's `## heading` table names: a row whose key
// cell starts with `element (or `path/element) and holds the attribute as a word.
inline std::vector<std::string> attributesMissingFromReadme(const std::string& xsdFile, const std::string& root,
                                                            const std::string& heading) {
  pugi::xml_document xsd;
  const std::filesystem::path xsdPath = sourceDir() / "config" / xsdFile;
  if (!xsd.load_file(xsdPath.c_str())) return {xsdPath.string() + ": not readable XML"};
  const pugi::xml_node top = xsd.select_node(("/xs:schema/xs:element[@name='" + root + "']").c_str()).node();
  if (!top) return {xsdPath.string() + ": no element " + root};
  std::vector<SchemaAttribute> attributes;
  collectSchemaAttributes(top, attributes);

  const std::string readme = readFile(sourceDir() / "README.md");
  const auto start = readme.find("\n## " + heading + "\n");
  if (start == std::string::npos) return {"README.md: no section ## " + heading};
  const std::string section = readme.substr(start, readme.find("\n## ", start + 1) - start);
  std::vector<std::string> missing;
  for (const auto& [element, attribute] : attributes) {
    const std::regex row("\\n\\| `([^ `|]*/)?" + element + " [^|]*\\b" + attribute + "\\b[^|]*\\|");
    if (!std::regex_search(section, row)) missing.push_back("<" + element + " " + attribute + "=...>");
  }
  if (attributes.size() < 10) missing.push_back(xsdPath.string() + ": only " + std::to_string(attributes.size()) + " attributes found");
  return missing;
}

}  // namespace divitor::testing
