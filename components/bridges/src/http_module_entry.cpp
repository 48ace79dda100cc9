// The entry point of libomni_robotino_http.so (see http_backend.hpp).
#include "http_backend.hpp"

namespace {
const omni::hardware::detail::HttpModuleApi kApi{omni::hardware::detail::kHttpModuleAbi,
                                                 &omni::hardware::detail::make_rest_http,
                                                 &omni::hardware::detail::make_emulator_http};
}  // namespace

extern "C" __attribute__((visibility("default"))) const omni::hardware::detail::HttpModuleApi*
omni_robotino_http_module() {
  return &kApi;
}
