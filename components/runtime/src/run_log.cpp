#include "omni/runtime/run_log.hpp"

namespace omni::runtime {

std::string log_name_for(const std::string& ns) {
  std::string name;
  for (char c : ns) name += c == '/' ? '_' : c;
  while (!name.empty() && name.front() == '_') name.erase(name.begin());
  return (name.empty() ? std::string("graph") : name) + ".log";
}

void RunLog::open(const core::Node& node) {
  if (node.options().log_dir.empty()) return;
  writer_ = std::make_unique<scenario::LogWriter>(node.options().log_dir + "/" + log_name_for(node.ns()));
}

}  // namespace omni::runtime
