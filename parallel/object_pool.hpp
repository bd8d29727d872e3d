// A pool of reusable scratch objects (kernel workspaces, derivative tiles)
// that calls lease for their length: lease(make) hands out an idle object, or
// make()'s new one when none is idle, and the Lease puts it back when it
// ends. The mutex is taken once when leasing and once when returning, so any
// number of calls may lease from one pool at once (Python releases the GIL)
// and each owns what it leased alone. After the first calls, leasing
// allocates nothing. A Lease must not outlive its pool (the pools live in a
// PreparedModel, the leases inside one call on it).
#pragma once

#include <memory>
#include <mutex>
#include <utility>
#include <vector>

namespace soadyn {

template <typename T>
class ObjectPool {
 public:
  class Lease {
   public:
    Lease(Lease&& other) noexcept = default;
    Lease& operator=(Lease&&) = delete;
    ~Lease() {
      if (!object_) return;
      const std::lock_guard<std::mutex> lock(pool_->mutex_);
      pool_->idle_.push_back(std::move(object_));
    }
    T& operator*() const { return *object_; }

   private:
    friend class ObjectPool;
    Lease(ObjectPool* pool, std::unique_ptr<T> object) : pool_(pool), object_(std::move(object)) {}
    ObjectPool* pool_;
    std::unique_ptr<T> object_;
  };

  // make() → std::unique_ptr<T>, called (outside the lock) when none is idle.
  template <typename Make>
  Lease lease(Make&& make) {
    {
      const std::lock_guard<std::mutex> lock(mutex_);
      if (!idle_.empty()) {
        std::unique_ptr<T> object = std::move(idle_.back());
        idle_.pop_back();
        return {this, std::move(object)};
      }
    }
    return {this, std::forward<Make>(make)()};
  }

 private:
  std::mutex mutex_;
  std::vector<std::unique_ptr<T>> idle_;
};

}  // namespace soadyn
