// The Robotino HTTP code (cpp-httplib: robotino_rest.cpp, the bridge's client, and
// robotino_emulator.cpp, the emulator's server) is built as a module of its own,
// libomni_robotino_http.so, that the `omni` executable loads only when a RobotinoRest or a
// RobotinoEmulator is created. Linking cpp-httplib into every omni process cost each start
// ~2.5 ms (loading it and its brotli libraries, and its static initialiser, which loads
// OpenSSL's configuration) although only the Robotino bridge and the emulator use HTTP.
//
// RobotinoRest and RobotinoEmulator (the public classes) forward to these interfaces; the
// module's one exported symbol, omni_robotino_http_module(), gives their factories.
#pragma once

#include <string>

#include "omni/hardware/hardware_interface.hpp"
#include "omni/hardware/robotino_emulator.hpp"
#include "omni/hardware/robotino_rest.hpp"

namespace omni::hardware::detail {

struct RestBackend : HardwareInterface {
  virtual Vec3 sent_velocity() const = 0;
};

struct EmulatorBackend {
  virtual ~EmulatorBackend() = default;
  virtual bool start(std::string* error) = 0;
  virtual void stop() = 0;
  virtual int port() const = 0;
  virtual void inject(const EmulatorFault& fault) = 0;
  virtual std::string state_json() const = 0;
  virtual double robot_time() const = 0;
  virtual std::string summary() const = 0;
};

// Bumped whenever these interfaces or the config structs change: the loader refuses a
// module built from other sources (a stale build directory) instead of misusing it.
inline constexpr int kHttpModuleAbi = 2;

struct HttpModuleApi {
  int abi;
  RestBackend* (*make_rest)(const RobotinoRestConfig& config);
  EmulatorBackend* (*make_emulator)(const EmulatorConfig& config);
};

// The module's file name and its entry point (extern "C").
inline constexpr const char* kHttpModuleFile = "libomni_robotino_http.so";
inline constexpr const char* kHttpModuleEntry = "omni_robotino_http_module";

// Loads the module on first use (thread-safe) and returns its factories. Throws
// std::runtime_error naming every path tried when it is missing or does not match.
const HttpModuleApi& http_module();

// Defined in the module (robotino_rest.cpp, robotino_emulator.cpp).
RestBackend* make_rest_http(const RobotinoRestConfig& config);
EmulatorBackend* make_emulator_http(const EmulatorConfig& config);

}  // namespace omni::hardware::detail
