#pragma once
// Writing the protocol's messages: an optional attribute is left out when it has no value
// (the schema's optional attributes are absent, never empty).
#include <string>

#include <pugixml.hpp>

namespace divitor::protocol {

inline void setIfNotEmpty(pugi::xml_node node, const char* name, const std::string& value) {
  if (!value.empty()) node.append_attribute(name) = value.c_str();
}

}  // namespace divitor::protocol
