// The physical bounds every received sample is checked against (runtime/input_guard.hpp).
#pragma once

#include "omni/scenario/params.hpp"

namespace omni::scenario {

// Physical bounds of the samples ("/**" limits.*: every component reads the same).
struct InputLimits {
  double max_position = 1000.0;     // |x|, |y|, m
  double max_angle = 1.0e6;         // |phi|, rad (unwrapped: many turns are fine)
  double max_velocity = 20.0;       // |x_dot|, |y_dot| m/s and |phi_dot| rad/s
  double max_acceleration = 200.0;  // reference accelerations
  double max_torque = 100.0;        // wheel torque commands, N m
  double max_rpm = 20000.0;         // motor set points
  double max_age = 1.0;             // s of sim time: a sample this much older than the newest is stale
  // s of graph time: a sample stamped further ahead of the receiver's own clock (sim time in
  // lockstep, the wall clock on the graph's time scale in realtime) is dropped
  // (future_stamp), and so is one whose seq lies more than ceil(max_future * control_rate)
  // steps ahead of the step the receiver expects (seq_window). Across hosts, realtime
  // clocks are the receivers' own: the bound holds the graph's steps, not the hosts'
  // wall clocks, to it (docs/security.md "Samples from the future").
  double max_future = 1.0;
};

InputLimits load_limits(const params::ParameterSet& p);

}  // namespace omni::scenario
