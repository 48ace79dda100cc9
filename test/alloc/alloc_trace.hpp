// Heap-allocation counting with backtraces, for the message-hop allocation test
// (alloc_hop_peer.cpp). alloc_trace.cpp replaces malloc, calloc, realloc, the aligned
// allocators and the global operator new of the executable it is linked into (they
// forward to glibc's __libc_* functions), so every heap allocation of the process is
// seen: ours, libstdc++'s, Fast DDS's and foonathan::memory's, on every thread.
//
// While a window is open (start()..stop()), each allocation is counted, and its call
// stack (execinfo backtrace(), warmed up first so it does not allocate itself) is kept
// in a preallocated buffer; report() symbolises them afterwards (outside the window).
// An allocation made inside a Scope on its thread is also counted in that scope's own
// counter (the publishing thread inside Publisher::publish()).
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

namespace omni::test::alloc {

void warm_up();  // call once before the first window (loads the unwinder)
void start();    // opens the window: counters to zero
void stop();     // closes it

uint64_t total();       // allocations in the last window, every thread
uint64_t in_scope();    // of those, made inside a Scope
uint64_t recorded();    // stacks kept (<= total; the buffer holds kMaxRecords)

// Marks the calling thread as "inside the measured call" while alive.
class Scope {
 public:
  Scope();
  ~Scope();
  Scope(const Scope&) = delete;
  Scope& operator=(const Scope&) = delete;
};

// One distinct call stack of the last window: how many allocations came from it, whether
// inside a Scope, and its frames, innermost first, as "function (object)" with C++ names
// demangled; the allocator's own frames (malloc, operator new) are left out.
struct Site {
  uint64_t count = 0;
  bool in_scope = false;
  std::vector<std::string> frames;
};
std::vector<Site> sites();  // most frequent first

// Counts an allocation the way the replaced functions do (for the counter's own test).
void* counted_malloc(std::size_t n);

}  // namespace omni::test::alloc
