#pragma once
// Protocol requests as XML: strict reading (no DTD or entities, size and depth limits,
// only known elements and attributes, every value checked) and writing.
#include <cstddef>
#include <string>
#include <string_view>

#include "core/protocol/messages.h"

namespace divitor::protocol {

inline constexpr std::size_t kMaxRequestFields = 100;      // <field> elements in one <set-fields>
inline constexpr std::size_t kMaxFieldValueBytes = 4096;   // a supplementary field's value
inline constexpr std::size_t kMaxTextBytes = 256;          // names, IDs and other short values
inline constexpr std::size_t kMaxNotesBytes = 4096;

// Throws BadInput "WHERE:LINE: <element attr="value">: what" for anything that is not one
// valid version-1 request of at most maxBytes; throws Unsupported "WHERE:LINE: ..." for
// another protocol version.
Request parseRequest(std::string_view xml, const std::string& where, std::size_t maxBytes = 1 << 20);
std::string requestXml(const Request& request);

// Validators shared with the response reader (and the CLI).
bool isValidDate(std::string_view yyyymmdd);    // 8 digits, a real calendar day
bool isValidFieldName(std::string_view name);   // 1..64 of [A-Za-z0-9._-], starting with a letter or digit
bool isValidClinicName(std::string_view name);  // 1..64 of [A-Za-z0-9._-], starting with a letter or digit

}  // namespace divitor::protocol
