// omni: the project's single command line.
#include <cstdio>
#include <exception>
#include <string>
#include <vector>

#include "omni/bringup/build_version.hpp"
#include "omni/bringup/cli.hpp"
#include "omni/scenario/log_format.hpp"
#include "omni/scenario/params.hpp"
#if __has_include("omni/core/security.hpp")
#include "omni/core/security.hpp"
#define OMNI_WITH_SECURITY 1
#endif

namespace {
void print_help(std::FILE* to) {
  std::fprintf(to, "usage: omni COMMAND [OPTIONS] [ARGS]\n\ncommands:\n");
  for (const auto& c : omni::cli::commands()) std::fprintf(to, "  %-18s %s\n", c.name.c_str(), c.summary.c_str());
  std::fprintf(to,
               "\n  omni help COMMAND      (or omni COMMAND --help) lists the options of COMMAND\n"
               "  omni --version         prints the version of this build\n");
}

std::vector<std::string> command_names() {
  std::vector<std::string> names;
  for (const auto& c : omni::cli::commands()) names.push_back(c.name);
  return names;
}

int unknown_command(const std::string& name) {
  const std::string hint = omni::cli::closest(name, command_names());
  std::fprintf(stderr, "omni: unknown command '%s'%s\n", name.c_str(),
               hint.empty() ? "" : ("; did you mean '" + hint + "'?").c_str());
  std::fprintf(stderr, "the commands: omni help\n");
  return omni::cli::kExitUsage;
}

// One sub-command, its errors reported the same way for main() and for omni launch's
// children (omni::cli::g_command_runner).
int run_command(const std::string& name, const std::vector<std::string>& args) {
  const omni::cli::Command* c = omni::cli::find_command(name);
  if (c == nullptr) return unknown_command(name);
  try {
    return omni::cli::dispatch(*c, args);
  } catch (const omni::cli::UsageError& e) {
    std::fprintf(stderr, "%s\n", e.message.c_str());
    return omni::cli::kExitUsage;
  } catch (const omni::params::ConfigError& e) {
    std::fprintf(stderr, "omni %s: configuration error: %s\n", name.c_str(), e.what());
    return omni::cli::kExitUsage;
#ifdef OMNI_WITH_SECURITY
  } catch (const omni::core::security::SecurityError& e) {
    // A missing, expired or badly signed keystore file: named in the message.
    std::fprintf(stderr, "omni %s: DDS Security: %s\n", name.c_str(), e.what());
    return omni::cli::kExitUsage;
#endif
  } catch (const omni::scenario::LogError& e) {
    std::fprintf(stderr, "omni %s: %s\n", name.c_str(), e.what());
    return omni::cli::kExitUsage;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omni %s: error: %s\n", name.c_str(), e.what());
    return omni::cli::kExitFailure;
  }
}
}  // namespace

int main(int argc, char** argv) {
  const std::vector<std::string> args(argv + 1, argv + argc);
  if (args.empty()) {
    print_help(stderr);
    return omni::cli::kExitUsage;
  }
  const std::string& first = args[0];
  if (first == "--help" || first == "-h") {
    print_help(stdout);
    return omni::cli::kExitOk;
  }
  if (first == "--version" || first == "-V") {
    std::printf("omni %s\n", omni::bringup::build_version());
    return omni::cli::kExitOk;
  }
  if (first == "help") {
    if (args.size() == 1) {
      print_help(stdout);
      return omni::cli::kExitOk;
    }
    const omni::cli::Command* c = omni::cli::find_command(args[1]);
    if (c == nullptr) return unknown_command(args[1]);
    std::fputs(omni::cli::help_text(*c).c_str(), stdout);
    return omni::cli::kExitOk;
  }
  if (!first.empty() && first[0] == '-') {
    const std::string hint = omni::cli::closest(first, {"--help", "--version"});
    std::fprintf(stderr, "omni: unknown option '%s'%s; usage: omni COMMAND [OPTIONS] [ARGS] (see 'omni --help')\n",
                 first.c_str(), hint.empty() ? "" : ("; did you mean '" + hint + "'?").c_str());
    return omni::cli::kExitUsage;
  }
  omni::cli::g_command_runner = &run_command;
  return run_command(first, {args.begin() + 1, args.end()});
}
