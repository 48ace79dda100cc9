// Reading configuration files in bounded time and memory (docs/files.md).
//
// Every YAML file the project reads (parameter files, launch files, study files) goes
// through load_yaml_file(): the path must be a regular file (a directory or a FIFO is refused
// before it is opened for reading), at most kMaxFileBytes long, and its document, with
// aliases expanded, at most kMaxNodes nodes and kMaxDepth levels deep. A map may not repeat a
// key. Past a limit the error names the file and the line; it never hangs or exhausts memory
// (a 1.4 KB alias bomb expands to billions of nodes; it is refused after kMaxNodes).
#pragma once

#include <cstddef>
#include <string>

#include <yaml-cpp/yaml.h>

namespace omni::params {

constexpr std::size_t kMaxFileBytes = 10u << 20;  // 10 MB
constexpr std::size_t kMaxNodes = 100000;         // with aliases expanded
constexpr int kMaxDepth = 64;                     // maps and lists inside each other

// The whole file as bytes. Throws ConfigError(file, "", ...) when the path is missing, not a
// regular file (directory, FIFO, device: refused before reading), unreadable or too large.
// `what` names the file's role in messages ("parameter file", "launch file").
std::string read_config_file(const std::string& file, const std::string& what);

// Throws ConfigError when `file` exists but is not a regular file (for files written later,
// like a checkpoint, the same refusal before anything reads or replaces it).
void require_regular_file_if_exists(const std::string& file, const std::string& what);

// The parsed document of `file`, checked against the limits above and for duplicate keys.
// An empty document (nothing but blanks and comments) is refused unless allow_empty.
YAML::Node load_yaml_file(const std::string& file, const std::string& what, bool allow_empty = false);

// The same checks on YAML text already in memory (`file` only names it in messages).
YAML::Node load_yaml_text(const std::string& text, const std::string& file, const std::string& what,
                          bool allow_empty = false);

// "line N" of a node (1-based), "" when yaml-cpp knows no position (built in code).
std::string line_of(const YAML::Node& node);

}  // namespace omni::params
