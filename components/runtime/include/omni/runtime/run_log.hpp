// The per-component run log: the 34-column layout of omni simulate and the authors' logs
// (omni/scenario/log_format.hpp), in the launch's --log-dir, named after the robot's
// namespace (/omni -> omni.log). A component adds a row per computed step and commits at the
// end of the run; an interrupted run leaves no half-written log (LogWriter's .tmp).
#pragma once

#include <memory>
#include <string>

#include "omni/core/component.hpp"
#include "omni/scenario/log_format.hpp"

namespace omni::runtime {

// "/omni" -> "omni.log", "/fleet/r1" -> "fleet_r1.log", "" or "/" -> "graph.log".
std::string log_name_for(const std::string& ns);

class RunLog {
 public:
  // Opens the log when the node has a log directory (ContainerOptions::log_dir); else the
  // run keeps no log and add()/commit() do nothing.
  void open(const core::Node& node);
  bool is_open() const { return writer_ != nullptr; }
  void add(const scenario::LogRow& row) {
    if (writer_) writer_->add(row);
  }
  void commit() {
    if (writer_) writer_->commit();
  }
  void close() { writer_.reset(); }  // uncommitted: removes the .tmp

 private:
  std::unique_ptr<scenario::LogWriter> writer_;
};

}  // namespace omni::runtime
