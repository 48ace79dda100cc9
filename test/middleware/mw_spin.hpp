#pragma once

#include <chrono>
#include <thread>

#include "omni/core/transport.hpp"

namespace omni::test {

// Runs the executor until `done()` or the timeout; returns done().
template <class Pred>
bool spin_until(omni::core::Context& ctx, Pred done, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done() && std::chrono::steady_clock::now() < deadline) ctx.spin_once(std::chrono::milliseconds(20));
  return done();
}

// For tests whose executor runs on a thread of its own: polls `done()` every 10 ms until it
// holds or the timeout; returns done().
template <class Pred>
bool wait_until(Pred done, std::chrono::milliseconds timeout = std::chrono::seconds(5)) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (!done() && std::chrono::steady_clock::now() < deadline) std::this_thread::sleep_for(std::chrono::milliseconds(10));
  return done();
}

// Runs whatever arrives during `d` (used to catch duplicates after the
// expected messages have been seen; never used to assert timing).
inline void spin_for(omni::core::Context& ctx, std::chrono::milliseconds d) {
  const auto deadline = std::chrono::steady_clock::now() + d;
  while (std::chrono::steady_clock::now() < deadline) ctx.spin_once(std::chrono::milliseconds(10));
}

}  // namespace omni::test
