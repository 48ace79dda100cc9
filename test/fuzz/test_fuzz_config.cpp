// Fuzz-style robustness of everything that reads configuration: thousands of deterministic,
// seeded mutations (mutator.hpp) of the project's real parameter, scenario and launch files.
// Every case must be either accepted or refused with a clear error: ConfigError / LaunchError
// (the CLI: exit 2) whose message names a file. No other exception, no crash (a signal, or
// a sanitizer report in a sanitizer build), no hang (a watchdog aborts a case that runs longer
// than OMNI_FUZZ_CASE_TIMEOUT seconds, naming its seed).
//
// In-process (fast): load_scenario on mutated parameter files, alone and layered over the
// paper's file; load_launch + check_launch on mutated launch files. Through the real omni
// binary: a few hundred of the same cases with `omni simulate` and `omni launch --check`, whose
// exit code must agree with the in-process verdict.
//
// Reproduce one case: OMNI_FUZZ_ONLY=<seed> ./omni_fuzz_tests --gtest_filter=...; the failing
// input is also written to the test's temporary folder. OMNI_FUZZ_SCALE multiplies the counts.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <signal.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <thread>

#include "mutator.hpp"
#include "run_child.hpp"
#include "omni/scenario/scenario.hpp"
#include "omni/scenario/params.hpp"
#ifdef OMNI_FUZZ_LAUNCH
#include "omni/bringup/launch.hpp"
#endif

using omni::fuzz::mutate;

namespace {

const std::string kSrc = OMNI_SOURCE_DIR;

double env_double(const char* name, double fallback) {
  const char* v = std::getenv(name);
  return v && *v ? std::atof(v) : fallback;
}
long cases(long n) { return std::max(1L, static_cast<long>(n * env_double("OMNI_FUZZ_SCALE", 1.0))); }
long only_seed() {
  const char* v = std::getenv("OMNI_FUZZ_ONLY");
  return v && *v ? std::atol(v) : -1;
}

std::string read_file(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw std::runtime_error("cannot read " + path);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void write_file(const std::string& path, const std::string& text) {
  std::ofstream out(path, std::ios::binary | std::ios::trunc);
  out << text;
  if (!out) throw std::runtime_error("cannot write " + path);
}

// A scratch tree mirroring the repository's layout, so that launch files' relative
// references (../config/paper_scenario.yaml) resolve: <root>/bringup/*.yaml, <root>/config/*.yaml.
struct Scratch {
  std::string root;
  explicit Scratch(const std::string& name) {
    root = ::testing::TempDir() + "omni_fuzz_" + name + "_" + std::to_string(::getpid());
    ::mkdir(root.c_str(), 0755);
    ::mkdir((root + "/bringup").c_str(), 0755);
    ::mkdir((root + "/config").c_str(), 0755);
    for (const char* f : {"paper_scenario.yaml", "robotino.yaml"})
      write_file(root + "/config/" + f, read_file(kSrc + "/config/" + f));
  }
};

// Aborts the process when one case runs too long: a hang is a failure, reported with its seed.
class Watchdog {
 public:
  Watchdog() : limit_(env_double("OMNI_FUZZ_CASE_TIMEOUT", 20.0)), thread_([this] { run(); }) {}
  ~Watchdog() {
    stop_ = true;
    thread_.join();
  }
  void begin(const std::string& label) {
    std::lock_guard<std::mutex> lock(mutex_);
    label_ = label;
    start_ = std::chrono::steady_clock::now();
    busy_ = true;
  }
  void end() {
    std::lock_guard<std::mutex> lock(mutex_);
    busy_ = false;
  }

 private:
  void run() {
    while (!stop_) {
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
      std::lock_guard<std::mutex> lock(mutex_);
      if (busy_ && std::chrono::steady_clock::now() - start_ > std::chrono::duration<double>(limit_)) {
        std::fprintf(stderr, "fuzz: HANG: case %s ran longer than %.0f s\n", label_.c_str(), limit_);
        std::fflush(stderr);
        std::abort();
      }
    }
  }
  double limit_;
  std::mutex mutex_;
  std::string label_;
  std::chrono::steady_clock::time_point start_;
  bool busy_ = false;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

enum class Verdict { Accepted, Refused };

struct Outcome {
  Verdict verdict = Verdict::Accepted;
  std::string message;
  long cost = 0;  // accepted scenarios: plant substeps of the run (what omni simulate would integrate)
};

struct Tally {
  long accepted = 0, refused = 0, failures = 0;
  void add(const Outcome& o) { (o.verdict == Verdict::Accepted ? accepted : refused)++; }
};

// Records one failing case: message, seed, mutation and the input kept for reproduction.
void report_failure(Tally& t, const std::string& label, const std::string& what, const std::string& input,
                    const std::string& problem) {
  ++t.failures;
  const std::string keep = ::testing::TempDir() + "omni_fuzz_failure_" + label + ".yaml";
  write_file(keep, input);
  ADD_FAILURE() << "case " << label << " (" << what << "): " << problem << "\n  input kept in " << keep;
}

bool names_one_of(const std::string& message, const std::vector<std::string>& files) {
  for (const auto& f : files)
    if (message.find(f) != std::string::npos) return true;
  return false;
}

// load_scenario on `files`; refused only with a ConfigError naming one of them.
Outcome scenario_case(const std::vector<std::string>& files, std::string& problem) {
  Outcome o;
  try {
    const auto s = omni::scenario::load_scenario(files);
    o.cost = s.run.steps() * static_cast<long>(s.plant.substeps);
  } catch (const omni::params::ConfigError& e) {
    o.verdict = Verdict::Refused;
    o.message = e.what();
    if (!names_one_of(o.message, files)) problem = "ConfigError names no file: " + o.message;
  } catch (const std::exception& e) {
    o.verdict = Verdict::Refused;
    o.message = e.what();
    problem = std::string("not a ConfigError (") + typeid(e).name() + "): " + e.what();
  } catch (...) {
    o.verdict = Verdict::Refused;
    problem = "threw something that is not a std::exception";
  }
  return o;
}

struct Source {
  std::string name, path;
};

std::vector<Source> parameter_sources() {
  return {{"paper_scenario", kSrc + "/config/paper_scenario.yaml"}, {"robotino", kSrc + "/config/robotino.yaml"}};
}

std::vector<Source> launch_sources() {
  std::vector<Source> out;
  for (const char* f : {"paper_container", "paper_processes", "paper_both", "paper_realtime", "sim_realtime",
                        "robot_realtime"}) {
    const std::string path = kSrc + "/bringup/" + f + ".yaml";
    if (::access(path.c_str(), R_OK) == 0) out.push_back({f, path});
  }
  return out;
}

// Seeds: per suite a disjoint range, so that OMNI_FUZZ_ONLY names one case everywhere.
constexpr std::uint64_t kParamsSeed = 1'000'000, kLayeredSeed = 2'000'000, kLaunchSeed = 3'000'000;

template <class F>
void for_cases(std::uint64_t base, long n, F&& f) {
  const long only = only_seed();
  for (long i = 0; i < n; ++i) {
    const std::uint64_t seed = base + static_cast<std::uint64_t>(i);
    if (only >= 0 && static_cast<std::uint64_t>(only) != seed) continue;
    if (std::getenv("OMNI_FUZZ_VERBOSE")) std::fprintf(stderr, "fuzz: case %llu\n", static_cast<unsigned long long>(seed));
    f(seed);
  }
}

void print_tally(const char* what, const Tally& t, double seconds) {
  std::printf("fuzz %s: %ld cases in %.2f s: %ld accepted, %ld refused with a clear error, %ld failures\n", what,
              t.accepted + t.refused, seconds, t.accepted, t.refused, t.failures);
}

double since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
}

// --- the cases, shared by the in-process tests and the binary tests ---

struct ParamsCase {
  std::string file, what, input;
  std::vector<std::string> files;  // what load_scenario / omni simulate get
};

ParamsCase make_params_case(const Scratch& s, std::uint64_t seed, bool layered) {
  const auto sources = parameter_sources();
  const Source& src = sources[seed % sources.size()];
  ParamsCase c;
  c.input = mutate(read_file(src.path), seed, c.what);
  c.what = src.name + ": " + c.what;
  c.file = s.root + "/config/case_" + std::to_string(seed) + ".yaml";
  write_file(c.file, c.input);
  c.files = layered ? std::vector<std::string>{s.root + "/config/paper_scenario.yaml", c.file}
                    : std::vector<std::string>{c.file};
  return c;
}

#ifdef OMNI_FUZZ_LAUNCH
struct LaunchCase {
  std::string file, what, input;
};

LaunchCase make_launch_case(const Scratch& s, std::uint64_t seed) {
  const auto sources = launch_sources();
  const Source& src = sources[seed % sources.size()];
  LaunchCase c;
  c.input = mutate(read_file(src.path), seed, c.what);
  c.what = src.name + ": " + c.what;
  c.file = s.root + "/bringup/case_" + std::to_string(seed) + ".yaml";
  write_file(c.file, c.input);
  return c;
}

Outcome launch_case(const std::string& file, std::string& problem) {
  Outcome o;
  try {
    const auto d = omni::bringup::load_launch(file, {});
    omni::bringup::check_launch(d);
  } catch (const omni::bringup::LaunchError& e) {
    o.verdict = Verdict::Refused;
    o.message = e.what();
    if (o.message.find(file) == std::string::npos) problem = "LaunchError does not name the launch file: " + o.message;
  } catch (const std::exception& e) {
    o.verdict = Verdict::Refused;
    o.message = e.what();
    problem = std::string("not a LaunchError (") + typeid(e).name() + "): " + e.what();
  } catch (...) {
    o.verdict = Verdict::Refused;
    problem = "threw something that is not a std::exception";
  }
  return o;
}
#endif

// Runs argv with a timeout: the exit code, or 128 + signal, or -1 on timeout (killed).
using Run = omni::test::ChildResult;
Run run_binary(const std::vector<std::string>& argv, double timeout_s, const std::string& out_file) {
  return omni::test::run_child(argv, out_file, timeout_s, /*cap_address_space=*/false);
}

// Checks a binary run against the in-process verdict.
void check_binary(Tally& t, const std::string& label, const std::string& what, const std::string& input,
                  const Outcome& expected, const Run& r, const std::vector<std::string>& files) {
  if (r.code == -1) return report_failure(t, label, what, input, "omni hung (killed after the timeout):\n" + r.output);
  if (r.code >= 128) return report_failure(t, label, what, input, "omni died of signal " + std::to_string(r.code - 128) + ":\n" + r.output);
  if (expected.verdict == Verdict::Accepted && r.code != 0)
    return report_failure(t, label, what, input, "accepted in-process, omni exited " + std::to_string(r.code) + ":\n" + r.output);
  if (expected.verdict == Verdict::Refused) {
    if (r.code != 2) return report_failure(t, label, what, input, "refused in-process, omni exited " + std::to_string(r.code) + " (expected 2):\n" + r.output);
    if (!names_one_of(r.output, files)) return report_failure(t, label, what, input, "omni's error names no file:\n" + r.output);
  }
  t.add(expected);
}

}  // namespace

TEST(FuzzConfig, MutatorIsDeterministicAndMutates) {
  const std::string paper = read_file(kSrc + "/config/paper_scenario.yaml");
  int changed = 0;
  for (std::uint64_t seed = 0; seed < 200; ++seed) {
    std::string w1, w2;
    const std::string a = mutate(paper, seed, w1), b = mutate(paper, seed, w2);
    EXPECT_EQ(a, b);
    EXPECT_EQ(w1, w2);
    changed += a != paper;
  }
  EXPECT_GT(changed, 190);  // nearly every case differs from the original (a swap may be a no-op)
  std::string w;
  EXPECT_EQ(mutate(paper, 12345, w), mutate(paper, 12345, w));  // and across calls
  // Pinned outputs: the mutation sequence must not drift silently between builds or
  // machines, or a reported seed would not reproduce.
  w.clear();
  EXPECT_EQ(mutate("a: 1\nb: [2, 3]\n", 7, w), "a: 1\n     b: [2, 3]\n");
  EXPECT_EQ(w, "indent line 1 ");
  w.clear();
  EXPECT_EQ(mutate("a: 1\nb: [2, 3]\n", 8, w), "a: 1\nb: {a: {a: {a: {a: {a: {a: {a: {a: {a: {a: 1}}}}}}}}}}\n");
  EXPECT_EQ(w, "nesting line 1 ");
}

TEST(FuzzConfig, ParameterFilesAlone) {
  Scratch s("params");
  Watchdog dog;
  Tally t;
  const auto t0 = std::chrono::steady_clock::now();
  for_cases(kParamsSeed, cases(4000), [&](std::uint64_t seed) {
    const auto c = make_params_case(s, seed, false);
    dog.begin(std::to_string(seed) + " (" + c.what + ")");
    std::string problem;
    const Outcome o = scenario_case(c.files, problem);
    dog.end();
    if (!problem.empty()) return report_failure(t, std::to_string(seed), c.what, c.input, problem);
    t.add(o);
    ::unlink(c.file.c_str());
  });
  print_tally("parameter files", t, since(t0));
  EXPECT_EQ(t.failures, 0);
  if (only_seed() < 0) {
    EXPECT_GT(t.accepted, 0);  // the mutations keep some files valid...
    EXPECT_GT(t.refused, t.accepted / 10);  // ...and break many
  }
}

TEST(FuzzConfig, ParameterFilesLayeredOverThePaper) {
  Scratch s("layered");
  Watchdog dog;
  Tally t;
  const auto t0 = std::chrono::steady_clock::now();
  for_cases(kLayeredSeed, cases(3000), [&](std::uint64_t seed) {
    const auto c = make_params_case(s, seed, true);
    dog.begin(std::to_string(seed) + " (" + c.what + ")");
    std::string problem;
    const Outcome o = scenario_case(c.files, problem);
    dog.end();
    if (!problem.empty()) return report_failure(t, std::to_string(seed), c.what, c.input, problem);
    t.add(o);
    ::unlink(c.file.c_str());
  });
  print_tally("layered parameter files", t, since(t0));
  EXPECT_EQ(t.failures, 0);
  if (only_seed() < 0) {
    EXPECT_GT(t.accepted, 0);
  }
}

#ifdef OMNI_FUZZ_LAUNCH
TEST(FuzzConfig, LaunchFilesChecked) {
  Scratch s("launch");
  Watchdog dog;
  Tally t;
  const auto t0 = std::chrono::steady_clock::now();
  for_cases(kLaunchSeed, cases(3500), [&](std::uint64_t seed) {
    const auto c = make_launch_case(s, seed);
    dog.begin(std::to_string(seed) + " (" + c.what + ")");
    std::string problem;
    const Outcome o = launch_case(c.file, problem);
    dog.end();
    if (!problem.empty()) return report_failure(t, std::to_string(seed), c.what, c.input, problem);
    t.add(o);
    ::unlink(c.file.c_str());
  });
  print_tally("launch files", t, since(t0));
  EXPECT_EQ(t.failures, 0);
  if (only_seed() < 0) {
    EXPECT_GT(t.accepted, 0);
    EXPECT_GT(t.refused, 0);
  }
}
#endif

// The real executable on the first cases of the in-process suites: same verdict, exit 0 or 2,
// the message names a file, no signal, no hang.
TEST(FuzzConfig, OmniSimulateBinary) {
  Scratch s("bin_simulate");
  Tally t;
  long skipped = 0;
  const double timeout = env_double("OMNI_FUZZ_BINARY_TIMEOUT", 60.0);
  const auto t0 = std::chrono::steady_clock::now();
  for_cases(kParamsSeed, cases(100), [&](std::uint64_t seed) {
    for (bool layered : {false, true}) {
      const std::uint64_t sd = layered ? seed - kParamsSeed + kLayeredSeed : seed;
      const auto c = make_params_case(s, sd, layered);
      std::string problem;
      const Outcome o = scenario_case(c.files, problem);
      if (!problem.empty()) {
        report_failure(t, std::to_string(sd), c.what, c.input, "in-process: " + problem);
        continue;
      }
      // An accepted run may legitimately be long (duration up to 1e7 s): only runs of at most
      // ten times the paper's (24,000 plant steps) go through the binary.
      if (o.verdict == Verdict::Accepted && o.cost > 240'000) {
        ++skipped;
        continue;
      }
      std::vector<std::string> argv = {OMNI_BIN, "simulate", "--quiet"};
      for (const auto& f : c.files) {
        argv.push_back("--scenario");
        argv.push_back(f);
      }
      check_binary(t, std::to_string(sd), c.what, c.input, o, run_binary(argv, timeout, c.file + ".out"), c.files);
      ::unlink((c.file + ".out").c_str());
    }
  });
  print_tally("omni simulate", t, since(t0));
  std::printf("fuzz omni simulate: %ld accepted long runs not started\n", skipped);
  EXPECT_EQ(t.failures, 0);
}

#ifdef OMNI_FUZZ_LAUNCH
TEST(FuzzConfig, OmniLaunchCheckBinary) {
  Scratch s("bin_launch");
  Tally t;
  const double timeout = env_double("OMNI_FUZZ_BINARY_TIMEOUT", 60.0);
  const auto t0 = std::chrono::steady_clock::now();
  for_cases(kLaunchSeed, cases(200), [&](std::uint64_t seed) {
    const auto c = make_launch_case(s, seed);
    std::string problem;
    const Outcome o = launch_case(c.file, problem);
    if (!problem.empty()) return report_failure(t, std::to_string(seed), c.what, c.input, "in-process: " + problem);
    check_binary(t, std::to_string(seed), c.what, c.input, o,
                 run_binary({OMNI_BIN, "launch", c.file, "--check"}, timeout, c.file + ".out"), {c.file});
    ::unlink((c.file + ".out").c_str());
  });
  print_tally("omni launch --check", t, since(t0));
  EXPECT_EQ(t.failures, 0);
}
#endif
