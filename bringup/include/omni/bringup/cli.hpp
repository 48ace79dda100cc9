// The `omni` command line: one executable, one sub-command per cmd_*.cpp.
//
// A sub-command declares its options on an Options (CLI11 underneath, in cli.cpp) and
// returns the function that runs once they are parsed:
//
//   Run define(Options& o) {
//     auto a = std::make_shared<std::string>();            // where the parsed values go
//     o.option("--log-dir", *a, "DIR", "where the logs go (created when missing)");
//     return [a] { ...; return kExitOk; };
//   }
//   const Register reg("name", "one-line summary", define);
//
// What every command then has: -h/--help (its options one per line), `omni help NAME`,
// "did you mean" for a mistyped option, usage errors as "omni NAME: ... (see 'omni NAME
// --help')" with exit code 2.
#pragma once

#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace CLI {
class App;
}

namespace omni::cli {

// Exit codes shared by every sub-command.
constexpr int kExitOk = 0;
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;  // bad command line or bad configuration

// Thrown on a usage error; main() prints it and exits with kExitUsage.
struct UsageError {
  std::string message;
};

// The options of one command (or of one sub-command of it, e.g. `omni bag info`).
// Option names are "--name" or "-x,--name". A value option given twice keeps the last; a
// list option takes one value per occurrence (--set a=1 --set b=2).
class Options {
 public:
  explicit Options(CLI::App& app, std::string command);

  const std::string& command() const { return command_; }  // "launch", "bag info"
  void description(const std::string& text);                // one paragraph above the options
  void footer(const std::string& text);                     // notes below them

  void option(const std::string& names, std::string& into, const std::string& value_name, const std::string& help);
  void option(const std::string& names, double& into, const std::string& value_name, const std::string& help);
  void option(const std::string& names, int& into, const std::string& value_name, const std::string& help);
  // One of `choices`; anything else is refused naming them.
  void choice(const std::string& names, std::string& into, const std::vector<std::string>& choices,
              const std::string& help);
  // An option whose value may be left out ("--clock" or "--clock 100"); given bare, `into`
  // stays "" and given() is true.
  void optional(const std::string& names, std::string& into, const std::string& value_name, const std::string& help);
  void list(const std::string& names, std::vector<std::string>& into, const std::string& value_name,
            const std::string& help);
  // A list option of two values per occurrence (--set-at 100 controller.lambda=[2,2,2]),
  // flattened into `into` in order.
  void pairs(const std::string& names, std::vector<std::string>& into, const std::string& value_names,
             const std::string& help);
  void flag(const std::string& names, bool& into, const std::string& help);
  // Positional arguments, in order of declaration.
  void positional(const std::string& name, std::string& into, const std::string& help, bool required = true);
  void positionals(const std::string& name, std::vector<std::string>& into, const std::string& help,
                   bool required = true);
  // A sub-command (`omni bag info`); Options::chosen tells which one was given.
  Options subcommand(const std::string& name, const std::string& summary);
  // Exactly one sub-command must be given.
  void require_subcommand();
  bool chosen() const;  // for an Options returned by subcommand(): was it given?
  bool given(const std::string& name) const;  // was option "--name" on the command line?

  [[noreturn]] void fail(const std::string& message) const;  // a usage error of this command

 private:
  CLI::App* app_;
  std::string command_;
};

using Run = std::function<int()>;
using Define = std::function<Run(Options&)>;

struct Command {
  std::string name;
  std::string summary;
  Define define;
};

// Every sub-command registers itself here (see cmd_*.cpp).
std::vector<Command>& commands();
struct Register {
  Register(std::string name, std::string summary, Define define);
};

// Runs `omni NAME ARGS...`: parses ARGS with NAME's options and runs it; prints help for
// -h/--help, and usage errors with a "did you mean" for a mistyped option. Exceptions
// from the command itself propagate to the caller.
int dispatch(const Command& command, const std::vector<std::string>& args);
// The help text of a command, as `omni NAME --help` prints it.
std::string help_text(const Command& command);
// The registered command named `name`, or null.
const Command* find_command(const std::string& name);
// The closest of `known` to `word` when it is close enough to be a typo, else "".
std::string closest(const std::string& word, const std::vector<std::string>& known);

// Creates `path` and its missing parents (mkdir -p); a path that exists and is not a
// folder, or cannot be made, is a usage error of `o` naming `option`.
void make_directory(const Options& o, const std::string& option, const std::string& path);
// The same for the folder that will hold file `path` ("out/run.log" -> "out").
void make_parent_directory(const Options& o, const std::string& option, const std::string& path);

// The omni executable's own dispatcher (`omni NAME ARGS...` -> exit status, errors reported
// as main() reports them), set by main() in omni_main.cpp; null in programs without it.
// omni launch runs its processes' commands through it in the forked child instead of
// exec'ing the executable again (see bringup::LaunchOptions::run_in_child).
using CommandRunner = int (*)(const std::string& name, const std::vector<std::string>& args);
extern CommandRunner g_command_runner;

}  // namespace omni::cli
