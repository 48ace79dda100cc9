#include "omni/runtime/run_log.hpp"

#include <cstdio>

namespace omni::runtime {

std::string log_name_for(const std::string& ns) {
  std::string name;
  for (char c : ns) name += c == '/' ? '_' : c;
  while (!name.empty() && name.front() == '_') name.erase(name.begin());
  return (name.empty() ? std::string("graph") : name) + ".log";
}

void RunLog::open(const core::Node& node, bool continue_previous) {
  if (node.options().log_dir.empty()) return;
  writer_ = std::make_unique<scenario::LogWriter>(node.options().log_dir + "/" + log_name_for(node.ns()),
                                                  continue_previous ? scenario::LogOpen::Continue
                                                                    : scenario::LogOpen::Stream);
  if (writer_->kept_rows() > 0)
    std::fprintf(stderr, "%s: continuing the log %s after its %ld rows (last t = %.17g)\n",
                 node.fully_qualified_name().c_str(), writer_->path().c_str(), writer_->kept_rows(), writer_->last_time());
}

}  // namespace omni::runtime
