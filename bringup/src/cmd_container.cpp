// omni container / omni run: component processes.
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>

#include "omni/bringup/cli.hpp"
#include "omni/core/component_library.hpp"
#include "omni/core/container.hpp"

namespace omni::cli {
namespace {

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

struct ProcessArgs {
  std::vector<std::string> params, overrides, components, positional, libraries, set_at;
  std::string ns, name, log_dir, profile, node;
  bool resume = false, list = false;
};

// The options omni container and omni run share.
void common_options(Options& o, ProcessArgs& a) {
  o.list("--params", a.params, "FILE", "parameter file (ROS 2 params layout), required");
  o.option("--ns", a.ns, "NAMESPACE", "namespace of the components (default /omni)");
  o.option("--name", a.name, "NAME", "the process's node name on the DDS graph");
  o.list("--set", a.overrides, "[/NS/]NODE.KEY=VALUE", "override one parameter (NODE or * for every node)");
  o.pairs("--set-at", a.set_at, "STEP [/NS/]NODE.KEY=VALUE",
          "change a run-time parameter at the start of control step STEP, as set_parameters would");
  o.option("--log-dir", a.log_dir, "DIR", "the controller writes <namespace>.log here (created when missing)");
  o.option("--profile", a.profile, "FASTDDS.xml", "Fast DDS XML profiles (default: $OMNI_FASTDDS_PROFILE)");
  o.flag("--resume", a.resume, "a restarted controller loads its last checkpoint (checkpoint.file)");
  o.list("--load", a.libraries, "LIBRARY.so", "load a component library first (a user's components, docs/components.md)");
}

core::ContainerOptions container_options(const Options& o, const ProcessArgs& a) {
  core::ContainerOptions c;
  c.libraries = a.libraries;
  c.param_files = a.params;
  c.overrides = a.overrides;
  if (!a.ns.empty()) c.ns = a.ns;
  if (!a.name.empty()) c.name = a.name;
  c.log_dir = a.log_dir;
  c.profile_file = a.profile;
  if (a.resume) c.overrides.push_back("*.checkpoint.resume=true");
  for (size_t i = 0; i + 1 < a.set_at.size(); i += 2) {
    char* end = nullptr;
    const long step = std::strtol(a.set_at[i].c_str(), &end, 10);
    if (a.set_at[i].empty() || *end != '\0' || step < 0)
      o.fail("--set-at " + a.set_at[i] + ": the step is a whole number >= 0");
    c.set_at.emplace_back(step, a.set_at[i + 1]);
  }
  if (c.param_files.empty()) o.fail("--params FILE is required");
  make_directory(o, "--log-dir", c.log_dir);
  return c;
}

int run_checked(const Options& o, const core::ContainerOptions& c) {
  int code = kExitFailure;
  try {
    code = core::run_container(c);
  } catch (const std::invalid_argument& e) {
    o.fail(e.what());
  }
  // Everything of the run is done (logs committed, every DDS entity deleted, readers'
  // acknowledgements awaited): skip the static teardown of Fast DDS's factory, which
  // sleeps about 100 ms on its way out.
  std::fflush(stdout);
  std::fflush(stderr);
  std::_Exit(code);
}

Run define_container(Options& o) {
  auto a = std::make_shared<ProcessArgs>();
  o.description("Loads components into one process (one DDS participant; co-located components talk without "
                "serialisation), configures and activates them, and runs until they finish or SIGINT/SIGTERM.");
  o.list("--component", a->components, "PLUGIN[:NODE][@NS]",
         "a component to load, in --ns unless it names its own namespace (controller@/robot_3)");
  common_options(o, *a);
  o.flag("--list-components", a->list, "list every component with the library that provides it, and exit");
  o.footer("--set node.key=value sets that node's key in every namespace, *.key=value every node's; prefixed "
           "with a namespace (/robot_3/trajectory.circle.center=[4.5,0], /robot_3/*.duration=30) only in that "
           "namespace. A component that is neither built in nor loaded is looked up in OMNI_COMPONENT_PATH's "
           "install prefixes. Built-in components: " + known_components() + ".");
  return [o, a] {
    if (a->list) return list_components(a->libraries);
    core::ContainerOptions c = container_options(o, *a);
    for (const auto& spec : a->components) {
      // PLUGIN[:NODE][@NAMESPACE]
      const auto at = spec.find('@');
      const std::string what = spec.substr(0, at);
      const std::string ns = at == std::string::npos ? "" : spec.substr(at + 1);
      if (at != std::string::npos && ns.empty())
        o.fail("--component " + spec + ": expected PLUGIN[:NODE][@NAMESPACE], the namespace is empty");
      const auto colon = what.find(':');
      c.components.push_back({what.substr(0, colon), colon == std::string::npos ? "" : what.substr(colon + 1), ns});
    }
    if (c.components.empty()) o.fail("at least one --component is required");
    return run_checked(o, c);
  };
}

Run define_run(Options& o) {
  auto a = std::make_shared<ProcessArgs>();
  o.description("Runs one component in its own process; it says which peers it waits for before its first step.");
  o.positionals("PLUGIN", a->positional, "the component: " + known_components());
  o.option("--node", a->node, "NODE", "its node name (default: the plugin's)");
  common_options(o, *a);
  return [o, a] {
    core::ContainerOptions c = container_options(o, *a);
    if (a->positional.size() != 1) o.fail("expected exactly one component name");
    c.components.push_back({a->positional[0], a->node, ""});
    if (c.name == "omni_container") c.name = "omni_" + a->positional[0];
    return run_checked(o, c);
  };
}

const Register reg_container("container", "run several components in one process (intra-process hops)", define_container);
const Register reg_run("run", "run one component in its own process", define_run);

}  // namespace
}  // namespace omni::cli
