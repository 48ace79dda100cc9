// Controller checkpoints (components/scenario/include/omni/scenario/checkpoint.hpp): bit-exact round trip,
// refusal of truncated, bit-flipped and mismatched files, atomic save.
#include <gtest/gtest.h>

#include <dirent.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <limits>
#include <random>

#include "omni/scenario/checkpoint.hpp"
#include "omni/scenario/scenario.hpp"

using namespace omni;
namespace ck = omni::scenario::checkpoint;

namespace {
const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";

std::string temp_dir(const std::string& name) {
  std::string dir = ::testing::TempDir() + "omni_ckpt_" + name + "_" + std::to_string(::getpid());
  ::mkdir(dir.c_str(), 0755);
  return dir;
}

std::string read_all(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

void write_all(const std::string& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary | std::ios::trunc) << bytes;
}

std::vector<std::string> list_dir(const std::string& dir) {
  std::vector<std::string> names;
  if (DIR* d = ::opendir(dir.c_str())) {
    while (const dirent* e = ::readdir(d))
      if (std::strcmp(e->d_name, ".") != 0 && std::strcmp(e->d_name, "..") != 0) names.push_back(e->d_name);
    ::closedir(d);
  }
  return names;
}

control::Controller paper_controller(const std::vector<std::string>& overrides = {}) {
  return control::Controller(scenario::load_scenario({kPaper}, overrides).controller);
}

// A learnt state with awkward doubles: subnormals, -0, NaN with payload, infinities, extremes.
control::ControllerState awkward_state(const control::Controller& c, unsigned seed) {
  std::mt19937_64 rng(seed);
  control::ControllerState s;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < c.networks[i].neurons; ++j) {
      std::uint64_t bits = rng();
      std::memcpy(&s.weights[i][j], &bits, sizeof bits);
    }
  s.weights[0][0] = -0.0;
  s.weights[0][1] = std::numeric_limits<double>::denorm_min();
  s.weights[1][0] = std::numeric_limits<double>::quiet_NaN();
  s.weights[1][1] = -std::numeric_limits<double>::infinity();
  s.weights[2][0] = std::numeric_limits<double>::max();
  s.weights[2][1] = 0.1;
  s.filter_output = model::Vec3(1.0 / 3, -2e-300, 7.0);
  s.integral = model::Vec3(-0.5, 1e300, std::nextafter(1.0, 2.0));
  return s;
}

bool same_bits(double a, double b) { return std::memcmp(&a, &b, sizeof a) == 0; }

void expect_bit_exact(const control::ControllerState& a, const control::ControllerState& b, int neurons) {
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < neurons; ++j) EXPECT_TRUE(same_bits(a.weights[i][j], b.weights[i][j])) << i << "," << j;
  for (int k = 0; k < 3; ++k) {
    EXPECT_TRUE(same_bits(a.filter_output(k), b.filter_output(k))) << k;
    EXPECT_TRUE(same_bits(a.integral(k), b.integral(k))) << k;
  }
}

// The message of the CheckpointError `f` throws (fails the test if it does not throw one).
template <class F>
std::string refusal(F&& f) {
  try {
    f();
  } catch (const ck::CheckpointError& e) {
    return e.what();
  }
  ADD_FAILURE() << "no CheckpointError";
  return "";
}
}  // namespace

TEST(Checkpoint, RoundTripIsBitExact) {
  const auto c = paper_controller();
  const std::string path = temp_dir("roundtrip") + "/controller.ckpt";
  for (unsigned seed = 1; seed <= 20; ++seed) {
    const auto state = awkward_state(c, seed);
    ck::save_controller(path, c, state, 1000003ull * seed);
    control::ControllerState back;
    EXPECT_EQ(ck::load_controller(path, c, back), 1000003ull * seed);
    expect_bit_exact(state, back, 7);
  }
  // The file is exactly what encode() produces, and decode() inverts it.
  ck::Checkpoint d{ck::shape_of(c), awkward_state(c, 99), 42};
  ck::save(path, d);
  EXPECT_EQ(read_all(path), ck::encode(d));
  const auto back = ck::decode(read_all(path), path);
  EXPECT_EQ(back.step, 42u);
  EXPECT_EQ(back.shape.neurons, d.shape.neurons);
  expect_bit_exact(d.state, back.state, 7);
}

TEST(Checkpoint, RealLearntWeightsResumeTheSameTrajectory) {
  // Weights learnt over 100 steps, saved and loaded, drive the next steps identically.
  const auto c = paper_controller();
  control::ControllerState state;
  trajectory::ReferencePoint ref;
  observer::Estimate est;
  for (int k = 0; k < 100; ++k) {
    ref.q = model::Vec3(0.5 * std::cos(0.1 * k), -0.5 * std::sin(0.1 * k), 0.1 * k);
    est.q = ref.q + model::Vec3(0.01, -0.02, 0.3 * std::sin(0.05 * k));
    control::step(c, state, ref, est, 0.1);
  }
  const std::string path = temp_dir("resume") + "/w.ckpt";
  ck::save_controller(path, c, state, 100);
  control::ControllerState resumed;
  ASSERT_EQ(ck::load_controller(path, c, resumed), 100u);
  for (int k = 100; k < 110; ++k) {
    ref.q = model::Vec3(0.5 * std::cos(0.1 * k), -0.5 * std::sin(0.1 * k), 0.1 * k);
    const auto a = control::step(c, state, ref, est, 0.1);
    const auto b = control::step(c, resumed, ref, est, 0.1);
    for (int i = 0; i < 3; ++i) EXPECT_TRUE(same_bits(a.torque(i), b.torque(i)));
  }
  expect_bit_exact(state, resumed, 7);
  EXPECT_GT(state.weights[2][3] * state.weights[2][3], 0.0);  // really learnt something
}

TEST(Checkpoint, TruncatedAtEveryLengthIsRefused) {
  const auto c = paper_controller();
  const std::string dir = temp_dir("truncated");
  const std::string good = ck::encode({ck::shape_of(c), awkward_state(c, 3), 7});
  const std::string path = dir + "/t.ckpt";
  for (std::size_t len = 0; len < good.size(); ++len) {
    // Every length through decode() (what load() runs on the bytes), every 16th through a file.
    std::string msg;
    if (len % 16 == 0) {
      write_all(path, good.substr(0, len));
      msg = refusal([&] { ck::load(path, ck::shape_of(c)); });
    } else {
      msg = refusal([&] { ck::decode(good.substr(0, len), path); });
    }
    EXPECT_NE(msg.find(path), std::string::npos) << msg;
    EXPECT_TRUE(msg.find("too short") != std::string::npos || msg.find("truncated") != std::string::npos) << len << ": " << msg;
  }
  write_all(path, good + "x");
  EXPECT_NE(refusal([&] { ck::load(path, ck::shape_of(c)); }).find("trailing data"), std::string::npos);
  write_all(path, good);
  EXPECT_NO_THROW(ck::load(path, ck::shape_of(c)));
}

TEST(Checkpoint, EverySingleBitFlipIsRefused) {
  // A small file: one neuron per network.
  const auto c = paper_controller({"controller.rbf.layout=even", "controller.rbf.neurons=1"});
  ASSERT_EQ(c.networks[0].neurons, 1);
  const std::string good = ck::encode({ck::shape_of(c), awkward_state(c, 5), 12345});
  ASSERT_LT(good.size(), 200u);
  const std::string path = temp_dir("bitflip") + "/b.ckpt";
  for (std::size_t byte = 0; byte < good.size(); ++byte)
    for (int bit = 0; bit < 8; ++bit) {
      std::string bad = good;
      bad[byte] = static_cast<char>(bad[byte] ^ (1 << bit));
      std::string msg;
      if (bit == static_cast<int>(byte % 8)) {  // one bit per byte through a real file
        write_all(path, bad);
        msg = refusal([&] { ck::load(path, ck::shape_of(c)); });
      } else {
        msg = refusal([&] { ck::decode(bad, path); });
      }
      EXPECT_NE(msg.find(path), std::string::npos) << byte << "." << bit << ": " << msg;
    }
  // Flips inside the payload are caught by the checksum, and the message says so.
  std::string bad = good;
  bad[20] ^= 0x10;
  write_all(path, bad);
  EXPECT_NE(refusal([&] { ck::load(path, ck::shape_of(c)); }).find("checksum mismatch"), std::string::npos);
  bad = good;
  bad[0] = 'X';
  write_all(path, bad);
  EXPECT_NE(refusal([&] { ck::load(path, ck::shape_of(c)); }).find("bad magic"), std::string::npos);
}

TEST(Checkpoint, WrongShapeIsRefusedNamingTheShapes) {
  const auto c7 = paper_controller();
  const std::string path = temp_dir("shape") + "/s.ckpt";
  ck::save_controller(path, c7, awkward_state(c7, 1), 1);

  const auto c9 = paper_controller({"controller.rbf.layout=even", "controller.rbf.neurons=9"});
  control::ControllerState untouched;
  untouched.weights[0][0] = 4.0;
  std::string msg = refusal([&] { ck::load_controller(path, c9, untouched); });
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("shape mismatch"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[7, 7, 7] neurons"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[9, 9, 9] neurons"), std::string::npos) << msg;
  EXPECT_EQ(untouched.weights[0][0], 4.0);  // a refused file leaves the state alone

  // Same neuron count, other gamma: other basis functions.
  const auto cg = paper_controller({"controller.rbf.gamma=[0.5, 0.5, 2.0]"});
  msg = refusal([&] { ck::load_controller(path, cg, untouched); });
  EXPECT_NE(msg.find("network 2: neuron 0 has another centre or width"), std::string::npos) << msg;
}

TEST(Checkpoint, VersionAndMagicAreChecked) {
  const auto c = paper_controller();
  std::string bytes = ck::encode({ck::shape_of(c), awkward_state(c, 2), 3});
  const std::string path = temp_dir("version") + "/v.ckpt";
  bytes[8] = 2;  // version 2, checksum not even reached
  write_all(path, bytes);
  EXPECT_NE(refusal([&] { ck::load(path, ck::shape_of(c)); }).find("unsupported format version 2"), std::string::npos);
  EXPECT_NE(refusal([&] { ck::load(path + ".missing", ck::shape_of(c)); }).find("cannot open"), std::string::npos);
}

TEST(Checkpoint, FailingSaveLeavesThePreviousCheckpoint) {
  const auto c = paper_controller();
  const std::string dir = temp_dir("failing");
  const std::string path = dir + "/c.ckpt";
  ck::save_controller(path, c, awkward_state(c, 1), 1);
  const std::string before = read_all(path);

  // The disk "fills up": writes beyond 64 bytes fail (EFBIG), root or not.
  struct rlimit old;
  ASSERT_EQ(::getrlimit(RLIMIT_FSIZE, &old), 0);
  const auto old_handler = ::signal(SIGXFSZ, SIG_IGN);
  struct rlimit small = old;
  small.rlim_cur = 64;
  ASSERT_EQ(::setrlimit(RLIMIT_FSIZE, &small), 0);
  std::string msg = refusal([&] { ck::save_controller(path, c, awkward_state(c, 2), 2); });
  ::setrlimit(RLIMIT_FSIZE, &old);
  ::signal(SIGXFSZ, old_handler);
  EXPECT_NE(msg.find(path), std::string::npos) << msg;
  EXPECT_NE(msg.find("previous checkpoint"), std::string::npos) << msg;
  EXPECT_EQ(read_all(path), before);
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"c.ckpt"});  // no temporary left behind
  control::ControllerState back;
  EXPECT_EQ(ck::load_controller(path, c, back), 1u);

  // A directory that is not writable (only meaningful when not root: root may write anyway).
  if (::geteuid() != 0) {
    ASSERT_EQ(::chmod(dir.c_str(), 0555), 0);
    msg = refusal([&] { ck::save_controller(path, c, awkward_state(c, 3), 3); });
    ::chmod(dir.c_str(), 0755);
    EXPECT_NE(msg.find("cannot create the temporary file"), std::string::npos) << msg;
    EXPECT_EQ(read_all(path), before);
  }
  // A directory that does not exist.
  msg = refusal([&] { ck::save_controller(dir + "/no/such/dir/c.ckpt", c, awkward_state(c, 3), 3); });
  EXPECT_NE(msg.find(dir + "/no/such/dir/c.ckpt"), std::string::npos) << msg;

  // A successful save replaces the file and leaves no temporary either.
  ck::save_controller(path, c, awkward_state(c, 4), 4);
  EXPECT_EQ(ck::load_controller(path, c, back), 4u);
  EXPECT_EQ(list_dir(dir), std::vector<std::string>{"c.ckpt"});
}
