// Fault codes on the wire, named once for the controller, the hardware bridge and every
// reader of omni_msgs/msg/ControllerStatus (fault, hardware_fault) and HardwareStatus.
#pragma once

#include <cstdint>

#include "omni/hardware/hardware_interface.hpp"

namespace omni::runtime {

// ControllerStatus.fault: why the controller commands zero (0: it controls).
enum class ControllerFault : uint8_t {
  None = 0,
  InputsStale = 1,       // realtime watchdog: no fresh input for watchdog_periods
  NonFinite = 2,         // a non-finite or out-of-range value in the step: commanding zero
  EstimateDeadline = 3,  // realtime: the state_estimate DDS deadline was missed
};

inline const char* fault_name(ControllerFault f) {
  switch (f) {
    case ControllerFault::None: return "none";
    case ControllerFault::InputsStale: return "inputs_stale";
    case ControllerFault::NonFinite: return "non_finite";
    case ControllerFault::EstimateDeadline: return "state_estimate_deadline";
  }
  return "?";
}

// ControllerStatus.hardware_fault and HardwareStatus.fault: the bridge's latched fault.
using HardwareFault = hardware::Fault;
using hardware::fault_name;

inline constexpr uint8_t code(ControllerFault f) { return static_cast<uint8_t>(f); }
inline constexpr uint8_t code(HardwareFault f) { return static_cast<uint8_t>(f); }

}  // namespace omni::runtime
