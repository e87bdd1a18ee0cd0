#pragma once
// Reading an XML document strictly, for the formats DIVITOR owns (config, render batch,
// protocol): no DTD or entity declarations, a size and depth limit, only the elements
// and attributes a reader names, and every error as "WHERE:LINE: <element attr="value">: what".
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>

#include <pugixml.hpp>

namespace divitor::batch {

struct XmlLimits {
  std::size_t maxBytes = 1 << 20;
  int maxDepth = 16;  // elements nested below the document
};

class StrictXml {
 public:
  // Parses UTF-8 text; throws BadInput for empty or malformed XML, a DOCTYPE, text beyond
  // the limits, or a root element other than rootName.
  StrictXml(std::string_view xml, std::string where, const char* rootName, XmlLimits limits = {});
  StrictXml(const StrictXml&) = delete;
  StrictXml& operator=(const StrictXml&) = delete;

  pugi::xml_node root() const { return doc_.document_element(); }
  const std::string& where() const { return where_; }
  int line(pugi::xml_node node) const;  // 1-based; 0 when unknown
  // The line of the attribute inside the element's start tag (which may span lines).
  int line(pugi::xml_node node, const char* attribute) const;

  [[noreturn]] void fail(pugi::xml_node node, const std::string& what) const;
  [[noreturn]] void failAttribute(pugi::xml_node node, const char* attribute, const std::string& what) const;

  // Throws for attributes not in `attributes`, child elements not in `children`, and
  // non-blank text inside the element.
  void allowOnly(pugi::xml_node node, std::initializer_list<const char*> attributes,
                 std::initializer_list<const char*> children = {}) const;
  // Throws when more than one child element has this name.
  pugi::xml_node optionalChild(pugi::xml_node node, const char* name) const;

  // Typed attribute readers: nullopt when the attribute is absent; throw naming it when
  // present but malformed or outside [min, max].
  std::optional<std::string> text(pugi::xml_node node, const char* attribute) const;
  std::string requiredText(pugi::xml_node node, const char* attribute) const;  // present and non-empty
  std::optional<long long> integer(pugi::xml_node node, const char* attribute, long long min, long long max) const;
  std::optional<double> number(pugi::xml_node node, const char* attribute, double min, double max) const;
  std::optional<bool> boolean(pugi::xml_node node, const char* attribute) const;  // true|false|1|0 (xs:boolean)

 private:
  std::string source_;  // the parsed bytes, for offset → line
  std::string where_;
  pugi::xml_document doc_;
  int lineAt(std::ptrdiff_t offset) const;
};

// "<name a="v">" for messages; values are cut at 60 characters and control bytes escaped.
std::string describeElement(pugi::xml_node node, const char* attribute = nullptr);

}  // namespace divitor::batch
