#include "omni/runtime/step_input.hpp"

namespace omni::runtime {

const char* action_name(Action a) {
  switch (a) {
    case Action::Compute: return "compute";
    case Action::Republish: return "republish";
    case Action::Ignore: return "ignore";
    case Action::Drop: return "drop";
    case Action::EndOfRun: return "end_of_run";
  }
  return "?";
}

}  // namespace omni::runtime
