// Component libraries loaded by path (component_library.hpp).
#include "omni/core/component_library.hpp"

#include <dirent.h>
#include <dlfcn.h>
#include <limits.h>
#include <stdlib.h>

#include <algorithm>
#include <cstdlib>
#include <fstream>
#include <map>
#include <mutex>
#include <sstream>

#include "omni/core/component.hpp"

#ifndef OMNI_VERSION
#error "OMNI_VERSION must be defined (components/core/CMakeLists.txt)"
#endif

namespace omni::core {
namespace {

std::mutex& library_mutex() {
  static std::mutex m;
  return m;
}

std::vector<ComponentLibrary>& libraries() {
  static std::vector<ComponentLibrary> l;
  return l;
}

std::map<std::string, size_t>& by_real_path() {
  static std::map<std::string, size_t> m;
  return m;
}

std::string real_path(const std::string& path) {
  char buf[PATH_MAX];
  return ::realpath(path.c_str(), buf) != nullptr ? std::string(buf) : path;
}

std::string owner_of(const std::string& component) {
  for (const auto& l : libraries())
    if (std::find(l.components.begin(), l.components.end(), component) != l.components.end()) return l.path;
  return "";
}

}  // namespace

const char* component_abi_stamp() { return "omni " OMNI_VERSION; }

const ComponentLibrary& load_component_library(const std::string& path) {
  std::lock_guard<std::mutex> lock(library_mutex());
  const std::string real = real_path(path);
  if (auto it = by_real_path().find(real); it != by_real_path().end()) return libraries()[it->second];
  if (path.find('/') == std::string::npos)  // dlopen would search the library path instead
    throw ComponentLibraryError(path + ": a component library is named by its path (./" + path + ")");
  detail::RegistrationScope scope;
  detail::registration_scope() = &scope;
  void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
  detail::registration_scope() = nullptr;
  if (handle == nullptr) {
    const char* e = ::dlerror();
    throw ComponentLibraryError(path + ": cannot load the component library: " + (e ? e : "unknown error"));
  }
  const auto undo = [&] {
    for (const auto& name : scope.registered) component_registry().erase(name);
    // Not dlclose'd: the registrars' std::function targets may still be referenced.
  };
  const auto* stamp = static_cast<const char*>(::dlsym(handle, "omni_component_abi"));
  if (stamp == nullptr) {
    undo();
    throw ComponentLibraryError(path + ": no symbol omni_component_abi: not a component library (build it with "
                                "omni_add_component, docs/components.md)");
  }
  if (std::string(stamp) != component_abi_stamp()) {
    undo();
    throw ComponentLibraryError(path + ": symbol omni_component_abi says it was built against " + stamp + ", and this is " +
                                component_abi_stamp() + ": rebuild it against this version");
  }
  if (!scope.duplicates.empty()) {
    undo();
    const std::string& name = scope.duplicates.front();
    const std::string owner = owner_of(name);
    throw ComponentLibraryError(path + ": registers component '" + name + "' (OMNI_REGISTER_COMPONENT), a name " +
                                (owner.empty() ? std::string("of a built-in component") : "that " + owner + " registered") +
                                ": choose another");
  }
  if (scope.registered.empty()) {
    undo();
    throw ComponentLibraryError(path + ": registers no component (no OMNI_REGISTER_COMPONENT in it)");
  }
  by_real_path()[real] = libraries().size();
  libraries().push_back({path, scope.registered});
  return libraries().back();
}

const std::vector<ComponentLibrary>& loaded_component_libraries() { return libraries(); }

std::vector<std::pair<std::string, std::string>> indexed_components() {
  std::vector<std::pair<std::string, std::string>> out;
  const char* env = std::getenv("OMNI_COMPONENT_PATH");
  if (env == nullptr) return out;
  std::stringstream prefixes(env);
  std::string prefix;
  while (std::getline(prefixes, prefix, ':')) {
    if (prefix.empty()) continue;
    const std::string dir = prefix + "/share/omni/components";
    DIR* d = ::opendir(dir.c_str());
    if (d == nullptr) continue;  // a prefix without component libraries
    std::vector<std::string> files;
    while (const dirent* e = ::readdir(d))
      if (e->d_name[0] != '.') files.push_back(e->d_name);
    ::closedir(d);
    std::sort(files.begin(), files.end());
    for (const auto& f : files) {
      const std::string file = dir + "/" + f;
      std::ifstream in(file);
      std::string line;
      int n = 0;
      while (std::getline(in, line)) {
        ++n;
        if (line.empty() || line[0] == '#') continue;
        std::istringstream fields(line);
        std::string component, library, extra;
        if (!(fields >> component >> library) || (fields >> extra) || library.empty() || library[0] == '/')
          throw ComponentLibraryError(file + ":" + std::to_string(n) +
                                      ": expected \"COMPONENT RELATIVE/PATH/TO/LIBRARY.so\" (OMNI_COMPONENT_PATH index)");
        const bool taken = std::any_of(out.begin(), out.end(), [&](const auto& e) { return e.first == component; });
        if (!taken) out.emplace_back(component, prefix + "/" + library);
      }
    }
  }
  return out;
}

bool load_indexed_component(const std::string& plugin) {
  if (find_component(plugin) != nullptr) return true;
  for (const auto& [component, library] : indexed_components())
    if (component == plugin) {
      load_component_library(library);
      if (find_component(plugin) == nullptr)
        throw ComponentLibraryError(library + ": OMNI_COMPONENT_PATH's index names component '" + plugin +
                                    "' in it, and it does not register that name");
      return true;
    }
  return false;
}

}  // namespace omni::core
