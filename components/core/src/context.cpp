// Context: the public face of the participant and its executor.
#include "transport_impl.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace omni::core {

// ---------------------------------------------------------------------------
// Context

Context::Context(const ContextOptions& options) : core_(std::make_shared<detail::ContextCore>(options)) {
  core_->ros_distro = detail::resolve_ros_distro(options.ros_distro);
}

Context::~Context() { core_->teardown(); }

namespace {
// Enforces the executor contract "one callback at a time".
struct SpinGuard {
  detail::ContextCore& core;
  explicit SpinGuard(detail::ContextCore& c) : core(c) {
    if (core.spinning.exchange(true)) throw std::logic_error("omni::core::Context: spin() called from two threads");
  }
  ~SpinGuard() {
    core.spinning.store(false);
    // Dispatch on receive: wait for a callback running on a receive thread to end; none
    // starts after this (they check `spinning` under callback_mutex).
    if (core.receive_dispatch) std::lock_guard<std::mutex> wait(core.callback_mutex);
  }
};
}  // namespace

void Context::spin() {
  SpinGuard guard(*core_);
  while (core_->run_one({}, true)) {
  }
}

bool Context::spin_once(std::chrono::nanoseconds timeout) {
  SpinGuard guard(*core_);
  return core_->run_one(std::chrono::steady_clock::now() + timeout, false);
}

void Context::post(std::function<void()> task) { core_->post(std::move(task)); }
void Context::post_blocking(std::function<void()> task) { core_->post(std::move(task), /*executor_thread=*/true); }

uint64_t Context::graph_generation() const {
  std::lock_guard<std::mutex> lk(core_->graph_mutex);
  return core_->graph_generation;
}

void Context::post_on_graph_change(uint64_t seen, std::function<void()> task) {
  if (!task) return;
  {
    std::lock_guard<std::mutex> lk(core_->graph_mutex);
    if (core_->graph_generation == seen) {
      core_->graph_waiters.push_back(std::move(task));
      return;
    }
  }
  core_->post(std::move(task));  // changed already
}
void Context::shutdown() { core_->shutdown(); }

bool Context::dispatch_on_receive() const { return core_->receive_dispatch; }

namespace detail {
size_t refused_participant_count();  // participant.cpp: the process's refused participants
}  // namespace detail
uint64_t Context::refused_participants() const { return detail::refused_participant_count(); }

bool Context::ok() const {
  std::lock_guard<std::mutex> q(core_->queue_mutex);
  return !core_->is_shutdown;
}

int Context::domain_id() const { return core_->domain_id; }
bool Context::intra_process() const { return core_->intra_process; }

size_t Context::queued() const {
  std::lock_guard<std::mutex> q(core_->queue_mutex);
  return core_->queue.size();
}

}  // namespace omni::core
