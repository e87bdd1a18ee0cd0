#pragma once
// The headers every answer of the query endpoint carries (the viewer's pages and the API
// alike): a Content-Security-Policy that allows only this origin's scripts and styles (no
// inline script or style, no eval, no framing, no plug-ins), no MIME sniffing, no Referer
// leaving the page.
#include "scp/query/query_router.h"

namespace divitor::scp {

inline constexpr const char* kContentSecurityPolicy =
    "default-src 'none'; script-src 'self'; style-src 'self'; img-src 'self' blob: data:; connect-src 'self'; "
    "worker-src 'self' blob:; base-uri 'none'; form-action 'none'; frame-ancestors 'none'";

void addSecurityHeaders(HttpReply& reply);

}  // namespace divitor::scp
