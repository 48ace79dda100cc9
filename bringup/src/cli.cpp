#include "omni/bringup/cli.hpp"

namespace omni::cli {

CommandRunner g_command_runner = nullptr;

std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}

Register::Register(std::string name, std::string summary, std::function<int(const std::vector<std::string>&)> run) {
  commands().push_back({std::move(name), std::move(summary), std::move(run)});
}

Args::Args(std::string command, const std::vector<std::string>& args)
    : command_(std::move(command)), args_(args), used_(args.size(), false) {}

std::vector<std::string> Args::values(const std::string& name) {
  std::vector<std::string> out;
  const std::string flag = "--" + name, prefix = flag + "=";
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i]) continue;
    if (args_[i] == flag) {
      if (i + 1 >= args_.size()) usage_error(flag + " needs a value");
      used_[i] = used_[i + 1] = true;
      out.push_back(args_[i + 1]);
      ++i;
    } else if (args_[i].rfind(prefix, 0) == 0) {
      used_[i] = true;
      out.push_back(args_[i].substr(prefix.size()));
    }
  }
  return out;
}

std::string Args::value(const std::string& name) {
  auto v = values(name);
  return v.empty() ? std::string() : v.back();
}

bool Args::flag(const std::string& name) {
  bool found = false;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (!used_[i] && args_[i] == "--" + name) used_[i] = found = true;
  }
  return found;
}

std::vector<std::string> Args::positionals() {
  std::vector<std::string> out;
  for (size_t i = 0; i < args_.size(); ++i) {
    if (used_[i] || (args_[i].size() > 1 && args_[i][0] == '-')) continue;
    used_[i] = true;
    out.push_back(args_[i]);
  }
  return out;
}

void Args::finish() {
  for (size_t i = 0; i < args_.size(); ++i) {
    if (!used_[i]) usage_error("unknown argument '" + args_[i] + "'");
  }
}

void Args::usage_error(const std::string& message) const {
  throw UsageError{"omni " + command_ + ": " + message + " (see 'omni " + command_ + " --help')"};
}

}  // namespace omni::cli
