#include "omni/scenario/yaml_file.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <set>

#include "omni/scenario/params.hpp"

namespace omni::params {

namespace {
std::string kind_of(mode_t m) {
  if (S_ISDIR(m)) return "a directory";
  if (S_ISFIFO(m)) return "a FIFO";
  if (S_ISCHR(m)) return "a character device";
  if (S_ISBLK(m)) return "a block device";
  if (S_ISSOCK(m)) return "a socket";
  return "not a regular file";
}

std::string at(const YAML::Mark& m) {
  return m.is_null() || m.line < 0 ? std::string() : "line " + std::to_string(m.line + 1);
}

// Walks the document as a reader would see it (aliases expanded), counting every node, and
// checks depth and duplicate keys. Stops at the first limit, so an alias bomb costs at most
// kMaxNodes steps.
struct Walker {
  const std::string& file;
  const std::string& what;
  std::size_t nodes = 0;

  [[noreturn]] void fail(const YAML::Node& n, const std::string& key, const std::string& message) const {
    const std::string where = at(n.Mark());
    throw ConfigError(file, key, (where.empty() ? "" : where + ": ") + message);
  }

  void walk(const YAML::Node& n, const std::string& path, int depth) {
    if (++nodes > kMaxNodes)
      fail(n, path, "the " + what + " expands to more than " + std::to_string(kMaxNodes) +
                        " YAML nodes (aliases counted each time they are used); refused");
    if (depth > kMaxDepth)
      fail(n, path, "nested more than " + std::to_string(kMaxDepth) + " levels deep; refused");
    if (n.IsMap()) {
      std::set<std::string> seen;
      for (const auto& kv : n) {
        const std::string k = kv.first.IsScalar() ? kv.first.Scalar() : std::string("?");
        const std::string child = path.empty() ? k : path + "." + k;
        if (kv.first.IsScalar() && !seen.insert(k).second)
          fail(kv.first, child, "duplicate key (a map may name each key once)");
        if (!kv.first.IsScalar()) walk(kv.first, child, depth + 1);
        else if (++nodes > kMaxNodes)
          fail(kv.first, child, "the " + what + " expands to more than " + std::to_string(kMaxNodes) +
                                    " YAML nodes (aliases counted each time they are used); refused");
        walk(kv.second, child, depth + 1);
      }
    } else if (n.IsSequence()) {
      std::size_t i = 0;
      for (const auto& e : n) walk(e, path + "[" + std::to_string(i++) + "]", depth + 1);
    }
  }
};
}  // namespace

void require_regular_file_if_exists(const std::string& file, const std::string& what) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0) return;
  if (!S_ISREG(st.st_mode)) throw ConfigError(file, "", "the " + what + " is " + kind_of(st.st_mode) + ", not a file");
}

std::string read_config_file(const std::string& file, const std::string& what) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0)
    throw ConfigError(file, "", "cannot open the " + what + ": " + std::strerror(errno));
  // Refused before open(): opening a FIFO for reading would block until a writer comes.
  if (!S_ISREG(st.st_mode)) throw ConfigError(file, "", "the " + what + " is " + kind_of(st.st_mode) + ", not a file");
  if (static_cast<std::size_t>(st.st_size) > kMaxFileBytes)
    throw ConfigError(file, "", "the " + what + " is " + std::to_string(st.st_size) + " bytes, more than the limit of " +
                                    std::to_string(kMaxFileBytes) + " bytes");
  const int fd = ::open(file.c_str(), O_RDONLY | O_CLOEXEC | O_NONBLOCK);
  if (fd < 0) throw ConfigError(file, "", "cannot open the " + what + ": " + std::strerror(errno));
  struct stat fst {};
  if (::fstat(fd, &fst) != 0 || !S_ISREG(fst.st_mode)) {  // replaced between stat and open
    ::close(fd);
    throw ConfigError(file, "", "the " + what + " is not a regular file");
  }
  std::string text;
  char buf[65536];
  for (;;) {
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n < 0 && errno == EINTR) continue;
    if (n < 0) {
      const int err = errno;
      ::close(fd);
      throw ConfigError(file, "", "cannot read the " + what + ": " + std::strerror(err));
    }
    if (n == 0) break;
    text.append(buf, static_cast<std::size_t>(n));
    if (text.size() > kMaxFileBytes) {  // grew while being read
      ::close(fd);
      throw ConfigError(file, "", "the " + what + " is more than the limit of " + std::to_string(kMaxFileBytes) + " bytes");
    }
  }
  ::close(fd);
  return text;
}

YAML::Node load_yaml_text(const std::string& text, const std::string& file, const std::string& what, bool allow_empty) {
  if (text.find('\0') != std::string::npos) {
    const std::size_t pos = text.find('\0');
    std::size_t line = 1;
    for (std::size_t i = 0; i < pos; ++i) line += text[i] == '\n';
    throw ConfigError(file, "", "line " + std::to_string(line) + ": the " + what + " holds a NUL byte (a binary file?)");
  }
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(file, "", std::string("not valid YAML: ") + e.what());
  }
  if (!allow_empty && root.IsNull())
    throw ConfigError(file, "", "line 1: the " + what + " is empty (it holds no YAML document)");
  Walker w{file, what};
  w.walk(root, "", 0);
  return root;
}

YAML::Node load_yaml_file(const std::string& file, const std::string& what, bool allow_empty) {
  return load_yaml_text(read_config_file(file, what), file, what, allow_empty);
}

std::string line_of(const YAML::Node& node) { return node ? at(node.Mark()) : std::string(); }

}  // namespace omni::params
