#include "omni/runtime/checkpointing.hpp"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>

#include "omni/core/component.hpp"
#include "omni/scenario/checkpoint.hpp"

namespace omni::runtime {

CheckpointConfig load_checkpoint_config(const params::ParameterSet& p) {
  CheckpointConfig c;
  c.file = p.get_string("checkpoint.file", {}, "");
  c.every = p.get_int("checkpoint.every", params::Range::closed(1, 1000000), 50);
  c.resume = p.get_bool("checkpoint.resume", false);
  struct stat st {};
  if (!c.file.empty() && ::stat(c.file.c_str(), &st) == 0 && !S_ISREG(st.st_mode))
    throw params::ConfigError(p.origin("checkpoint.file"), p.node_name() + ".checkpoint.file",
                              "'" + c.file + "' is " + (S_ISDIR(st.st_mode) ? "a directory" : S_ISFIFO(st.st_mode) ? "a FIFO" : "not a regular file") +
                                  ", not a checkpoint file");
  if (c.resume && c.file.empty())
    throw params::ConfigError(p.origin("checkpoint.resume"), p.node_name() + ".checkpoint.resume",
                              "resuming needs checkpoint.file");
  return c;
}

void Checkpointing::configure(const core::Node& node, const CheckpointConfig& config,
                              const control::Controller& controller, control::ControllerState& state) {
  config_ = config;
  who_ = node.fully_qualified_name();
  if (!config_.resume) return;
  if (::access(config_.file.c_str(), F_OK) != 0) {
    std::fprintf(stderr, "%s: no checkpoint %s yet: starting from zero weights\n", who_.c_str(), config_.file.c_str());
    resumed_next_ = 0;
    return;
  }
  try {
    const auto k = scenario::checkpoint::load_controller(config_.file, controller, state);
    resumed_next_ = static_cast<long>(k);
    std::fprintf(stderr, "%s: resumed from %s (saved at step %llu)\n", who_.c_str(), config_.file.c_str(),
                 static_cast<unsigned long long>(k));
  } catch (const scenario::checkpoint::CheckpointError& e) {
    throw params::ConfigError(config_.file, node.name() + ".checkpoint.resume", std::string("cannot resume: ") + e.what());
  }
}

void Checkpointing::save(long next, const control::Controller& c, const control::ControllerState& s) const {
  if (config_.file.empty() || next == 0) return;
  try {
    scenario::checkpoint::save_controller(config_.file, c, s, static_cast<uint64_t>(next));
  } catch (const scenario::checkpoint::CheckpointError& e) {
    std::fprintf(stderr, "%s: checkpoint not saved: %s\n", who_.c_str(), e.what());
  }
}

}  // namespace omni::runtime
