// Two DDS participants in one process whose writers assert AUTOMATIC liveliness every few
// milliseconds (the WLP timers of both participants fire all the time), then a probe: a new
// writer in the first participant and a new reader in the second must match.
//
//   liveliness_stress omni|fastdds|fastdds-profile SECONDS
//
// omni: the participants are two omni::core::Context (what a container with the Foxglove
// bridge, or a Python tool with two contexts, has). fastdds: two raw Fast DDS participants
// with Fast DDS's own library settings (intraprocess delivery FULL). fastdds-profile: the
// same with the library settings of the profile file (config/fastdds_*.xml: USER_DATA_ONLY).
// All load OMNI_FASTDDS_PROFILE and use ROS_DOMAIN_ID.
//
// With Fast DDS 2.9.1's defaults the two participants' event threads deadlock on each other's
// PDP mutex (see avoid_builtin_intraprocess_deadlock() in components/core/src/participant.cpp),
// and nothing matches any more. Prints "probe matched after N ms" and exits 0, or "probe not
// matched in 5 s (deadlocked)" and exits 1, as it does when it is still running 10 s after the
// stress (the main thread stopped too). Ends with _Exit: a deadlocked participant cannot
// be deleted.
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <string>
#include <thread>
#include <unistd.h>
#include <vector>

#include <fastdds/dds/domain/DomainParticipant.hpp>
#include <fastdds/dds/domain/DomainParticipantFactory.hpp>
#include <fastdds/dds/publisher/DataWriter.hpp>
#include <fastdds/dds/publisher/Publisher.hpp>
#include <fastdds/dds/publisher/qos/DataWriterQos.hpp>
#include <fastdds/dds/subscriber/DataReader.hpp>
#include <fastdds/dds/subscriber/Subscriber.hpp>
#include <fastdds/dds/subscriber/qos/DataReaderQos.hpp>
#include <fastdds/dds/topic/Topic.hpp>
#include <fastdds/dds/topic/TypeSupport.hpp>
#include <fastrtps/xmlparser/XMLProfileManager.h>

#include "mw_samples.hpp"
#include "omni/core/transport.hpp"
#include "omni_msgs/msg/StateEstimatePubSubTypes.h"

namespace fdds = eprosima::fastdds::dds;
using namespace std::chrono_literals;
using Msg = omni_msgs::msg::StateEstimate;

namespace {

const auto kLease = 20ms;  // AUTOMATIC liveliness: WLP asserts it several times per lease
const auto kProbeTimeout = 5s;

std::string topic(const std::string& name) { return "rt/omni_test_" + std::to_string(::getpid()) + "/" + name; }

int domain() {
  const char* d = std::getenv("ROS_DOMAIN_ID");
  return d != nullptr ? std::atoi(d) : 0;
}

int report(bool matched, std::chrono::steady_clock::time_point since) {
  if (matched)
    std::printf("probe matched after %lld ms\n",
                static_cast<long long>(std::chrono::duration_cast<std::chrono::milliseconds>(
                                           std::chrono::steady_clock::now() - since)
                                           .count()));
  else
    std::printf("probe not matched in %lld s (deadlocked)\n", static_cast<long long>(kProbeTimeout.count()));
  std::fflush(stdout);
  std::_Exit(matched ? 0 : 1);
}

int run_omni(std::chrono::seconds stress) {
  omni::core::ContextOptions o;
  o.domain_id = domain();
  if (const char* p = std::getenv("OMNI_FASTDDS_PROFILE")) o.profile_file = p;
  o.participant_name = "stress_a";
  omni::core::Context a(o);
  o.participant_name = "stress_b";
  omni::core::Context b(o);
  const omni::core::QosProfile qos = omni::core::realtime_qos(0ns, kLease);
  std::atomic<long> received{0};
  auto on = [&](const Msg&, const omni::core::MessageInfo&) { ++received; };
  auto pa = a.create_publisher<Msg>(topic("a"), qos);
  auto pb = b.create_publisher<Msg>(topic("b"), qos);
  auto sa = a.create_subscription<Msg>(topic("b"), on, qos);
  auto sb = b.create_subscription<Msg>(topic("a"), on, qos);
  std::atomic<bool> stop{false};
  std::thread spin_a([&] { while (!stop) a.spin_once(10ms); });
  std::thread spin_b([&] { while (!stop) b.spin_once(10ms); });
  const auto end = std::chrono::steady_clock::now() + stress;
  for (uint64_t i = 0; std::chrono::steady_clock::now() < end; ++i) {
    pa->publish(omni::test::Sample<Msg>::make(i));
    pb->publish(omni::test::Sample<Msg>::make(i));
    std::this_thread::sleep_for(1ms);
  }
  std::printf("stress %lld s: %ld samples received\n", static_cast<long long>(stress.count()), received.load());
  const auto since = std::chrono::steady_clock::now();
  auto probe_sub = b.create_subscription<Msg>(topic("probe"), on, omni::core::control_path_qos());
  auto probe_pub = a.create_publisher<Msg>(topic("probe"), omni::core::control_path_qos());
  return report(probe_pub->wait_for_subscriptions(1, std::chrono::duration_cast<std::chrono::milliseconds>(kProbeTimeout)),
                since);
}

struct Raw {
  fdds::DomainParticipant* participant = nullptr;
  fdds::Publisher* pub = nullptr;
  fdds::Subscriber* sub = nullptr;
  fdds::TypeSupport type{new omni_msgs::msg::StateEstimatePubSubType()};

  explicit Raw(const char* name) {
    auto* factory = fdds::DomainParticipantFactory::get_instance();
    fdds::DomainParticipantQos pq;
    factory->get_default_participant_qos(pq);
    pq.name(name);
    participant = factory->create_participant(domain(), pq);
    if (participant == nullptr) {
      std::fprintf(stderr, "liveliness_stress: no participant\n");
      std::_Exit(3);
    }
    type.register_type(participant);
    pub = participant->create_publisher(fdds::PUBLISHER_QOS_DEFAULT);
    sub = participant->create_subscriber(fdds::SUBSCRIBER_QOS_DEFAULT);
  }
  fdds::Topic* topic_of(const std::string& name) {
    return participant->create_topic(name, type.get_type_name(), fdds::TOPIC_QOS_DEFAULT);
  }
  fdds::DataWriter* writer(const std::string& name, bool lively) {
    fdds::DataWriterQos q;
    pub->get_default_datawriter_qos(q);
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    if (lively) {
      q.liveliness().kind = fdds::AUTOMATIC_LIVELINESS_QOS;
      q.liveliness().lease_duration = eprosima::fastrtps::Duration_t(0, 20000000);
      q.liveliness().announcement_period = eprosima::fastrtps::Duration_t(0, 2000000);
    }
    return pub->create_datawriter(topic_of(name), q);
  }
  fdds::DataReader* reader(const std::string& name) {
    fdds::DataReaderQos q;
    sub->get_default_datareader_qos(q);
    q.reliability().kind = fdds::RELIABLE_RELIABILITY_QOS;
    return sub->create_datareader(topic_of(name), q);
  }
};

int run_fastdds(std::chrono::seconds stress, bool profile_settings) {
  auto* factory = fdds::DomainParticipantFactory::get_instance();
  if (const char* p = std::getenv("OMNI_FASTDDS_PROFILE")) {
    factory->load_profiles();
    if (factory->load_XML_profiles_file(p) != ReturnCode_t::RETCODE_OK) {
      std::fprintf(stderr, "liveliness_stress: cannot load %s\n", p);
      return 2;
    }
    factory->set_default_participant_qos(fdds::PARTICIPANT_QOS_DEFAULT);
  }
  namespace xml = eprosima::fastrtps::xmlparser;
  if (!profile_settings) {  // Fast DDS's default
    eprosima::fastrtps::LibrarySettingsAttributes s = xml::XMLProfileManager::library_settings();
    s.intraprocess_delivery = eprosima::fastrtps::INTRAPROCESS_FULL;
    xml::XMLProfileManager::library_settings(s);
  }
  std::printf("intraprocess delivery %s\n",
              xml::XMLProfileManager::library_settings().intraprocess_delivery == eprosima::fastrtps::INTRAPROCESS_FULL
                  ? "FULL"
                  : "not FULL");
  Raw a("stress_a"), b("stress_b");
  fdds::DataWriter* wa = a.writer(topic("a"), true);
  fdds::DataWriter* wb = b.writer(topic("b"), true);
  a.reader(topic("b"));
  b.reader(topic("a"));
  const auto end = std::chrono::steady_clock::now() + stress;
  Msg m = omni::test::Sample<Msg>::make(0);
  while (std::chrono::steady_clock::now() < end) {
    wa->write(&m);
    wb->write(&m);
    std::this_thread::sleep_for(1ms);
  }
  std::printf("stress %lld s\n", static_cast<long long>(stress.count()));
  const auto since = std::chrono::steady_clock::now();
  b.reader(topic("probe"));
  fdds::DataWriter* probe = a.writer(topic("probe"), false);
  bool matched = false;
  while (!matched && std::chrono::steady_clock::now() - since < kProbeTimeout) {
    fdds::PublicationMatchedStatus st;
    probe->get_publication_matched_status(st);
    matched = st.current_count > 0;
    if (!matched) std::this_thread::sleep_for(10ms);
  }
  return report(matched, since);
}

}  // namespace

int main(int argc, char** argv) {
  const std::string mode = argc == 3 ? argv[1] : "";
  if ((mode != "omni" && mode != "fastdds" && mode != "fastdds-profile") || std::atoi(argv[2]) <= 0) {
    std::fprintf(stderr, "usage: liveliness_stress omni|fastdds|fastdds-profile SECONDS\n");
    return 2;
  }
  const std::chrono::seconds stress(std::atoi(argv[2]));
  std::setvbuf(stdout, nullptr, _IOLBF, 0);
  // A deadlock can also stop the main thread (creating an endpoint, writing): a watchdog.
  std::thread([stress] {
    std::this_thread::sleep_for(stress + kProbeTimeout + 5s);
    std::printf("still running %lld s after the stress began (deadlocked)\n",
                static_cast<long long>((stress + kProbeTimeout + 5s).count()));
    std::_Exit(1);
  }).detach();
  return mode == "omni" ? run_omni(stress) : run_fastdds(stress, mode == "fastdds-profile");
}
