// What the Context and its endpoints share: the endpoint base the Context detaches at
// teardown, the executor's queue items and ring, the topic entries, GUIDs as Gids.
#pragma once

#include "type_support.hpp"

namespace omni::core::detail {

int64_t now_ns();
uint64_t guid_hash(const rtps::GUID_t& guid);

class SubscriptionBase;
class ContextCore;
class RosGraph;  // ros_graph.cpp: ros_discovery_info
// ContextOptions::ros_distro ("" -> environment) -> "humble" | "jazzy" | "off";
// std::invalid_argument for anything else.
std::string resolve_ros_distro(const std::string& requested);

// GUID bytes (prefix + entity id), as ROS 2's rmw layers copy them into a Gid.
inline Gid gid_of(const rtps::GUID_t& guid) {
  Gid g{};
  for (size_t i = 0; i < 12; ++i) g[i] = guid.guidPrefix.value[i];
  for (size_t i = 0; i < 4; ++i) g[12 + i] = guid.entityId.value[i];
  return g;
}

// A sample marked as the end of the run (Publisher::publish_end_of_run): its related sample
// identity names its own writer with the marker's sequence number.
inline bool is_end_of_run_marker(const dds::SampleInfo& info) {
  const rtps::SampleIdentity& r = info.related_sample_identity;
  return r.sequence_number().high == kEndOfRunMarkerHigh && r.writer_guid() == info.sample_identity.writer_guid();
}

// The sender token a sample carries (Publisher::set_sender_token), all zero if none.
inline Gid sender_token_of(const dds::SampleInfo& info) {
  const rtps::SampleIdentity& r = info.related_sample_identity;
  if (r.sequence_number().high != kSenderTokenHigh) return Gid{};
  return gid_of(r.writer_guid());
}

// Anything owning a DDS entity of the participant; the Context detaches all
// of them before deleting the participant.
class EndpointBase {
 public:
  virtual ~EndpointBase() = default;
  // Called with ContextCore::entity_mutex held. Deletes the DDS entity.
  virtual void detach_locked() = 0;
};

// A FIFO that keeps its storage: it grows (doubling) only when full and never
// shrinks, so a queue in steady state (the executor queue, a subscription's
// pending samples) allocates nothing per item. Popped slots are reset to T()
// (a token's weak_ptr, a task's closure are released at once).
template <class T>
class Ring {
 public:
  explicit Ring(size_t capacity) : slots_(std::max<size_t>(capacity, 1)) {}
  bool empty() const { return count_ == 0; }
  size_t size() const { return count_; }
  T& front() { return slots_[head_]; }
  template <class U>
  void push_back(U&& item) {
    if (count_ == slots_.size()) grow();
    slots_[(head_ + count_) % slots_.size()] = std::forward<U>(item);
    ++count_;
  }
  void pop_front() {
    slots_[head_] = T();
    head_ = (head_ + 1) % slots_.size();
    --count_;
  }
  void clear() {
    while (!empty()) pop_front();
  }
  // Room for `n` items without growing.
  void reserve(size_t n) {
    if (n > slots_.size()) relayout(n);
  }
  void swap(Ring& other) noexcept {
    slots_.swap(other.slots_);
    std::swap(head_, other.head_);
    std::swap(count_, other.count_);
  }

 private:
  void grow() { relayout(slots_.size() * 2); }
  void relayout(size_t capacity) {
    std::vector<T> next(capacity);
    for (size_t i = 0; i < count_; ++i) next[i] = std::move(slots_[(head_ + i) % slots_.size()]);
    slots_.swap(next);
    head_ = 0;
  }
  std::vector<T> slots_;
  size_t head_ = 0;
  size_t count_ = 0;
};

// One queued executor item: either a posted task or "deliver the oldest
// pending message of this subscription".
struct QueueItem {
  std::function<void()> task;
  std::weak_ptr<SubscriptionBase> subscription;
  // Context::post_blocking: run by the executor thread only, never drained inline on a
  // receive thread (drain_inline stops in front of it, so the order stays).
  bool executor_thread = false;
};

class SubscriptionBase {
 public:
  virtual ~SubscriptionBase() = default;
  // Called by the executor with `lock` (on ContextCore::queue_mutex) held:
  // pops the oldest pending message, releases the lock, runs the callback.
  // Returns false (lock still held) if nothing was pending.
  virtual bool deliver_front(std::unique_lock<std::mutex>& lock) = 0;
};

// One DDS Topic per name per participant, shared by its endpoints.
struct TopicEntry {
  dds::Topic* topic = nullptr;
  std::string type_name;
  int refs = 0;
};

}  // namespace omni::core::detail
