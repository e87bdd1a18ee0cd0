#pragma once
// Keeps the documentation's reference tables true to the XML schemas in config/: every
// attribute a schema declares must be named in a table row of the section that documents
// it, in README.md or one of docs/*.md (wherever that section now lives).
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

// The text of the `## heading` section, from README.md or the docs/*.md file holding it;
// empty when no file has it.
inline std::string documentedSection(const std::string& heading, std::string* file = nullptr) {
  std::vector<std::filesystem::path> files{sourceDir() / "README.md"};
  if (std::filesystem::is_directory(sourceDir() / "docs"))
    for (const auto& e : std::filesystem::directory_iterator(sourceDir() / "docs"))
      if (e.path().extension() == ".md") files.push_back(e.path());
  for (const auto& path : files) {
    const std::string text = "\n" + readFile(path);
    const auto start = text.find("\n## " + heading + "\n");
    if (start == std::string::npos) continue;
    if (file) *file = std::filesystem::relative(path, sourceDir()).string();
    return text.substr(start, text.find("\n## ", start + 1) - start);
  }
  return "";
}

// "<element attribute=...>" for each attribute of the schema's root element `root` (and of
// the elements inside it) that no row of the `## heading` table names: a row whose key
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

  const std::string section = documentedSection(heading);
  if (section.empty()) return {"README.md and docs/*.md: no section ## " + heading};
  std::vector<std::string> missing;
  for (const auto& [element, attribute] : attributes) {
    const std::regex row("\\n\\| `([^ `|]*/)?" + element + " [^|]*\\b" + attribute + "\\b[^|]*\\|");
    if (!std::regex_search(section, row)) missing.push_back("<" + element + " " + attribute + "=...>");
  }
  if (attributes.size() < 10) missing.push_back(xsdPath.string() + ": only " + std::to_string(attributes.size()) + " attributes found");
  return missing;
}

}  // namespace divitor::testing
