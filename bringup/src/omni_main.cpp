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
void print_help() {
  std::printf("usage: omni COMMAND [ARGS...]\n\ncommands:\n");
  for (const auto& c : omni::cli::commands()) std::printf("  %-18s %s\n", c.name.c_str(), c.summary.c_str());
  std::printf("\n'omni COMMAND --help' describes one command; 'omni --version' prints the build's version.\n");
}

// One sub-command, its errors reported the same way for main() and for omni launch's
// children (omni::cli::g_command_runner).
int run_command(const std::string& name, const std::vector<std::string>& args) {
  for (const auto& c : omni::cli::commands()) {
    if (c.name != name) continue;
    try {
      return c.run(args);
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
  std::fprintf(stderr, "omni: unknown command '%s'\n\n", name.c_str());
  print_help();
  return omni::cli::kExitUsage;
}
}  // namespace

int main(int argc, char** argv) {
  if (argc < 2 || std::string(argv[1]) == "--help" || std::string(argv[1]) == "-h" ||
      std::string(argv[1]) == "help") {
    print_help();
    return argc < 2 ? omni::cli::kExitUsage : omni::cli::kExitOk;
  }
  if (std::string(argv[1]) == "--version") {
    std::printf("omni %s\n", omni::bringup::build_version());
    return omni::cli::kExitOk;
  }
  omni::cli::g_command_runner = &run_command;
  return run_command(argv[1], std::vector<std::string>(argv + 2, argv + argc));
}
