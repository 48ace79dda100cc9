// Controller checkpoints: see checkpoint.hpp for the format and the guarantees.
#include "omni/scenario/checkpoint.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>

namespace omni::scenario::checkpoint {
namespace {

constexpr char kMagic[8] = {'O', 'M', 'N', 'I', 'C', 'K', 'P', 'T'};
constexpr std::size_t kHeaderSize = 16;  // magic, version, payload size
constexpr std::size_t kCrcSize = 4;

std::uint32_t crc32(const unsigned char* data, std::size_t size) {
  static const auto table = [] {
    std::array<std::uint32_t, 256> t{};
    for (std::uint32_t i = 0; i < 256; ++i) {
      std::uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  std::uint32_t crc = 0xFFFFFFFFu;
  for (std::size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

void put_u32(std::string& b, std::uint32_t v) {
  for (int i = 0; i < 4; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_u64(std::string& b, std::uint64_t v) {
  for (int i = 0; i < 8; ++i) b.push_back(static_cast<char>((v >> (8 * i)) & 0xFF));
}
void put_f64(std::string& b, double d) {
  std::uint64_t v;
  std::memcpy(&v, &d, sizeof v);
  put_u64(b, v);
}

// Bounds-checked little-endian reader over the payload.
class Reader {
 public:
  Reader(const std::string& bytes, std::size_t begin, std::size_t end, const std::string& file)
      : b_(bytes), pos_(begin), end_(end), file_(file) {}
  std::uint32_t u32(const char* what) { return static_cast<std::uint32_t>(take(4, what)); }
  std::uint64_t u64(const char* what) { return take(8, what); }
  double f64(const char* what) {
    const std::uint64_t v = take(8, what);
    double d;
    std::memcpy(&d, &v, sizeof d);
    return d;
  }
  std::size_t remaining() const { return end_ - pos_; }

 private:
  std::uint64_t take(std::size_t n, const char* what) {
    if (end_ - pos_ < n)
      throw CheckpointError(file_, std::string("malformed payload: it ends inside ") + what);
    std::uint64_t v = 0;
    for (std::size_t i = 0; i < n; ++i)
      v |= static_cast<std::uint64_t>(static_cast<unsigned char>(b_[pos_ + i])) << (8 * i);
    pos_ += n;
    return v;
  }
  const std::string& b_;
  std::size_t pos_, end_;
  const std::string& file_;
};

std::uint32_t get_u32_at(const std::string& b, std::size_t at) {
  std::uint32_t v = 0;
  for (int i = 0; i < 4; ++i) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(b[at + i])) << (8 * i);
  return v;
}

bool same_bits(double a, double b) {
  std::uint64_t x, y;
  std::memcpy(&x, &a, sizeof x);
  std::memcpy(&y, &b, sizeof y);
  return x == y;
}

std::string errno_text(int err) { return std::strerror(err); }

std::string directory_of(const std::string& path) {
  const auto slash = path.find_last_of('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

// Writes all of `bytes` to fd; returns 0 or errno.
int write_all(int fd, const std::string& bytes) {
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      return errno;
    }
    if (n == 0) return EIO;
    done += static_cast<std::size_t>(n);
  }
  return 0;
}

}  // namespace

CheckpointError::CheckpointError(std::string file, const std::string& what)
    : std::runtime_error("checkpoint " + file + ": " + what), file_(std::move(file)) {}

NetworkShape shape_of(const control::Controller& c) {
  NetworkShape s;
  for (int i = 0; i < 3; ++i) {
    s.neurons[i] = c.networks[i].neurons;
    for (int j = 0; j < c.networks[i].neurons && j < control::kMaxNeurons; ++j) {
      s.centre[i][j] = c.networks[i].centre[j];
      s.inverse_width[i][j] = c.networks[i].inverse_width[j];
    }
  }
  return s;
}

std::string describe(const NetworkShape& s) {
  std::ostringstream o;
  o.precision(17);
  o << "3 networks x [" << s.neurons[0] << ", " << s.neurons[1] << ", " << s.neurons[2] << "] neurons";
  for (int i = 0; i < 3; ++i) {
    if (s.neurons[i] < 1 || s.neurons[i] > control::kMaxNeurons) continue;
    o << "; network " << i << " centres [" << s.centre[i][0] << " .. " << s.centre[i][s.neurons[i] - 1] << "]";
  }
  return o.str();
}

std::string encode(const Checkpoint& d) {
  for (int i = 0; i < 3; ++i)
    if (d.shape.neurons[i] < 1 || d.shape.neurons[i] > control::kMaxNeurons)
      throw std::invalid_argument("checkpoint: network " + std::to_string(i) + " has " +
                                  std::to_string(d.shape.neurons[i]) + " neurons (1.." +
                                  std::to_string(control::kMaxNeurons) + ")");
  std::string payload;
  put_u64(payload, d.step);
  for (int i = 0; i < 3; ++i) {
    put_u32(payload, static_cast<std::uint32_t>(d.shape.neurons[i]));
    for (int j = 0; j < d.shape.neurons[i]; ++j) put_f64(payload, d.shape.centre[i][j]);
    for (int j = 0; j < d.shape.neurons[i]; ++j) put_f64(payload, d.shape.inverse_width[i][j]);
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < d.shape.neurons[i]; ++j) put_f64(payload, d.state.weights[i][j]);
  for (int k = 0; k < 3; ++k) put_f64(payload, d.state.filter_output(k));
  for (int k = 0; k < 3; ++k) put_f64(payload, d.state.integral(k));

  std::string out(kMagic, sizeof kMagic);
  put_u32(out, kFormatVersion);
  put_u32(out, static_cast<std::uint32_t>(payload.size()));
  out += payload;
  put_u32(out, crc32(reinterpret_cast<const unsigned char*>(out.data()), out.size()));
  return out;
}

Checkpoint decode(const std::string& b, const std::string& file) {
  if (b.size() < kHeaderSize + kCrcSize)
    throw CheckpointError(file, "too short to be a checkpoint (" + std::to_string(b.size()) + " bytes, at least " +
                                    std::to_string(kHeaderSize + kCrcSize) + " expected)");
  if (std::memcmp(b.data(), kMagic, sizeof kMagic) != 0)
    throw CheckpointError(file, "not an omni controller checkpoint (bad magic)");
  const std::uint32_t version = get_u32_at(b, 8);
  if (version != kFormatVersion)
    throw CheckpointError(file, "unsupported format version " + std::to_string(version) + " (this build reads " +
                                    std::to_string(kFormatVersion) + ")");
  const std::uint64_t payload = get_u32_at(b, 12);
  const std::uint64_t expected_size = kHeaderSize + payload + kCrcSize;
  if (b.size() != expected_size)
    throw CheckpointError(file, (b.size() < expected_size ? "truncated: " : "trailing data: ") +
                                    std::to_string(b.size()) + " bytes, the header announces " +
                                    std::to_string(expected_size));
  const std::size_t end = kHeaderSize + static_cast<std::size_t>(payload);
  const std::uint32_t stored = get_u32_at(b, end);
  const std::uint32_t actual = crc32(reinterpret_cast<const unsigned char*>(b.data()), end);
  if (stored != actual) {
    std::ostringstream o;
    o << std::hex << "checksum mismatch (stored CRC-32 0x" << stored << ", computed 0x" << actual
      << "): the file is corrupted";
    throw CheckpointError(file, o.str());
  }

  Reader r(b, kHeaderSize, end, file);
  Checkpoint d;
  d.step = r.u64("the step index");
  for (int i = 0; i < 3; ++i) {
    const std::uint32_t n = r.u32("a neuron count");
    if (n < 1 || n > static_cast<std::uint32_t>(control::kMaxNeurons))
      throw CheckpointError(file, "malformed payload: network " + std::to_string(i) + " has " + std::to_string(n) +
                                      " neurons (1.." + std::to_string(control::kMaxNeurons) + ")");
    d.shape.neurons[i] = static_cast<int>(n);
    for (std::uint32_t j = 0; j < n; ++j) d.shape.centre[i][j] = r.f64("the centres");
    for (std::uint32_t j = 0; j < n; ++j) d.shape.inverse_width[i][j] = r.f64("the widths");
  }
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < d.shape.neurons[i]; ++j) d.state.weights[i][j] = r.f64("the weights");
  for (int k = 0; k < 3; ++k) d.state.filter_output(k) = r.f64("the filter state");
  for (int k = 0; k < 3; ++k) d.state.integral(k) = r.f64("the PID integral");
  if (r.remaining() != 0)
    throw CheckpointError(file, "malformed payload: " + std::to_string(r.remaining()) + " bytes left over");
  return d;
}

void save(const std::string& path, const Checkpoint& data) {
  std::string bytes;
  try {
    bytes = encode(data);
  } catch (const std::invalid_argument& e) {
    throw CheckpointError(path, e.what());
  }
  static std::atomic<unsigned> counter{0};
  const std::string dir = directory_of(path);
  const std::string base = path.substr(path.find_last_of('/') == std::string::npos ? 0 : path.find_last_of('/') + 1);
  const std::string tmp = (dir == "/" ? "" : dir) + "/." + base + ".tmp." + std::to_string(::getpid()) + "." +
                          std::to_string(counter++);

  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_EXCL | O_CLOEXEC, 0644);
  if (fd < 0) throw CheckpointError(path, "cannot create the temporary file " + tmp + ": " + errno_text(errno));
  auto fail = [&](const std::string& step, int err) {
    ::unlink(tmp.c_str());
    throw CheckpointError(path, step + ": " + errno_text(err) + " (the previous checkpoint, if any, is unchanged)");
  };
  if (int err = write_all(fd, bytes)) {
    ::close(fd);
    fail("cannot write " + tmp, err);
  }
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    fail("cannot fsync " + tmp, err);
  }
  if (::close(fd) != 0) fail("cannot close " + tmp, errno);
  if (::rename(tmp.c_str(), path.c_str()) != 0) fail("cannot rename " + tmp + " to it", errno);
  // The rename is durable only once the directory entry is on disk.
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd < 0) throw CheckpointError(path, "written, but cannot open its directory to fsync it: " + errno_text(errno));
  const int rc = ::fsync(dfd);
  const int err = errno;
  ::close(dfd);
  if (rc != 0) throw CheckpointError(path, "written, but fsync of its directory failed: " + errno_text(err));
}

Checkpoint load(const std::string& path, const NetworkShape& expected) {
  struct stat st {};
  if (::stat(path.c_str(), &st) == 0 && !S_ISREG(st.st_mode))  // refused before reading
    throw CheckpointError(path, S_ISDIR(st.st_mode) ? "is a directory, not a checkpoint file"
                                : S_ISFIFO(st.st_mode) ? "is a FIFO, not a checkpoint file"
                                                       : "is not a regular file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError(path, std::string("cannot open: ") + errno_text(errno));
  std::string bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (in.bad()) throw CheckpointError(path, "read error");
  Checkpoint d = decode(bytes, path);
  for (int i = 0; i < 3; ++i) {
    bool same = d.shape.neurons[i] == expected.neurons[i];
    int bad_neuron = -1;
    for (int j = 0; same && j < d.shape.neurons[i]; ++j)
      if (!same_bits(d.shape.centre[i][j], expected.centre[i][j]) ||
          !same_bits(d.shape.inverse_width[i][j], expected.inverse_width[i][j])) {
        same = false;
        bad_neuron = j;
      }
    if (!same) {
      std::string what = "network shape mismatch: the file holds " + describe(d.shape) + ", the controller has " +
                         describe(expected) + " (network " + std::to_string(i);
      what += bad_neuron < 0 ? ": neuron count differs)"
                             : ": neuron " + std::to_string(bad_neuron) +
                                   " has another centre or width: other gamma or rbf shape)";
      throw CheckpointError(path, what);
    }
  }
  return d;
}

void save_controller(const std::string& path, const control::Controller& c, const control::ControllerState& state,
                     std::uint64_t step) {
  Checkpoint d;
  d.shape = shape_of(c);
  d.state = state;
  d.step = step;
  save(path, d);
}

std::uint64_t load_controller(const std::string& path, const control::Controller& c, control::ControllerState& state) {
  const Checkpoint d = load(path, shape_of(c));
  state = d.state;
  return d.step;
}

}  // namespace omni::scenario::checkpoint
