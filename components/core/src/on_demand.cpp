// DDS writers created on demand: a publisher gets its writer once a reader of its topic in
// another participant is discovered (ContextOptions::writers_on_demand).
#include "transport_impl.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace omni::core {
namespace detail {

bool ContextCore::remote_reader_known(const std::string& topic) {
  std::lock_guard<std::mutex> d(demand_mutex);
  return remote_reader_topics.count(topic) != 0;
}

// Discovery thread: a reader of `topic` in another participant. Its writers, if any wait,
// are created by the demand thread (never here: creating a writer inside Fast DDS's
// discovery callback would take locks that the callback's caller holds).
void ContextCore::remote_reader_discovered(const std::string& topic) {
  {
    std::lock_guard<std::mutex> d(demand_mutex);
    if (!remote_reader_topics.insert(topic).second) return;  // known: its writers exist
    demanded.push_back(topic);
  }
  demand_cv.notify_one();
}

void ContextCore::demand_loop() {
  std::vector<std::string> topics_now;
  for (;;) {
    {
      std::unique_lock<std::mutex> d(demand_mutex);
      demand_cv.wait(d, [&] { return demand_stop || !demanded.empty(); });
      if (demand_stop) return;
      topics_now.swap(demanded);
    }
    // ros_graph_mutex before entity_mutex (the lock order of add_ros_node): each new writer
    // goes into its node's entry of ros_discovery_info while both are held, so a publisher
    // destroyed meanwhile cannot leave its gid behind.
    std::lock_guard<std::mutex> graph_lock(ros_graph_mutex);
    std::unique_lock<std::mutex> lk(entity_mutex);
    if (participant == nullptr) return;
    bool listed = false;
    for (const auto& topic : topics_now) {
      auto it = lazy_writers.find(topic);
      if (it == lazy_writers.end()) continue;  // no publisher of it (yet: its constructor will see the reader)
      const std::vector<LazyWriter*> waiting = std::move(it->second);
      lazy_writers.erase(it);
      for (LazyWriter* w : waiting) {
        try {
          w->create_writer_locked();
          listed = w->list_in_ros_graph_locked() || listed;
        } catch (const std::exception& e) {
          // Nobody to throw to: say it (the publisher goes on serving local subscriptions).
          std::fprintf(stderr, "omni::core: writer on demand: %s\n", e.what());
        }
      }
    }
    topics_now.clear();
    lk.unlock();
    // One sample for the writers of this round (the participant's whole record), written
    // outside entity_mutex.
    if (listed) {
      try {
        ros_graph_announce_locked();
      } catch (const std::exception& e) {
        std::fprintf(stderr, "omni::core: ros_discovery_info: %s\n", e.what());
      }
    }
  }
}

void ContextCore::stop_demand_thread() {
  if (!demand_thread.joinable()) return;
  {
    std::lock_guard<std::mutex> d(demand_mutex);
    demand_stop = true;
  }
  demand_cv.notify_one();
  demand_thread.join();
}

}  // namespace detail
}  // namespace omni::core
