// Topics of a Context (one DDS Topic per name, shared by its endpoints), the registry of local
// publishers and subscriptions, and the teardown of every entity.
#include "transport_impl.hpp"

#include <fastdds/dds/domain/DomainParticipantFactory.hpp>

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace omni::core {
namespace detail {

TopicEntry& ContextCore::acquire_topic_locked(const std::string& name, dds::TypeSupport type) {
  if (name.empty()) throw std::invalid_argument("omni::core: empty DDS topic name");
  const std::string type_name = type.get_type_name();
  if (registered_types.count(type_name) != 0) {
    // One TopicDataType per type name per participant: a raw endpoint (bytes) and a
    // typed one (struct) of the same type cannot share it.
    dds::TypeSupport registered = participant->find_type(type_name);
    if (!registered.empty() && typeid(*registered.get()) != typeid(*type.get())) {
      throw std::invalid_argument("omni::core: type " + type_name +
                                  " is already used by this Context with another (raw/typed) type support");
    }
  }
  auto it = topics.find(name);
  if (it != topics.end()) {
    if (it->second.type_name != type_name) {
      throw std::invalid_argument("omni::core: topic " + name + " already has type " + it->second.type_name +
                                  ", not " + type_name);
    }
    ++it->second.refs;
    return it->second;
  }
  if (registered_types.count(type_name) == 0) {
    // No TypeObject / TypeInformation in the endpoints' discovery data (as rmw_fastrtps): the
    // generated types register none, and filling them in created Fast DDS's TypeObjectFactory
    // with its builtin annotation types at the first endpoint, ~2 ms of every process's start.
    type->auto_fill_type_object(false);
    type->auto_fill_type_information(false);
    if (type.register_type(participant) != ReturnCode_t::RETCODE_OK) {
      throw std::runtime_error("omni::core: cannot register type " + type_name);
    }
    registered_types.insert(type_name);
  }
  dds::Topic* topic = participant->create_topic(name, type_name, dds::TOPIC_QOS_DEFAULT);
  if (topic == nullptr) throw std::runtime_error("omni::core: cannot create topic " + name);
  TopicEntry& e = topics[name];
  e.topic = topic;
  e.type_name = type_name;
  e.refs = 1;
  return e;
}

void ContextCore::release_topic_locked(const std::string& name) {
  auto it = topics.find(name);
  if (it == topics.end()) return;
  if (--it->second.refs > 0) return;
  if (participant != nullptr) participant->delete_topic(it->second.topic);
  topics.erase(it);
}

void ContextCore::teardown() {
  shutdown();
  stop_demand_thread();  // before entity_mutex: it takes it
  {
    std::lock_guard<std::mutex> lk(entity_mutex);
    if (participant == nullptr) return;
    // Readers and writers first (they reference topics), then the rest.
    // detach_locked() does not erase from `endpoints`; iterate over a copy.
    const std::set<EndpointBase*> all = endpoints;
    for (EndpointBase* e : all) e->detach_locked();
    endpoints.clear();
    for (auto& [name, entry] : topics) participant->delete_topic(entry.topic);
    topics.clear();
    if (publisher != nullptr) participant->delete_publisher(publisher);
    if (subscriber != nullptr) participant->delete_subscriber(subscriber);
    publisher = nullptr;
    subscriber = nullptr;
    dds::DomainParticipantFactory::get_instance()->delete_participant(participant);
    participant = nullptr;
  }
  // Destroy queued tasks (they may own user objects) outside every lock.
  Ring<QueueItem> drained(1);
  {
    std::lock_guard<std::mutex> q(queue_mutex);
    drained.swap(queue);
  }
}

void ContextCore::add_local_subscription(const std::string& topic, std::weak_ptr<SubscriptionBase> sub) {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto& list = local_subs[topic];
  auto next = list ? std::make_shared<std::vector<std::weak_ptr<SubscriptionBase>>>(*list)
                   : std::make_shared<std::vector<std::weak_ptr<SubscriptionBase>>>();
  next->push_back(std::move(sub));
  list = std::move(next);
}

void ContextCore::remove_local_subscription(const std::string& topic, const SubscriptionBase* sub) {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto it = local_subs.find(topic);
  if (it == local_subs.end() || !it->second) return;
  auto next = std::make_shared<std::vector<std::weak_ptr<SubscriptionBase>>>();
  for (const auto& w : *it->second) {
    // Compare by owner-independent address: expired entries (the one being
    // destroyed included) are removed too.
    auto s = w.lock();
    if (s && s.get() != sub) next->push_back(w);
  }
  if (next->empty()) {
    local_subs.erase(it);
  } else {
    it->second = std::move(next);
  }
}

size_t ContextCore::local_subscription_count(const std::string& topic) const {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto it = local_subs.find(topic);
  return it == local_subs.end() || !it->second ? 0 : it->second->size();
}

void ContextCore::add_local_publisher(const std::string& topic, int delta) {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto& n = local_pubs[topic];
  n = static_cast<size_t>(static_cast<long>(n) + delta);
  if (n == 0) local_pubs.erase(topic);
}

size_t ContextCore::local_publisher_count(const std::string& topic) const {
  std::lock_guard<std::mutex> lk(local_mutex);
  auto it = local_pubs.find(topic);
  return it == local_pubs.end() ? 0 : it->second;
}

}  // namespace detail
}  // namespace omni::core
