#include "scp/acceptor_network.h"

#include <arpa/inet.h>
#include <fcntl.h>
#include <netinet/in.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>

#include <dcmtk/dcmnet/dul.h>
#include <dcmtk/dcmnet/dulstruc.h>

#include "core/error/error.h"

namespace divitor::scp {

namespace {

int listenOn(const in_addr& address, int port, const std::string& where) {
  const int fd = ::socket(AF_INET, SOCK_STREAM | SOCK_CLOEXEC, 0);
  if (fd < 0) throwIo(where, std::string("socket() failed: ") + std::strerror(errno));
  const int one = 1;
  ::setsockopt(fd, SOL_SOCKET, SO_REUSEADDR, &one, sizeof one);
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_addr = address;
  addr.sin_port = htons(static_cast<uint16_t>(port));
  if (::bind(fd, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0 || ::listen(fd, SOMAXCONN) != 0) {
    const int err = errno;
    ::close(fd);
    throwIo(where, std::string("cannot listen: ") + std::strerror(err));
  }
  return fd;
}

}  // namespace

T_ASC_Network* openAcceptorNetwork(const std::string& bindAddress, int port, int timeoutSeconds) {
  const std::string where = bindAddress + ":" + std::to_string(port);
  in_addr address{};
  if (::inet_pton(AF_INET, bindAddress.c_str(), &address) != 1)
    throwIo(where, "the SCP listens on IPv4 addresses only (DCMTK 3.6.7 accepts IPv4)");
  const int fd = listenOn(address, port, where);
  // A valid external socket makes DCMTK skip creating its own listener; it is taken back
  // before any receive, which would otherwise read it as an already accepted connection.
  dcmExternalSocketHandle.set(fd);
  T_ASC_Network* network = nullptr;
  const OFCondition cond = ASC_initializeNetwork(NET_ACCEPTOR, port, timeoutSeconds, &network);
  dcmExternalSocketHandle.set(-1);
  if (cond.bad()) {
    ::close(fd);
    throwIo(where, std::string("DCMTK cannot initialise the network: ") + cond.text());
  }
  auto* key = static_cast<PRIVATE_NETWORKKEY*>(network->network);
  key->networkSpecific.TCP.listenSocket = fd;
  key->networkSpecific.TCP.port = port;
  return network;
}

}  // namespace divitor::scp
