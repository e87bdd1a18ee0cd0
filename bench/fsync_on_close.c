// LD_PRELOAD shim for bench/ingest: makes DCMTK storescp durable the cheapest way the issue
// allows, so that the bench can show what fsync-before-answer costs the anchor itself.
// storescp writes each received instance to its final .dcm name and closes it (fclose)
// before it sends the C-STORE response; here that close first fdatasyncs the file and then
// fsyncs its folder. No rename and no index: a lower bound on any durable server's work.
#define _GNU_SOURCE
#include <dlfcn.h>
#include <fcntl.h>
#include <libgen.h>
#include <limits.h>
#include <stdio.h>
#include <string.h>
#include <unistd.h>

static int endsWithDcm(const char* path, ssize_t length) {
  return length > 4 && strcmp(path + length - 4, ".dcm") == 0;
}

int fclose(FILE* stream) {
  static int (*realFclose)(FILE*);
  if (!realFclose) realFclose = (int (*)(FILE*))dlsym(RTLD_NEXT, "fclose");
  char link[64];
  char path[PATH_MAX] = {0};
  int durable = 0;
  const int fd = fileno(stream);
  if (fd >= 0) {
    snprintf(link, sizeof link, "/proc/self/fd/%d", fd);
    const ssize_t length = readlink(link, path, sizeof path - 1);
    durable = endsWithDcm(path, length);
  }
  if (durable && (fflush(stream) != 0 || fdatasync(fd) != 0)) {
    perror("fsync_on_close: fdatasync");
    durable = 0;
  }
  const int closed = realFclose(stream);
  if (durable) {
    const int folder = open(dirname(path), O_RDONLY | O_DIRECTORY);
    if (folder < 0 || fsync(folder) != 0) perror("fsync_on_close: folder fsync");
    if (folder >= 0) close(folder);
  }
  return closed;
}
