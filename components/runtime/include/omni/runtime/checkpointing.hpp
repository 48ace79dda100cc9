// A controller's learnt state across restarts (omni/scenario/checkpoint.hpp for the file):
// `checkpoint.file` written every `checkpoint.every` steps and at shutdown, atomically;
// `checkpoint.resume` loads it at configure time (a respawned controller continues with what
// it had learnt; a fresh run starts from zero weights unless asked, so reproductions stay
// reproductions).
#pragma once

#include <cstdint>
#include <string>

#include "omni/controller/controller.hpp"
#include "omni/scenario/params.hpp"

namespace omni::core {
class Node;
}

namespace omni::runtime {

struct CheckpointConfig {
  std::string file;  // "" -> no checkpoints
  int every = 50;    // steps
  bool resume = false;
};

// Reads checkpoint.file, checkpoint.every and checkpoint.resume (the validator calls it too).
CheckpointConfig load_checkpoint_config(const params::ParameterSet& p);

class Checkpointing {
 public:
  // Resumes from the file when asked: params::ConfigError naming the key if resuming needs a
  // file or the file cannot be loaded; a missing file (killed before its first checkpoint)
  // starts from zero weights, saying so.
  void configure(const core::Node& node, const CheckpointConfig& config, const control::Controller& controller,
                 control::ControllerState& state);
  // After step `next - 1` was computed: saves every `every` steps.
  void after_step(long next, const control::Controller& c, const control::ControllerState& s) {
    if (!config_.file.empty() && next % config_.every == 0) save(next, c, s);
  }
  // Resumed: the step the loaded state continues with (0 when there was no checkpoint yet:
  // zero weights are the state before step 0); -1 when not resuming.
  long resumed_next() const { return resumed_next_; }
  // At shutdown and periodically; a failure is reported, never thrown.
  void save(long next, const control::Controller& c, const control::ControllerState& s) const;

 private:
  CheckpointConfig config_;
  std::string who_;
  long resumed_next_ = -1;
};

}  // namespace omni::runtime
