#include "scp/association_teardown.h"

#include <poll.h>
#include <sys/socket.h>

namespace divitor::scp {

void closeAfterGrace(int fd, std::chrono::milliseconds grace) {
  if (fd < 0) return;
  // Readable: the peer closed (or sent something DCMTK's drop will read and discard).
  pollfd p{fd, POLLIN | POLLRDHUP, 0};
  if (::poll(&p, 1, static_cast<int>(grace.count())) > 0) return;
  ::shutdown(fd, SHUT_RDWR);  // our FIN; the socket reads EOF, so DCMTK's wait returns
}

}  // namespace divitor::scp
