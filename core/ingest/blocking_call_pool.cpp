#include "core/ingest/blocking_call_pool.h"

namespace divitor::ingest {

PendingCall& PendingCall::operator=(PendingCall&& other) noexcept {
  wait();
  done_ = std::move(other.done_);
  return *this;
}

void PendingCall::get() {
  std::future<void> done = std::move(done_);
  done.get();
}

BlockingCallPool::~BlockingCallPool() {
  {
    std::lock_guard lock(mutex_);
    stopping_ = true;
  }
  wake_.notify_all();
  for (std::thread& t : threads_) t.join();
}

PendingCall BlockingCallPool::run(std::function<void()> call) {
  std::packaged_task<void()> task(std::move(call));
  PendingCall pending(task.get_future());
  {
    std::lock_guard lock(mutex_);
    queue_.push_back(std::move(task));
    // Counted idle threads may already be claimed by earlier calls still in the queue.
    if (idle_ < static_cast<int>(queue_.size())) threads_.emplace_back([this] { serve(); });
  }
  wake_.notify_one();
  return pending;
}

void BlockingCallPool::serve() {
  std::unique_lock lock(mutex_);
  for (;;) {
    ++idle_;
    wake_.wait(lock, [this] { return stopping_ || !queue_.empty(); });
    --idle_;
    if (queue_.empty()) return;  // stopping, nothing left to run
    std::packaged_task<void()> task = std::move(queue_.front());
    queue_.pop_front();
    lock.unlock();
    task();  // an exception is kept in the task's future
    lock.lock();
  }
}

}  // namespace divitor::ingest
