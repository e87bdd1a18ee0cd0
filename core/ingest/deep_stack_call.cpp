#include "core/ingest/deep_stack_call.h"

#include <pthread.h>

#include <cstring>
#include <exception>
#include <string>

#include "core/error/error.h"

namespace divitor::ingest {

namespace {

struct Call {
  const std::function<void()>* fn;
  std::exception_ptr thrown;
};

void* runCall(void* arg) {
  auto* call = static_cast<Call*>(arg);
  try {
    (*call->fn)();
  } catch (...) {
    call->thrown = std::current_exception();
  }
  return nullptr;
}

}  // namespace

void callOnStack(std::size_t stackBytes, const std::function<void()>& fn) {
  pthread_attr_t attr;
  pthread_attr_init(&attr);
  int rc = pthread_attr_setstacksize(&attr, stackBytes);
  Call call{&fn, nullptr};
  pthread_t thread{};
  if (rc == 0) rc = pthread_create(&thread, &attr, &runCall, &call);
  pthread_attr_destroy(&attr);
  if (rc != 0)
    throw Error(ErrorKind::Internal, "parser thread",
                "cannot start a thread with a " + std::to_string(stackBytes) + "-byte stack: " + std::strerror(rc));
  pthread_join(thread, nullptr);
  if (call.thrown) std::rethrow_exception(call.thrown);
}

}  // namespace divitor::ingest
