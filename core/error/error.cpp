#include "core/error/error.h"

#include <cerrno>
#include <cstring>

namespace divitor {

namespace {
std::string compose(const std::string& where, const std::string& what) {
  return where.empty() ? what : where + ": " + what;
}
}  // namespace

Error::Error(ErrorKind kind, std::string where, std::string what)
    : std::runtime_error(compose(where, what)), kind_(kind), where_(std::move(where)), detail_(std::move(what)) {}

void throwBadInput(std::string where, std::string what) {
  throw Error(ErrorKind::BadInput, std::move(where), std::move(what));
}

void throwUnsupported(std::string where, std::string what) {
  throw Error(ErrorKind::Unsupported, std::move(where), std::move(what));
}

void throwIo(std::string where, std::string what) {
  const int err = errno;
  if (err != 0) what += std::string(" (") + std::strerror(err) + ")";
  throw Error(ErrorKind::Io, std::move(where), std::move(what));
}

void throwUsage(std::string what) { throw Error(ErrorKind::Usage, "", std::move(what)); }

const char* kindName(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::BadInput: return "bad input";
    case ErrorKind::Unsupported: return "unsupported";
    case ErrorKind::Io: return "i/o error";
    case ErrorKind::Usage: return "usage";
    case ErrorKind::Internal: return "internal error";
  }
  return "error";
}

int exitCode(ErrorKind kind) {
  switch (kind) {
    case ErrorKind::Usage: return 2;
    case ErrorKind::Internal: return 3;
    default: return 1;
  }
}

}  // namespace divitor
