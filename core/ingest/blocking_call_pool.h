#pragma once
// Threads that run blocking system calls (fsync, fdatasync) beside the caller's own work,
// so that a store overlaps its disk waits with parsing, hashing and the index insert.
// The pool grows to as many threads as calls in flight at once (one or two per
// association) and keeps them until it is destroyed; it never queues a call behind
// another one's disk wait.
#include <condition_variable>
#include <deque>
#include <functional>
#include <future>
#include <mutex>
#include <thread>
#include <vector>

namespace divitor::ingest {

// A call in flight. Waits for it in the destructor, so that what it refers to outlives it
// whatever path the caller leaves by; get() rethrows the call's exception.
class PendingCall {
 public:
  PendingCall() = default;
  explicit PendingCall(std::future<void> done) : done_(std::move(done)) {}
  PendingCall(PendingCall&&) = default;
  PendingCall& operator=(PendingCall&& other) noexcept;
  ~PendingCall() { wait(); }

  void get();  // precondition: started and not yet taken
  bool started() const { return done_.valid(); }  // a call that get() has not yet taken
  void wait() {
    if (done_.valid()) done_.wait();
  }

 private:
  std::future<void> done_;
};

class BlockingCallPool {
 public:
  BlockingCallPool() = default;
  ~BlockingCallPool();  // waits for calls in flight
  BlockingCallPool(const BlockingCallPool&) = delete;
  BlockingCallPool& operator=(const BlockingCallPool&) = delete;

  // Starts call on an idle thread (a new one when none is idle). Thread-safe.
  PendingCall run(std::function<void()> call);

 private:
  void serve();

  std::mutex mutex_;
  std::condition_variable wake_;
  std::deque<std::packaged_task<void()>> queue_;
  std::vector<std::thread> threads_;
  int idle_ = 0;
  bool stopping_ = false;
};

}  // namespace divitor::ingest
