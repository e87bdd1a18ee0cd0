#include "core/protocol/messages.h"

#include <array>
#include <utility>

namespace divitor::protocol {

namespace {

struct ErrorCodeInfo {
  ErrorCode code;
  const char* name;
  int status;
};

constexpr std::array<ErrorCodeInfo, 10> kErrorCodes{{
    {ErrorCode::BadRequest, "bad-request", 400},
    {ErrorCode::UnsupportedVersion, "unsupported-version", 400},
    {ErrorCode::Unauthorized, "unauthorized", 401},
    {ErrorCode::Forbidden, "forbidden", 403},
    {ErrorCode::NotFound, "not-found", 404},
    {ErrorCode::TooLarge, "too-large", 413},
    {ErrorCode::RangeNotSatisfiable, "range-not-satisfiable", 416},
    {ErrorCode::HeadersTooLarge, "headers-too-large", 431},
    {ErrorCode::Timeout, "timeout", 408},
    {ErrorCode::Internal, "internal", 500},
}};

const ErrorCodeInfo& info(ErrorCode code) {
  for (const ErrorCodeInfo& i : kErrorCodes)
    if (i.code == code) return i;
  return kErrorCodes.back();
}

}  // namespace

const char* errorCodeName(ErrorCode code) { return info(code).name; }
int httpStatus(ErrorCode code) { return info(code).status; }

std::optional<ErrorCode> errorCodeFromName(const std::string& name) {
  for (const ErrorCodeInfo& i : kErrorCodes)
    if (name == i.name) return i.code;
  return std::nullopt;
}

}  // namespace divitor::protocol
