// Checkpoints of the intelligent controller's learnt state: the three RBF networks' weights
// (Eq. 22/24), the torque-to-speed filter and PID integral of control::ControllerState, and
// the control step they belong to, so that a restarted controller resumes where it stopped.
//
// File format (version 1, every integer and double little-endian, doubles as their exact
// IEEE-754 bits, so a round trip is bit-exact, NaN payloads included):
//
//   offset  size  field
//        0     8  magic "OMNICKPT"
//        8     4  u32 format version (1)
//       12     4  u32 payload size P in bytes
//       16     P  payload:
//                   u64 step index
//                   3 x { u32 neurons n (1..16); n x f64 centre; n x f64 inverse width }
//                   3 x { n x f64 weight }
//                   3 x f64 filter_output, 3 x f64 integral
//   16 + P     4  u32 CRC-32 (ISO-HDLC, as zlib/MCAP) of bytes [0, 16 + P)
//
// The centres and inverse widths are the network's shape signature: they follow from the
// neuron count, the rbf shape and gamma (Sec. 4.1), so a controller configured with other
// neurons, another gamma or another shape refuses the checkpoint instead of loading
// weights that belong to different basis functions.
//
// save() is atomic: it writes a temporary file in the target's directory, fsyncs it,
// renames it over the target and fsyncs the directory. A failing save (disk full, no
// permission, crash) leaves the previous checkpoint as it was and no temporary behind.
// load() refuses truncated, corrupted (CRC), foreign (magic), newer (version) and
// mismatched (shape) files with a CheckpointError naming the file and what is wrong.
#pragma once

#include <array>
#include <cstdint>
#include <stdexcept>
#include <string>

#include "omni/controller/controller.hpp"

namespace omni::scenario::checkpoint {

inline constexpr std::uint32_t kFormatVersion = 1;

class CheckpointError : public std::runtime_error {
 public:
  CheckpointError(std::string file, const std::string& what);
  const std::string& file() const { return file_; }

 private:
  std::string file_;
};

// The shape of the three networks: neuron count and the basis functions (centre and
// inverse width of each neuron); entries beyond `neurons` are ignored.
struct NetworkShape {
  std::array<int, 3> neurons{};
  std::array<std::array<double, control::kMaxNeurons>, 3> centre{};
  std::array<std::array<double, control::kMaxNeurons>, 3> inverse_width{};
};

NetworkShape shape_of(const control::Controller& c);
// "3 networks x [7, 7, 7] neurons, gamma-scaled centres ..." for messages.
std::string describe(const NetworkShape& s);

struct Checkpoint {
  NetworkShape shape;
  control::ControllerState state;  // weights beyond each network's neurons are saved as absent
  std::uint64_t step = 0;          // control step the state is the state *before*
};

// Writes `data` to `path` atomically. Throws CheckpointError (naming path) on failure; the
// file at `path`, if any, is then unchanged.
void save(const std::string& path, const Checkpoint& data);

// Reads and verifies `path`; throws CheckpointError naming the file and the defect
// (too short, truncated, bad magic, unsupported version, checksum mismatch, malformed, or a
// shape other than `expected`, naming both shapes).
Checkpoint load(const std::string& path, const NetworkShape& expected);

// What the controller component calls:
//   save_controller(path, controller, state, k)  periodically and at shutdown
//   k = load_controller(path, controller, state) on --resume; `state` is replaced only
//   when the whole file verified (it is untouched when this throws).
void save_controller(const std::string& path, const control::Controller& c,
                     const control::ControllerState& state, std::uint64_t step);
std::uint64_t load_controller(const std::string& path, const control::Controller& c,
                              control::ControllerState& state);

// The encoding alone (what save() writes and load() parses), for tests and tools.
std::string encode(const Checkpoint& data);
Checkpoint decode(const std::string& bytes, const std::string& file_for_messages);

}  // namespace omni::scenario::checkpoint
