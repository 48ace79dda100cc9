// A component library that registers a name a built-in component has ("controller"): the
// loader must refuse it, naming the file and the component.
#include <omni/core/component.hpp>

namespace {
class Impostor final : public omni::core::Component {
 public:
  void on_configure(omni::core::Node&) override {}
};
}  // namespace

OMNI_REGISTER_COMPONENT(Impostor, "controller", "controller", "registers a name that is taken (a test)", nullptr);
