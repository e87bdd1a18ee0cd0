#include "scp/listen_address.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/resource.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>

#include "core/error/error.h"

namespace divitor::scp {

namespace {

// The descriptor of this process's listening IPv4 TCP socket on `port`, or -1.
int findListener(int port) {
  rlimit lim{};
  ::getrlimit(RLIMIT_NOFILE, &lim);
  const int maxFd = lim.rlim_cur == RLIM_INFINITY || lim.rlim_cur > 65536 ? 65536 : static_cast<int>(lim.rlim_cur);
  for (int fd = 0; fd < maxFd; ++fd) {
    int listening = 0;
    socklen_t len = sizeof listening;
    if (::getsockopt(fd, SOL_SOCKET, SO_ACCEPTCONN, &listening, &len) != 0 || !listening) continue;
    sockaddr_in addr{};
    len = sizeof addr;
    if (::getsockname(fd, reinterpret_cast<sockaddr*>(&addr), &len) != 0 || addr.sin_family != AF_INET) continue;
    if (ntohs(addr.sin_port) == port) return fd;
  }
  return -1;
}

}  // namespace

bool restrictListenerToAddress(int port, const std::string& bindAddress) {
  in_addr address{};
  if (::inet_pton(AF_INET, bindAddress.c_str(), &address) != 1 || address.s_addr == htonl(INADDR_ANY)) return false;
  const std::string where = bindAddress + ":" + std::to_string(port);
  const int old = findListener(port);
  if (old < 0) throwIo(where, "cannot find DCMTK's listening socket to bind it to the address");
  const int flags = ::fcntl(old, F_GETFL);
  const int fdFlags = ::fcntl(old, F_GETFD);
  ::close(old);  // frees the port for the socket bound to the address
  const int fd = ::socket(AF_INET, SOCK_STREAM, 0);
  if (fd < 0) throwIo(where, "socket() failed");
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr = address;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, SOMAXCONN) != 0) {
    ::close(fd);
    throwIo(where, "cannot listen on the configured address");
  }
  if (flags >= 0) ::fcntl(fd, F_SETFL, flags);
  // Same descriptor number as before, so DCMTK's accept() now takes this socket (the
  // lowest free number is usually the one just closed: then there is nothing to move).
  if (fd != old) {
    if (::dup2(fd, old) < 0) {
      ::close(fd);
      throwIo(where, "dup2() of the listening socket failed");
    }
    ::close(fd);
  }
  if (fdFlags >= 0) ::fcntl(old, F_SETFD, fdFlags);
  return true;
}

}  // namespace divitor::scp
