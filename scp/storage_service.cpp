#include "scp/storage_service.h"

#include "core/error/error.h"

namespace divitor::scp {

namespace {
std::atomic<StorageService*> installed{nullptr};
}

void StorageService::install() { installed.store(this); }

StorageService::~StorageService() {
  StorageService* self = this;
  installed.compare_exchange_strong(self, nullptr);
}

StorageService& StorageService::current() {
  StorageService* s = installed.load();
  if (!s) throw Error(ErrorKind::Internal, "divitor-scp", "no storage service installed for the association workers");
  return *s;
}

bool StorageService::admit() {
  int now = active_.load();
  while (now < scp_.maxAssociations) {
    if (active_.compare_exchange_weak(now, now + 1)) {
      metrics_.associationsOpen.add(1);
      return true;
    }
  }
  return false;
}

}  // namespace divitor::scp
