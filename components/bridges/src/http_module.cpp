// RobotinoRest and RobotinoEmulator: forwarders to the HTTP module, loaded on first use
// (see http_backend.hpp for why it is a module).
#include <dlfcn.h>
#include <limits.h>
#include <unistd.h>

#include <cstdlib>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "http_backend.hpp"

namespace omni::hardware {
namespace detail {
namespace {

std::string dir_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? std::string(".") : path.substr(0, slash);
}

std::string real(const std::string& path) {
  char buf[PATH_MAX];
  return ::realpath(path.c_str(), buf) ? std::string(buf) : path;
}

// Where the module is looked for, in order: $OMNI_MODULE_DIR; next to the object that holds
// this code (the omni executable, a test, the Python extension) and in ../lib from there
// (the build tree's bin/ and lib/, an install's bin/ and lib/); the same for the running
// executable; then the dynamic linker's search path.
std::vector<std::string> candidates() {
  std::vector<std::string> dirs;
  if (const char* env = std::getenv("OMNI_MODULE_DIR"); env != nullptr && *env != '\0') dirs.emplace_back(env);
  Dl_info info{};
  if (::dladdr(reinterpret_cast<void*>(&http_module), &info) != 0 && info.dli_fname != nullptr &&
      *info.dli_fname != '\0') {
    const std::string d = dir_of(real(info.dli_fname));
    dirs.push_back(d);
    dirs.push_back(d + "/../lib");
  }
  char exe[PATH_MAX];
  const ssize_t n = ::readlink("/proc/self/exe", exe, sizeof exe - 1);
  if (n > 0) {
    const std::string d = dir_of(std::string(exe, static_cast<size_t>(n)));
    dirs.push_back(d);
    dirs.push_back(d + "/../lib");
  }
  std::vector<std::string> out;
  for (const auto& d : dirs) {
    const std::string path = real(d) + "/" + kHttpModuleFile;
    bool seen = false;
    for (const auto& o : out) seen = seen || o == path;
    if (!seen) out.push_back(path);
  }
  out.emplace_back(kHttpModuleFile);  // LD_LIBRARY_PATH, the system's directories
  return out;
}

const HttpModuleApi* load() {
  std::string tried;
  for (const auto& path : candidates()) {
    void* handle = ::dlopen(path.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* why = ::dlerror();  // names the file
      tried += "\n  " + (why ? std::string(why) : path + ": cannot load");
      continue;
    }
    using Entry = const HttpModuleApi* (*)();
    auto entry = reinterpret_cast<Entry>(::dlsym(handle, kHttpModuleEntry));
    const HttpModuleApi* api = entry ? entry() : nullptr;
    if (api == nullptr || api->abi != kHttpModuleAbi) {
      tried += "\n  " + path + ": " +
               (api == nullptr ? std::string("no ") + kHttpModuleEntry
                               : "built for interface version " + std::to_string(api->abi) + ", this program needs " +
                                     std::to_string(kHttpModuleAbi) + " (a stale build?)");
      ::dlclose(handle);
      continue;
    }
    return api;  // never unloaded: its objects may outlive any owner here
  }
  throw std::runtime_error(std::string("the Robotino HTTP module ") + kHttpModuleFile +
                           " (the REST bridge and the emulator) could not be loaded; set OMNI_MODULE_DIR to "
                           "its directory. Tried:" + tried);
}

}  // namespace

const HttpModuleApi& http_module() {
  static std::once_flag once;
  static const HttpModuleApi* api = nullptr;
  std::call_once(once, [] { api = load(); });  // a throw leaves it to be tried again
  return *api;
}

}  // namespace detail

// --- RobotinoRest -----------------------------------------------------------------

struct RobotinoRest::Impl {
  std::unique_ptr<detail::RestBackend> backend;
};

RobotinoRest::RobotinoRest(RobotinoRestConfig config)
    : impl_(std::make_unique<Impl>(Impl{std::unique_ptr<detail::RestBackend>(detail::http_module().make_rest(config))})) {}
RobotinoRest::~RobotinoRest() = default;
bool RobotinoRest::activate(std::string* error) { return impl_->backend->activate(error); }
void RobotinoRest::deactivate() { impl_->backend->deactivate(); }
PoseSample RobotinoRest::read(double time) { return impl_->backend->read(time); }
void RobotinoRest::write(const HardwareCommand& command) { impl_->backend->write(command); }
void RobotinoRest::raise_fault(Fault fault) { impl_->backend->raise_fault(fault); }
void RobotinoRest::reset_fault() { impl_->backend->reset_fault(); }
HardwareStatus RobotinoRest::status() const { return impl_->backend->status(); }
Vec3 RobotinoRest::sent_velocity() const { return impl_->backend->sent_velocity(); }

// --- RobotinoEmulator -------------------------------------------------------------

struct RobotinoEmulator::Impl {
  std::unique_ptr<detail::EmulatorBackend> backend;
};

RobotinoEmulator::RobotinoEmulator(EmulatorConfig config)
    : impl_(std::make_unique<Impl>(
          Impl{std::unique_ptr<detail::EmulatorBackend>(detail::http_module().make_emulator(config))})) {}
RobotinoEmulator::~RobotinoEmulator() = default;
bool RobotinoEmulator::start(std::string* error) { return impl_->backend->start(error); }
void RobotinoEmulator::stop() { impl_->backend->stop(); }
int RobotinoEmulator::port() const { return impl_->backend->port(); }
void RobotinoEmulator::inject(const EmulatorFault& fault) { impl_->backend->inject(fault); }
std::string RobotinoEmulator::state_json() const { return impl_->backend->state_json(); }
double RobotinoEmulator::robot_time() const { return impl_->backend->robot_time(); }
std::string RobotinoEmulator::summary() const { return impl_->backend->summary(); }

}  // namespace omni::hardware
