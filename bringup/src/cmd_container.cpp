// omni container / omni run: component processes.
#include <cstdio>
#include <cstdlib>
#include <set>
#include <sys/stat.h>

#include "omni/bringup/cli.hpp"
#include "omni/core/component_library.hpp"
#include "omni/core/container.hpp"

namespace omni::cli {
namespace {

constexpr const char* kContainerHelp =
    "usage: omni container --component PLUGIN[:NODE][@NAMESPACE] [--component ...] --params FILE [--params FILE2 ...]\n"
    "                      [--ns /omni] [--name NAME] [--set [/NAMESPACE/]node.key=value ...] [--log-dir DIR]\n"
    "                      [--profile FASTDDS.xml] [--resume] [--load LIBRARY.so ...]\n"
    "       omni container --list-components [--load LIBRARY.so ...]\n\n"
    "Loads components into one process (one DDS participant; co-located components talk\n"
    "without serialisation), configures and activates them, and runs until they finish or\n"
    "SIGINT/SIGTERM. A component runs in --ns unless it names its own namespace\n"
    "(--component controller@/robot_3): one container can hold several robots, each in its\n"
    "namespace. --set node.key=value sets that node's key in every namespace, *.key=value\n"
    "every node's; prefixed with a namespace (/robot_3/trajectory.circle.center=[4.5,0],\n"
    "/robot_3/*.duration=30) only in that namespace. --load loads a component library (a user's\n"
    "components, docs/components.md) first; a component that is neither built in nor loaded is\n"
    "looked up in OMNI_COMPONENT_PATH's install prefixes. --list-components lists every\n"
    "component with the library that provides it. Components: %s\n";

constexpr const char* kRunHelp =
    "usage: omni run PLUGIN [--node NODE] --params FILE [...] [--ns /omni] [--set node.key=value ...]\n"
    "                [--log-dir DIR] [--profile FASTDDS.xml] [--resume] [--load LIBRARY.so ...]\n\n"
    "Runs one component in its own process. Components: %s\n";

std::string known_components() {
  std::string s;
  for (const auto& kv : core::component_registry()) s += (s.empty() ? "" : ", ") + kv.first;
  return s;
}

// omni container --list-components: built-in, --load'ed and OMNI_COMPONENT_PATH's components.
int list_components(const std::vector<std::string>& libraries) {
  try {
    for (const auto& l : libraries) core::load_component_library(l);
    for (const auto& [component, library] : core::indexed_components()) core::load_component_library(library);
  } catch (const core::ComponentLibraryError& e) {
    std::fprintf(stderr, "omni container: %s\n", e.what());
    return kExitUsage;
  }
  std::set<std::string> from_libraries;
  for (const auto& l : core::loaded_component_libraries()) {
    std::printf("%s:\n", l.path.c_str());
    for (const auto& c : l.components) {
      from_libraries.insert(c);
      std::printf("  %-18s %s\n", c.c_str(), core::find_component(c)->summary.c_str());
    }
  }
  std::printf("built in:\n");
  for (const auto& [name, info] : core::component_registry())
    if (!from_libraries.count(name)) std::printf("  %-18s %s\n", name.c_str(), info.summary.c_str());
  return kExitOk;
}

core::ContainerOptions common_options(Args& args) {
  core::ContainerOptions o;
  o.libraries = args.values("load");
  o.param_files = args.values("params");
  o.overrides = args.values("set");
  const std::string ns = args.value("ns");
  if (!ns.empty()) o.ns = ns;
  const std::string name = args.value("name");
  if (!name.empty()) o.name = name;
  o.log_dir = args.value("log-dir");
  o.profile_file = args.value("profile");
  // --resume: a restarted controller loads its last checkpoint (checkpoint.file).
  if (args.flag("resume")) o.overrides.push_back("*.checkpoint.resume=true");
  if (o.param_files.empty()) args.usage_error("--params FILE is required");
  if (!o.log_dir.empty()) {
    struct stat st;
    if (::stat(o.log_dir.c_str(), &st) != 0 || !S_ISDIR(st.st_mode))
      args.usage_error("--log-dir " + o.log_dir + " is not a directory");
  }
  return o;
}

int run_checked(Args& args, const core::ContainerOptions& o) {
  int code = kExitFailure;
  try {
    code = core::run_container(o);
  } catch (const std::invalid_argument& e) {
    args.usage_error(e.what());
  }
  // Everything of the run is done (logs committed, every DDS entity deleted, readers'
  // acknowledgements awaited): skip the static teardown of Fast DDS's factory, which
  // sleeps about 100 ms on its way out.
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(code);
}

int container(const std::vector<std::string>& argv) {
  Args args("container", argv);
  if (args.flag("help")) { std::printf(kContainerHelp, known_components().c_str()); return kExitOk; }
  if (args.flag("list-components")) {
    const auto libraries = args.values("load");
    args.finish();
    return list_components(libraries);
  }
  core::ContainerOptions o = common_options(args);
  for (const auto& c : args.values("component")) {
    // PLUGIN[:NODE][@NAMESPACE]
    const auto at = c.find('@');
    const std::string what = c.substr(0, at);
    const std::string ns = at == std::string::npos ? "" : c.substr(at + 1);
    if (at != std::string::npos && ns.empty())
      args.usage_error("--component " + c + ": expected PLUGIN[:NODE][@NAMESPACE], the namespace is empty");
    const auto colon = what.find(':');
    o.components.push_back({what.substr(0, colon), colon == std::string::npos ? "" : what.substr(colon + 1), ns});
  }
  args.finish();
  if (o.components.empty()) args.usage_error("at least one --component is required");
  return run_checked(args, o);
}

int run(const std::vector<std::string>& argv) {
  Args args("run", argv);
  if (args.flag("help")) { std::printf(kRunHelp, known_components().c_str()); return kExitOk; }
  core::ContainerOptions o = common_options(args);
  const std::string node = args.value("node");
  const auto pos = args.positionals();
  args.finish();
  if (pos.size() != 1) args.usage_error("expected exactly one component name");
  o.components.push_back({pos[0], node, ""});
  if (o.name == "omni_container") o.name = "omni_" + pos[0];
  return run_checked(args, o);
}

const Register reg_container("container", "run several components in one process (intra-process hops)", container);
const Register reg_run("run", "run one component in its own process", run);

}  // namespace
}  // namespace omni::cli
