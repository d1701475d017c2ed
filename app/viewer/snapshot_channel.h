#pragma once
// The hand-off between the engine thread and the UI thread, after MuJoCo `simulate`:
// the publisher builds a complete immutable value, then swaps a pointer to it in under a
// short lock; the consumer copies the pointer under the same lock and reads the value
// without it. The lock guards one shared_ptr copy (a few nanoseconds), never a step or a
// frame, so neither side can hold the other up. Alternatives considered:
// std::atomic<std::shared_ptr> (C++20; libstdc++ 12 implements it with a lock anyway and
// ThreadSanitizer understands a plain mutex better) and a triple buffer (needs mutable
// slots; our values are immutable and shared by several readers: the UI, the recorder).
#include <atomic>
#include <cstdint>
#include <memory>
#include <mutex>
#include <vector>

namespace decm::app {

// A mailbox holding the latest published value of T. Owned by whoever connects the two
// threads (the viewer's EngineThread); publish() from one producer thread, latest() and
// seq() from any thread. A value once published is never written again: readers may keep
// their shared_ptr as long as they like.
template <class T>
class SnapshotChannel {
 public:
  // Replaces the latest value. The old value is released outside the lock, so a large
  // destructor never runs while the consumer waits.
  void publish(std::shared_ptr<const T> v) {
    {
      std::lock_guard<std::mutex> lock(mutex_);
      latest_.swap(v);
      seq_.fetch_add(1, std::memory_order_release);
    }
    // v now holds the previous value and is dropped here, unlocked.
  }
  // The latest value (null before the first publish). Never blocks for longer than one
  // pointer copy.
  std::shared_ptr<const T> latest() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return latest_;
  }
  // How many values were published; lets the consumer skip a redraw when nothing changed.
  std::uint64_t seq() const { return seq_.load(std::memory_order_acquire); }

 private:
  mutable std::mutex mutex_;
  std::shared_ptr<const T> latest_;
  std::atomic<std::uint64_t> seq_{0};
};

// Requests from the UI that carry data (restart with an edited Config, save to a path).
// The UI pushes; the engine thread drains them between steps. Owned by EngineThread;
// push() and drain() from any thread, each under a short lock.
template <class T>
class CommandQueue {
 public:
  void push(T c) {
    std::lock_guard<std::mutex> lock(mutex_);
    pending_.push_back(std::move(c));
    nonempty_.store(true, std::memory_order_release);
  }
  // Takes everything pending, in order. Cheap when empty (one atomic load, no lock).
  std::vector<T> drain() {
    std::vector<T> out;
    if (!nonempty_.load(std::memory_order_acquire)) return out;
    std::lock_guard<std::mutex> lock(mutex_);
    out.swap(pending_);
    nonempty_.store(false, std::memory_order_release);
    return out;
  }

 private:
  std::mutex mutex_;
  std::vector<T> pending_;
  std::atomic<bool> nonempty_{false};
};

}  // namespace decm::app
