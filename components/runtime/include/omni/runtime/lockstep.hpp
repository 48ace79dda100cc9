// The lockstep protocol shared by the graph's components (DESIGN.md "Time").
//
// The simulator owns time. For step k it publishes measured_pose(k), ground_truth(k) and
// /clock(t_k); the trajectory answers with reference(k), the observer with
// state_estimate(k), the controller with wheel_command(k); only then does the simulator
// integrate one control period and publish step k + 1. Every computation happens exactly
// once per step, in the same order as the direct runner, so the logs are bit-identical.
//
// Robustness without giving up determinism: a message published before its reader was
// discovered is lost (VOLATILE), and a deactivated component may miss one. So the
// simulator re-publishes step k when its command has not come within a timeout, and every
// component answers a repeated input of the step it already computed by re-publishing
// its cached output (never by computing again). Older inputs are ignored.
//
// The run ends when the simulator publishes step N = duration * control_rate: the
// trajectory and observer finish on it; the controller finishes after command N - 1.
#pragma once

#include <chrono>

namespace omni::runtime {

// The topic the simulator's time goes out on: ROS 2's global /clock by default. Robots that
// each run their own lockstep simulator in one DDS domain set `clock_topic: clock` (it
// then resolves in the robot's namespace, /<ns>/clock), or their ticks would mix.
constexpr const char* kDefaultClockTopic = "/clock";

// Default retransmission timeout of the simulator (wall clock), parameter
// `lockstep.retransmit_ms`.
constexpr double kDefaultRetransmitMs = 200.0;

// How long the simulator waits at start for its readers before the first step anyway.
constexpr std::chrono::milliseconds kStartupMatchTimeout{10000};

}  // namespace omni::runtime
