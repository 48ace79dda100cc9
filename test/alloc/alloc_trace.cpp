// See alloc_trace.hpp. The replaced allocation functions of the executable this file is
// linked into; they forward to glibc's __libc_* entry points (no dlsym, no recursion).
#include "alloc_trace.hpp"

#include <cxxabi.h>
#include <dlfcn.h>
#include <execinfo.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <map>
#include <new>

extern "C" {
void* __libc_malloc(std::size_t);
void* __libc_calloc(std::size_t, std::size_t);
void* __libc_realloc(void*, std::size_t);
void* __libc_memalign(std::size_t, std::size_t);
void* __libc_valloc(std::size_t);
void* __libc_pvalloc(std::size_t);
void __libc_free(void*);
}

namespace {

constexpr int kFrames = 24;
constexpr uint32_t kMaxRecords = 1u << 16;

struct Record {
  int depth;
  bool in_scope;
  void* frames[kFrames];
};

Record g_records[kMaxRecords];  // static storage: recording never allocates
std::atomic<uint32_t> g_next{0};
std::atomic<bool> g_on{false};
std::atomic<uint64_t> g_total{0};
std::atomic<uint64_t> g_scope{0};
thread_local bool t_busy = false;  // inside note(): backtrace()'s own allocations are not the program's
thread_local int t_scope = 0;

// Frame 0 of a recorded stack is note(), frame 1 the replaced function; both dropped.
constexpr int kSkip = 2;

__attribute__((noinline)) void note() {
  if (!g_on.load(std::memory_order_relaxed) || t_busy) return;
  t_busy = true;
  g_total.fetch_add(1, std::memory_order_relaxed);
  const bool scoped = t_scope > 0;
  if (scoped) g_scope.fetch_add(1, std::memory_order_relaxed);
  const uint32_t i = g_next.fetch_add(1, std::memory_order_relaxed);
  if (i < kMaxRecords) {
    Record& r = g_records[i];
    r.in_scope = scoped;
    r.depth = ::backtrace(r.frames, kFrames);
  }
  t_busy = false;
}

void* aligned(std::size_t alignment, std::size_t n) { return __libc_memalign(alignment, n ? n : 1); }

}  // namespace

// --- the replaced C allocation functions ------------------------------------------------
extern "C" {
__attribute__((noinline)) void* malloc(std::size_t n) {
  note();
  return __libc_malloc(n);
}
__attribute__((noinline)) void* calloc(std::size_t n, std::size_t size) {
  note();
  return __libc_calloc(n, size);
}
__attribute__((noinline)) void* realloc(void* p, std::size_t n) {
  note();
  return __libc_realloc(p, n);
}
void free(void* p) { __libc_free(p); }
__attribute__((noinline)) void* memalign(std::size_t alignment, std::size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
__attribute__((noinline)) void* aligned_alloc(std::size_t alignment, std::size_t n) {
  note();
  return __libc_memalign(alignment, n);
}
__attribute__((noinline)) int posix_memalign(void** out, std::size_t alignment, std::size_t n) {
  note();
  if (alignment < sizeof(void*) || (alignment & (alignment - 1)) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  *out = p;
  return 0;
}
__attribute__((noinline)) void* valloc(std::size_t n) {
  note();
  return __libc_valloc(n);
}
__attribute__((noinline)) void* pvalloc(std::size_t n) {
  note();
  return __libc_pvalloc(n);
}
}

// --- the replaced global operator new / delete --------------------------------------------
__attribute__((noinline)) void* operator new(std::size_t n) {
  note();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new[](std::size_t n) {
  note();
  if (void* p = __libc_malloc(n ? n : 1)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return __libc_malloc(n ? n : 1);
}
__attribute__((noinline)) void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  note();
  return __libc_malloc(n ? n : 1);
}
__attribute__((noinline)) void* operator new(std::size_t n, std::align_val_t a) {
  note();
  if (void* p = aligned(static_cast<std::size_t>(a), n)) return p;
  throw std::bad_alloc();
}
__attribute__((noinline)) void* operator new[](std::size_t n, std::align_val_t a) {
  note();
  if (void* p = aligned(static_cast<std::size_t>(a), n)) return p;
  throw std::bad_alloc();
}
void operator delete(void* p) noexcept { __libc_free(p); }
void operator delete[](void* p) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::align_val_t) noexcept { __libc_free(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { __libc_free(p); }

namespace omni::test::alloc {

void warm_up() {
  void* frames[kFrames];
  ::backtrace(frames, kFrames);  // loads libgcc_s and its unwind caches now
  ::backtrace(frames, kFrames);
}

void start() {
  g_on.store(false);
  g_total.store(0);
  g_scope.store(0);
  g_next.store(0);
  g_on.store(true);
}

void stop() { g_on.store(false); }

uint64_t total() { return g_total.load(); }
uint64_t in_scope() { return g_scope.load(); }
uint64_t recorded() { return std::min<uint64_t>(g_next.load(), kMaxRecords); }

Scope::Scope() { ++t_scope; }
Scope::~Scope() { --t_scope; }

void* counted_malloc(std::size_t n) { return malloc(n); }

namespace {
std::string describe(void* address) {
  Dl_info info{};
  std::string out;
  if (::dladdr(address, &info) == 0) {
    char buf[32];
    std::snprintf(buf, sizeof buf, "%p", address);
    return std::string("?? [") + buf + "]";
  }
  if (info.dli_sname != nullptr) {
    int status = 0;
    char* demangled = abi::__cxa_demangle(info.dli_sname, nullptr, nullptr, &status);
    out = status == 0 && demangled != nullptr ? demangled : info.dli_sname;
    std::free(demangled);
  } else {
    out = "??";
  }
  const char* object = info.dli_fname != nullptr ? std::strrchr(info.dli_fname, '/') : nullptr;
  object = object != nullptr ? object + 1 : (info.dli_fname != nullptr ? info.dli_fname : "?");
  char offset[64];
  // Offset into the object: `addr2line -f -C -e OBJECT OFFSET` names the line (if it has debug info).
  std::snprintf(offset, sizeof offset, "+0x%lx",
                static_cast<unsigned long>(static_cast<char*>(address) - static_cast<char*>(info.dli_fbase)));
  return out + " [" + object + offset + "]";
}
}  // namespace

std::vector<Site> sites() {
  const bool was_on = g_on.exchange(false);
  std::map<std::pair<bool, std::vector<void*>>, uint64_t> by_stack;
  const uint64_t n = recorded();
  for (uint64_t i = 0; i < n; ++i) {
    const Record& r = g_records[i];
    std::vector<void*> frames;
    // Return addresses: one byte back lands inside the calling instruction.
    for (int f = kSkip; f < r.depth; ++f) frames.push_back(static_cast<char*>(r.frames[f]) - 1);
    ++by_stack[{r.in_scope, frames}];
  }
  std::vector<Site> out;
  for (const auto& [key, count] : by_stack) {
    Site s;
    s.count = count;
    s.in_scope = key.first;
    for (void* a : key.second) s.frames.push_back(describe(a));
    out.push_back(std::move(s));
  }
  std::stable_sort(out.begin(), out.end(), [](const Site& a, const Site& b) { return a.count > b.count; });
  g_on.store(was_on);
  return out;
}

}  // namespace omni::test::alloc
