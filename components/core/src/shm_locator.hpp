// The shared-memory locator of our participants (Fast DDS 2.9 pitfalls, see shm_locator.cpp).
#pragma once

#include <cstdint>

#include "transport_impl.hpp"

#include <fastdds/dds/domain/qos/DomainParticipantQos.hpp>

namespace omni::core::detail {

// Fast DDS 2.9's host id (the MD5 of the IPv4 interface addresses folded to 16 bits), once per process.
uint16_t fastdds_host_id();
// When nothing else chose the user-data locators, an SHM locator with a port unique to this
// process and participant; true when it chose them (an SHM one among them).
bool unique_shm_user_port(dds::DomainParticipantQos& pqos);

}  // namespace omni::core::detail
