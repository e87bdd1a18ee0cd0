#pragma once
// Protocol responses as XML: written by the server, read strictly by the client.
#include <cstddef>
#include <string>
#include <string_view>

#include "core/protocol/messages.h"

namespace divitor::protocol {

std::string responseXml(const Response& response);
// Throws BadInput "WHERE:LINE: ..." for anything that is not one valid version-1 response.
Response parseResponse(std::string_view xml, const std::string& where, std::size_t maxBytes = 256 << 20);

}  // namespace divitor::protocol
