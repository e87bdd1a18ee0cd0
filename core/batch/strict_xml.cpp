#include "core/batch/strict_xml.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstring>
#include <vector>

#include "core/error/error.h"

namespace divitor::batch {

namespace {

std::string printable(std::string_view value) {
  std::string out;
  for (char c : value.substr(0, 60)) {
    const auto u = static_cast<unsigned char>(c);
    if (u < 0x20 || u == 0x7f) {
      static const char* hex = "0123456789abcdef";
      out += "\\x";
      out += hex[u >> 4];
      out += hex[u & 15];
    } else {
      out += c;
    }
  }
  if (value.size() > 60) out += "...";
  return out;
}

bool contains(std::initializer_list<const char*> names, const char* name) {
  return std::any_of(names.begin(), names.end(), [&](const char* n) { return std::strcmp(n, name) == 0; });
}

// Depth of the deepest element, iteratively (hostile nesting must not recurse).
int maxDepth(const pugi::xml_node& root) {
  int deepest = 0;
  std::vector<std::pair<pugi::xml_node, int>> stack{{root, 1}};
  while (!stack.empty()) {
    auto [node, depth] = stack.back();
    stack.pop_back();
    deepest = std::max(deepest, depth);
    for (pugi::xml_node child = node.first_child(); child; child = child.next_sibling())
      if (child.type() == pugi::node_element) stack.emplace_back(child, depth + 1);
  }
  return deepest;
}

}  // namespace

std::string describeElement(pugi::xml_node node, const char* attribute) {
  std::string out = "<" + printable(node.name());
  if (attribute) {
    const pugi::xml_attribute a = node.attribute(attribute);
    out += std::string(" ") + attribute;
    if (a) out += "=\"" + printable(a.value()) + "\"";
  }
  return out + ">";
}

StrictXml::StrictXml(std::string_view xml, std::string where, const char* rootName, XmlLimits limits)
    : source_(xml), where_(std::move(where)) {
  if (xml.size() > limits.maxBytes)
    throwBadInput(where_, "document larger than the limit of " + std::to_string(limits.maxBytes) + " bytes");
  if (std::all_of(xml.begin(), xml.end(), [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; }))
    throwBadInput(where_ + ":1", "empty document");
  // parse_doctype keeps a DOCTYPE as a node so that it can be refused (with its entities).
  const unsigned options = pugi::parse_default | pugi::parse_doctype | pugi::parse_declaration;
  const pugi::xml_parse_result result =
      doc_.load_buffer(source_.data(), source_.size(), options, pugi::encoding_utf8);
  if (!result)
    throwBadInput(where_ + ":" + std::to_string(lineAt(result.offset)),
                  std::string("malformed XML: ") + result.description());
  int elements = 0;
  for (pugi::xml_node child = doc_.first_child(); child; child = child.next_sibling()) {
    if (child.type() == pugi::node_element && ++elements > 1)
      throwBadInput(where_ + ":" + std::to_string(line(child)), "malformed XML: more than one root element");
    if (child.type() == pugi::node_doctype)
      throwBadInput(where_ + ":" + std::to_string(line(child)), "DTD and entity declarations are not allowed");
    if (child.type() == pugi::node_pcdata || child.type() == pugi::node_cdata)
      throwBadInput(where_ + ":" + std::to_string(line(child)), "text outside the root element");
  }
  const pugi::xml_node top = root();
  if (!top) throwBadInput(where_ + ":1", std::string("no <") + rootName + "> element");
  if (std::strcmp(top.name(), rootName) != 0) fail(top, std::string("expected <") + rootName + ">");
  if (maxDepth(top) > limits.maxDepth)
    throwBadInput(where_, "elements nested deeper than " + std::to_string(limits.maxDepth));
}

int StrictXml::lineAt(std::ptrdiff_t offset) const {
  if (offset < 0) return 0;
  const auto end = source_.begin() + std::min<std::ptrdiff_t>(offset, static_cast<std::ptrdiff_t>(source_.size()));
  return 1 + static_cast<int>(std::count(source_.begin(), end, '\n'));
}

int StrictXml::line(pugi::xml_node node) const { return lineAt(node.offset_debug()); }

int StrictXml::line(pugi::xml_node node, const char* attribute) const {
  // pugixml keeps no attribute offsets: scan the start tag (outside quoted values) for
  // whitespace, the name, optional whitespace and '='.
  const std::ptrdiff_t start = node.offset_debug();
  if (start < 0) return 0;
  const std::string_view name(attribute);
  auto isSpace = [](char c) { return c == ' ' || c == '\t' || c == '\r' || c == '\n'; };
  char quote = 0;
  for (std::size_t i = static_cast<std::size_t>(start); i < source_.size(); ++i) {
    const char c = source_[i];
    if (quote) {
      if (c == quote) quote = 0;
      continue;
    }
    if (c == '"' || c == '\'') quote = c;
    if (c == '>') break;
    if (!isSpace(c) || source_.compare(i + 1, name.size(), name) != 0) continue;
    std::size_t j = i + 1 + name.size();
    while (j < source_.size() && isSpace(source_[j])) ++j;
    if (j < source_.size() && source_[j] == '=') return lineAt(static_cast<std::ptrdiff_t>(i + 1));
  }
  return line(node);
}

void StrictXml::fail(pugi::xml_node node, const std::string& what) const {
  throwBadInput(where_ + ":" + std::to_string(line(node)), describeElement(node) + ": " + what);
}

void StrictXml::failAttribute(pugi::xml_node node, const char* attribute, const std::string& what) const {
  throwBadInput(where_ + ":" + std::to_string(line(node, attribute)), describeElement(node, attribute) + ": " + what);
}

void StrictXml::allowOnly(pugi::xml_node node, std::initializer_list<const char*> attributes,
                          std::initializer_list<const char*> children) const {
  for (pugi::xml_attribute a = node.first_attribute(); a; a = a.next_attribute())
    if (!contains(attributes, a.name())) failAttribute(node, a.name(), "unknown attribute");
  for (pugi::xml_node child = node.first_child(); child; child = child.next_sibling()) {
    if (child.type() == pugi::node_element) {
      if (!contains(children, child.name())) fail(child, "unknown element inside <" + std::string(node.name()) + ">");
    } else if (child.type() == pugi::node_pcdata || child.type() == pugi::node_cdata) {
      fail(node, "text content is not allowed");
    }
  }
}

pugi::xml_node StrictXml::optionalChild(pugi::xml_node node, const char* name) const {
  pugi::xml_node first = node.child(name);
  if (first) {
    const pugi::xml_node second = first.next_sibling(name);
    if (second) fail(second, "given more than once");
  }
  return first;
}

std::optional<std::string> StrictXml::text(pugi::xml_node node, const char* attribute) const {
  const pugi::xml_attribute a = node.attribute(attribute);
  if (!a) return std::nullopt;
  return std::string(a.value());
}

std::string StrictXml::requiredText(pugi::xml_node node, const char* attribute) const {
  auto value = text(node, attribute);
  if (!value) failAttribute(node, attribute, "missing");
  if (value->empty()) failAttribute(node, attribute, "must not be empty");
  return *value;
}

std::optional<long long> StrictXml::integer(pugi::xml_node node, const char* attribute, long long min,
                                            long long max) const {
  const auto value = text(node, attribute);
  if (!value) return std::nullopt;
  long long parsed = 0;
  const char* begin = value->data();
  const char* end = begin + value->size();
  const auto [ptr, ec] = std::from_chars(begin, end, parsed);
  if (ec != std::errc() || ptr != end || value->empty())
    failAttribute(node, attribute, "not an integer");
  if (parsed < min || parsed > max)
    failAttribute(node, attribute, "out of range " + std::to_string(min) + ".." + std::to_string(max));
  return parsed;
}

std::optional<double> StrictXml::number(pugi::xml_node node, const char* attribute, double min, double max) const {
  const auto value = text(node, attribute);
  if (!value) return std::nullopt;
  double parsed = 0;
  const char* begin = value->data();
  const char* end = begin + value->size();
  const auto [ptr, ec] = std::from_chars(begin, end, parsed);
  if (ec != std::errc() || ptr != end || value->empty() || !std::isfinite(parsed))
    failAttribute(node, attribute, "not a number");
  if (parsed < min || parsed > max) {
    char range[96];
    std::snprintf(range, sizeof range, "out of range %g..%g", min, max);
    failAttribute(node, attribute, range);
  }
  return parsed;
}

std::optional<bool> StrictXml::boolean(pugi::xml_node node, const char* attribute) const {
  const auto value = text(node, attribute);
  if (!value) return std::nullopt;
  // xs:boolean's lexical forms, so that the schemas and this reader agree.
  if (*value == "true" || *value == "1") return true;
  if (*value == "false" || *value == "0") return false;
  failAttribute(node, attribute, "expected true or false");
}

}  // namespace divitor::batch
