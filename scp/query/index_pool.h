#pragma once
// Index connections shared by the endpoint's I/O threads: each request borrows one for
// its duration, so that reads run in parallel (SQLite WAL) instead of queueing on one.
#include <functional>
#include <memory>
#include <mutex>
#include <vector>

#include "core/archive/archive_index.h"

namespace divitor::scp {

class IndexPool {
 public:
  using Factory = std::function<std::unique_ptr<archive::ArchiveIndex>()>;
  explicit IndexPool(Factory factory) : factory_(std::move(factory)) {}

  // Returns its connection to the pool when destroyed.
  class Lease {
   public:
    Lease(IndexPool& pool, std::unique_ptr<archive::ArchiveIndex> index) : pool_(&pool), index_(std::move(index)) {}
    Lease(Lease&&) = default;
    ~Lease() {
      if (index_) pool_->release(std::move(index_));
    }
    archive::ArchiveIndex& operator*() const { return *index_; }

   private:
    IndexPool* pool_;
    std::unique_ptr<archive::ArchiveIndex> index_;
  };

  // A free connection, or a new one from the factory (which may throw divitor::Error).
  Lease acquire() {
    {
      std::lock_guard lock(mutex_);
      if (!free_.empty()) {
        auto index = std::move(free_.back());
        free_.pop_back();
        return Lease(*this, std::move(index));
      }
    }
    return Lease(*this, factory_());
  }

 private:
  Factory factory_;
  std::mutex mutex_;
  std::vector<std::unique_ptr<archive::ArchiveIndex>> free_;

  void release(std::unique_ptr<archive::ArchiveIndex> index) {
    std::lock_guard lock(mutex_);
    free_.push_back(std::move(index));
  }
};

}  // namespace divitor::scp
