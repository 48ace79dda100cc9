// Component libraries: shared libraries of components built outside this tree (CMake:
// find_package(omni) and omni_add_component(), docs/components.md), loaded by path at run
// time, as rclcpp_components loads a node's library. A library's components register, when
// it is loaded, in the one registry of the process (libomni_middleware.so), beside the
// built-in ones.
//
// Three ways name a library: `omni container --load PATH`, a launch file's `library:` key,
// and OMNI_COMPONENT_PATH, a colon-separated list of install prefixes (like
// AMENT_PREFIX_PATH): each prefix's share/omni/components/ holds one index file per library
// (omni_add_component installs it), each line "COMPONENT RELATIVE/PATH/TO/LIBRARY.so".
#pragma once

#include <stdexcept>
#include <string>
#include <utility>
#include <vector>

namespace omni::core {

// The stamp every component library carries (the exported C symbol `omni_component_abi`,
// written by omni_add_component): the omni version it was built against. A library built
// against another version is refused: the layouts of the classes it shares with the process
// may differ.
const char* component_abi_stamp();

class ComponentLibraryError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct ComponentLibrary {
  std::string path;                     // as given
  std::vector<std::string> components;  // the plugin names it registered
};

// Loads the library at `path` once (a second call for the same file returns the first
// result). Throws ComponentLibraryError, naming the file and the symbol, when dlopen cannot
// load it (dlerror names the symbol it misses), when it has no `omni_component_abi` (not a
// component library), when that stamp names another version, or when it registers a
// component name that is already registered (the library's registrations are then undone).
const ComponentLibrary& load_component_library(const std::string& path);

// The libraries loaded so far, in load order.
const std::vector<ComponentLibrary>& loaded_component_libraries();

// OMNI_COMPONENT_PATH's index entries: {component, absolute library path}, in path order
// (a component indexed twice: the first prefix wins). A malformed index line throws
// ComponentLibraryError naming the file and the line.
std::vector<std::pair<std::string, std::string>> indexed_components();

// When `plugin` is not registered: loads the library OMNI_COMPONENT_PATH indexes it under.
// Returns false when no index names it.
bool load_indexed_component(const std::string& plugin);

}  // namespace omni::core
