// What a run is computed from, as text and as a hash: every field of a resolved Scenario
// (after the params files, every override and every default), one "key=value" line each,
// sorted by key, numbers printed so that they read back to the same bits ("%.17g").
//
// Two scenarios have the same canonical text exactly when the direct runner sees the same
// numbers, however they were spelled ("1e-3" or "0.001", a default or the same value given).
// omni study reuses a journaled run only when this hash (and the binary's version) agree.
#pragma once

#include <string>

#include "omni/scenario/scenario.hpp"

namespace omni::bringup {

// "plant.torque.friction.viscous[0]=5\n...", sorted, one line per parameter.
std::string canonical_text(const sim::Scenario& s);

// The first 16 hex digits (64 bits) of the SHA-256 of canonical_text(s).
std::string parameters_hash(const sim::Scenario& s);

}  // namespace omni::bringup
