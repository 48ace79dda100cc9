#include "shm_locator.hpp"

#include <unistd.h>

#include <atomic>

#include <fastdds/rtps/transport/UDPv4TransportDescriptor.h>
#include <fastdds/rtps/transport/shared_mem/SharedMemTransportDescriptor.h>
#include <fastrtps/utils/IPFinder.h>
#include <fastrtps/utils/md5.h>

namespace omni::core::detail {

namespace {
// Fast DDS 2.9 shared-memory pitfall (eProsima/Fast-DDS#2811, fixed upstream by #4728 in
// later releases): a participant picks the lowest free participant id, and its SHM user-data
// port has the number of the UDP one, so a process started after one was SIGKILLed (a
// respawned controller) reuses the dead process's port. Opening it, Fast DDS finds the port
// "zombie" (its owner's lock is gone), unlinks the segment and creates a new one, while the
// processes still running keep writing into the old, unlinked segment they have mapped: the
// new process matches every writer and receives nothing (seen in 1 of 3 restarts here).
// When nothing else chose the user-data locators, give the SHM one a port unique to this
// process and participant (pid and a per-process count; pids of live processes differ),
// so a port is never reopened by another process while others hold it; UDP keeps its
// well-known port (port 0: Fast DDS calculates it, address 0: every allowed interface).
// Transports other than UDPv4 and SHM leave Fast DDS's defaults alone.
uint16_t compute_fastdds_host_id() {
  // As Fast DDS 2.9's Host::id() (src/cpp/utils/Host.hpp, not installed): the MD5 digest of
  // the host's IPv4 interface addresses (16-byte locator addresses), folded to 16 bits by
  // XOR; 127.0.0.1 as two bytes when the host has none. Checked against the host id in the
  // participant's GUID prefix (bytes 2 and 3) once the participant exists.
  rtps::LocatorList_t addresses;
  rtps::IPFinder::getIP4Address(&addresses);
  if (addresses.empty()) return static_cast<uint16_t>(127u | (1u << 8));
  MD5 md5;
  for (const auto& a : addresses) md5.update(a.address, static_cast<MD5::size_type>(sizeof a.address));
  md5.finalize();
  uint16_t id = 0;
  for (size_t i = 0; i < sizeof md5.digest; i += 2)
    id = static_cast<uint16_t>(id ^ ((static_cast<unsigned>(md5.digest[i]) << 8) | md5.digest[i + 1]));
  return id;
}

}  // namespace

// Once per process (the interface list is read through getifaddrs: ~0.3 ms here).
uint16_t fastdds_host_id() {
  static const uint16_t id = compute_fastdds_host_id();
  return id;
}

// True when it chose the user-data locators (an SHM one among them).
bool unique_shm_user_port(dds::DomainParticipantQos& pqos) {
  auto& wire = pqos.wire_protocol();
  if (!wire.default_unicast_locator_list.empty() || !wire.default_multicast_locator_list.empty()) return false;
  bool shm = false, udp = false;
  auto classify = [&](const std::shared_ptr<eprosima::fastdds::rtps::TransportDescriptorInterface>& t) {
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::SharedMemTransportDescriptor>(t)) {
      shm = true;
      return true;
    }
    if (std::dynamic_pointer_cast<eprosima::fastdds::rtps::UDPv4TransportDescriptor>(t)) {
      udp = true;
      return true;
    }
    return false;
  };
  for (const auto& t : pqos.transport().user_transports)
    if (!classify(t)) return false;
  if (pqos.transport().use_builtin_transports) shm = udp = true;  // Fast DDS 2.9 on Linux: UDPv4 + SHM
  if (!shm) return false;
  static std::atomic<uint32_t> count{0};
  rtps::Locator_t shm_locator;
  shm_locator.kind = LOCATOR_KIND_SHM;
  // The address Fast DDS 2.9 gives its own SHM locators ('U' for unicast, then the host id):
  // a peer uses an SHM locator only when it is "from this host" by these bytes. With an
  // all-zero address (this function's first version) every peer dropped the SHM locator and
  // sent all user traffic to the UDP one: samples of fastdds_loopback.xml, and the ACKNACKs
  // of every data-sharing sample, went over UDP on 127.0.0.1.
  const uint16_t host = fastdds_host_id();
  shm_locator.address[0] = 'U';
  shm_locator.address[1] = static_cast<rtps::octet>(host & 0xffu);
  shm_locator.address[2] = static_cast<rtps::octet>(host >> 8);
  // pid <= 2^22 (Linux's PID_MAX_LIMIT): pid * 256 + count fits 32 bits; above the UDP ports.
  shm_locator.port = 0x00010000u + static_cast<uint32_t>(::getpid()) * 256u + (count.fetch_add(1) & 0xffu);
  wire.default_unicast_locator_list.push_back(shm_locator);
  if (udp) {
    rtps::Locator_t udp_locator;  // kind UDPv4, address and port 0
    udp_locator.kind = LOCATOR_KIND_UDPv4;
    wire.default_unicast_locator_list.push_back(udp_locator);
  }
  return true;
}

}  // namespace omni::core::detail
