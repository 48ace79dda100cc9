// The executor of a Context: one FIFO of posted tasks and deliveries, run one at a time on
// the thread in spin(), or inline on a receive thread (dispatch on receive).
#include "transport_impl.hpp"

#include <algorithm>
#include <cctype>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <thread>

namespace omni::core {
namespace detail {

// --- executor ----------------------------------------------------------------

void ContextCore::post(std::function<void()> task, bool executor_thread) {
  if (!task) return;
  {
    std::lock_guard<std::mutex> q(queue_mutex);
    if (is_shutdown) return;
    queue.push_back(QueueItem{std::move(task), {}, executor_thread});
    queue_size.store(queue.size(), std::memory_order_release);
  }
  wake_executor();  // after the unlock (see push_token_locked); end_inline wakes it otherwise
}

thread_local bool ContextCore::dispatching_inline = false;

// What a receive-thread callback queued (intra-process deliveries, posted tasks): run
// here, in order, while this thread is the dispatcher, up to the first task that must run
// on the executor thread (post_blocking); end_inline() then wakes the executor for the rest.
void ContextCore::drain_inline() {
  std::unique_lock<std::mutex> lock(queue_mutex);
  while (!is_shutdown && !queue.empty() && deferred_error == nullptr && !queue.front().executor_thread)
    if (run_front(lock)) lock.lock();
}

bool ContextCore::run_front(std::unique_lock<std::mutex>& lock) {
  QueueItem item = std::move(queue.front());
  queue.pop_front();
  queue_size.store(queue.size(), std::memory_order_release);
  if (item.task) {
    lock.unlock();
    item.task();
    return true;
  }
  if (auto sub = item.subscription.lock()) {
    if (sub->deliver_front(lock)) return true;  // lock released inside
    // `sub` may be the last reference (the user dropped the Subscription);
    // its destructor takes queue_mutex, so release it unlocked.
    lock.unlock();
    sub.reset();
    lock.lock();
  }
  return false;
}

// Callbacks' exceptions propagate out of spin(): hand this one to the executor.
void ContextCore::defer_current_exception() {
  std::lock_guard<std::mutex> q(queue_mutex);
  if (deferred_error == nullptr) deferred_error = std::current_exception();
}

void ContextCore::end_inline(std::unique_lock<std::mutex>& cb) {
  bool wake = false;
  {
    std::lock_guard<std::mutex> q(queue_mutex);
    wake = !queue.empty() || deferred_error != nullptr;
  }
  cb.unlock();
  if (wake) queue_cv.notify_one();
}

void ContextCore::shutdown() {
  {
    std::lock_guard<std::mutex> q(queue_mutex);
    is_shutdown = true;
    shutdown_flag.store(true, std::memory_order_release);
  }
  queue_cv.notify_all();
}

void ContextCore::poll_for_work(std::chrono::steady_clock::time_point deadline, bool forever) {
  if (spin_us <= 0 || queue_size.load(std::memory_order_acquire) > 0) return;
  auto until = std::chrono::steady_clock::now() + std::chrono::microseconds(spin_us);
  if (!forever && deadline < until) until = deadline;
  for (unsigned i = 0;; ++i) {
    if (queue_size.load(std::memory_order_acquire) > 0 || shutdown_flag.load(std::memory_order_acquire)) return;
    if ((i & 15u) == 15u) {
      if (std::chrono::steady_clock::now() >= until) return;
      // Let Fast DDS's receive thread (or another process) have this core: on
      // a 2-core machine a pure busy loop would delay the very sample we wait for.
      std::this_thread::yield();
    } else {
#if defined(__x86_64__) || defined(__i386__)
      __builtin_ia32_pause();
#endif
    }
  }
}

// Runs one item. Returns false on timeout or shutdown.
bool ContextCore::run_one(std::chrono::steady_clock::time_point deadline, bool forever) {
  poll_for_work(deadline, forever);
  std::unique_lock<std::mutex> lock(queue_mutex);
  for (;;) {
    auto ready = [&] { return is_shutdown || !queue.empty() || deferred_error != nullptr; };
    if (forever) {
      queue_cv.wait(lock, ready);
    } else if (!queue_cv.wait_until(lock, deadline, ready)) {
      return false;
    }
    if (deferred_error != nullptr) std::rethrow_exception(std::exchange(deferred_error, nullptr));
    if (is_shutdown) return false;
    std::unique_lock<std::mutex> cb;
    if (receive_dispatch) {
      // One callback at a time with the receive threads: callback_mutex before queue_mutex.
      lock.unlock();
      cb = std::unique_lock<std::mutex>(callback_mutex);
      lock.lock();
      if (is_shutdown) return false;
      if (queue.empty()) continue;  // a receive thread ran it meanwhile
    }
    if (run_front(lock)) return true;
    // Subscription gone (or its message dropped as overflow): not an item
    // of work; keep waiting within the same deadline.
  }
}

}  // namespace detail
}  // namespace omni::core
