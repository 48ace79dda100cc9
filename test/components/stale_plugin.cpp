// A component library stamped with another omni version (written by hand here; omni_add_component
// writes the stamp of the omni it builds against): the loader must refuse it.
#include <omni/core/component.hpp>

extern "C" __attribute__((visibility("default"))) const char omni_component_abi[] = "omni 0.0.0";

namespace {
class Stale final : public omni::core::Component {
 public:
  void on_configure(omni::core::Node&) override {}
};
}  // namespace

OMNI_REGISTER_COMPONENT(Stale, "test_stale", "test_stale", "built against another version (a test)", nullptr);
