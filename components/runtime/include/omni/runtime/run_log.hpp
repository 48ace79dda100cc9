// The per-component run log: the 34-column layout of omni simulate and the authors' logs
// (omni/scenario/log_format.hpp), in the launch's --log-dir, named after the robot's
// namespace (/omni -> omni.log). A component adds a row per computed step and commits at the
// end of the run; an interrupted run leaves no half-written log (LogWriter's .tmp), and a
// respawned component continues that .tmp (docs/usage.md, "Supervision and state that survives").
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
  // Every row is written through to "<log>.tmp" as it comes. `continue_previous` (a
  // respawned component): the .tmp of the process before continues after its last complete
  // row, never truncated; rows for times already in it are not written again.
  void open(const core::Node& node, bool continue_previous = false);
  bool is_open() const { return writer_ != nullptr; }
  void add(const scenario::LogRow& row) {
    if (writer_ && row[scenario::col::t] > writer_->last_time()) writer_->add(row);
  }
  // "<log>.tmp" ("" when no log is kept).
  std::string tmp_path() const { return writer_ ? writer_->path() + ".tmp" : std::string(); }
  // The rows the predecessor left (0 when none) and the time of its last one (-inf: none).
  long kept_rows() const { return writer_ ? writer_->kept_rows() : 0; }
  double last_time() const { return writer_ ? writer_->last_time() : -1e308; }
  void commit() {
    if (writer_) writer_->commit();
  }
  void close() { writer_.reset(); }  // uncommitted: removes the .tmp

 private:
  std::unique_ptr<scenario::LogWriter> writer_;
};

}  // namespace omni::runtime
