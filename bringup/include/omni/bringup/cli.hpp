// The `omni` command line: one executable, one function per sub-command.
#pragma once

#include <functional>
#include <string>
#include <vector>

namespace omni::cli {

// Exit codes shared by every sub-command.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;  // bad command line or bad configuration

struct Command {
  std::string name;
  std::string summary;
  std::function<int(const std::vector<std::string>& args)> run;
};

// Every sub-command registers itself here (see cmd_*.cpp).
std::vector<Command>& commands();

// The omni executable's own dispatcher (`omni NAME ARGS...` -> exit status, errors reported
// as main() reports them), set by main() in omni_main.cpp; null in programs without it.
// omni launch runs its processes' commands through it in the forked child instead of
// exec'ing the executable again (see bringup::LaunchOptions::run_in_child).
using CommandRunner = int (*)(const std::string& name, const std::vector<std::string>& args);
extern CommandRunner g_command_runner;
struct Register {
  Register(std::string name, std::string summary, std::function<int(const std::vector<std::string>&)> run);
};

// Tiny argument reader: --flag VALUE, --flag=VALUE, --switch, and positionals.
class Args {
 public:
  Args(std::string command, const std::vector<std::string>& args);
  // Returns the value of --name (last one wins), or "" if absent.
  std::string value(const std::string& name);
  std::vector<std::string> values(const std::string& name);  // all occurrences
  bool flag(const std::string& name);
  std::vector<std::string> positionals();
  // After all value()/flag() calls: anything left that starts with "--" is unknown.
  void finish();
  [[noreturn]] void usage_error(const std::string& message) const;

 private:
  std::string command_;
  std::vector<std::string> args_;
  std::vector<bool> used_;
};

// Thrown by Args on a usage error; main() prints it and exits with kExitUsage.
struct UsageError {
  std::string message;
};

}  // namespace omni::cli
