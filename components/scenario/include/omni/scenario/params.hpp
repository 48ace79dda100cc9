// Parameters in the ROS 2 params-file layout:
//
//   /**:                       # every node
//     ros__parameters: {control_rate: 10.0}
//   /**/controller:            # the node named controller, in any namespace
//     ros__parameters:
//       type: intelligent
//       rbf: {eta: [30.0, 30.0, 35.0]}   # nested maps become dotted names: rbf.eta
//
// Section names, as ROS 2 reads them: "/**" (every node), a full name ("/omni/controller"),
// or a full name with wildcards ("/**/controller": any namespace; "/robot_*/plant": "*"
// matches one name). A pattern whose last name is a wildcard ("/fleet/*") sets keys of
// every node it matches, like "/**". A bare name ("controller") is accepted too and, unlike
// in ROS 2 (where it means "/controller"), matches that node in any namespace. Precedence
// within a file: "/**" and patterns ending in a wildcard first, then the node's own
// sections in file order; later files win over earlier ones.
//
// A ParameterSet holds the parameters of one node, merged from the files in order
// (later files and then command-line overrides win), each value remembering the file it
// came from so that every error names file, key and the allowed range.
// YAML only, no middleware: the direct runner and the DDS components share it.
#pragma once

#include <map>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

#include <yaml-cpp/yaml.h>

namespace omni::params {

// The Levenshtein distance of a and b: the loaders' and the CLI's "did you mean".
std::size_t edit_distance(const std::string& a, const std::string& b);

// A configuration mistake. Its message names the file, the key and what is allowed;
// command-line tools turn it into exit code 2.
class ConfigError : public std::runtime_error {
 public:
  ConfigError(std::string file, std::string key, const std::string& message);
  const std::string& file() const { return file_; }
  const std::string& key() const { return key_; }

 private:
  std::string file_, key_;
};

// An interval for numeric parameters; the message prints it as e.g. "(0, inf)".
struct Range {
  double min = -1e308, max = 1e308;
  bool min_open = false, max_open = false;
  static Range positive() { return {0.0, 1e308, true, false}; }
  static Range non_negative() { return {0.0, 1e308, false, false}; }
  static Range closed(double lo, double hi) { return {lo, hi, false, false}; }
  static Range open_closed(double lo, double hi) { return {lo, hi, true, false}; }
  static Range any() { return {}; }
  bool contains(double v) const;
  std::string describe() const;
};

class ParameterSet {
 public:
  ParameterSet() = default;
  // Parameters of node `node_name` in namespace `ns` ("/omni"), from the files in order.
  // Throws ConfigError on unreadable files or a layout that is not a params file.
  static ParameterSet load(const std::vector<std::string>& files, const std::string& node_name,
                           const std::string& ns = "");

  // "key=value" (value parsed as YAML: 1.5, [1, 2, 3], true, text); later wins.
  // A wildcard override (like a "/**" entry) may name keys this node does not read.
  void set_override(const std::string& assignment, const std::string& origin = "command line",
                    bool wildcard = false);
  void set(const std::string& key, const YAML::Node& value, const std::string& origin, bool wildcard = false);

  const std::string& node_name() const { return node_; }
  const std::string& ns() const { return ns_; }  // the namespace it was loaded for
  bool has(const std::string& key) const;

  // Typed getters. Without a default a missing key is an error.
  double get_double(const std::string& key, Range range = Range::any(),
                    std::optional<double> fallback = std::nullopt) const;
  int get_int(const std::string& key, Range range = Range::any(),
              std::optional<int> fallback = std::nullopt) const;
  bool get_bool(const std::string& key, std::optional<bool> fallback = std::nullopt) const;
  std::string get_string(const std::string& key, const std::vector<std::string>& allowed = {},
                         std::optional<std::string> fallback = std::nullopt) const;
  // A list of exactly `size` numbers (size < 0: any length >= 1), each within range.
  std::vector<double> get_doubles(const std::string& key, int size, Range range = Range::any(),
                                  std::optional<std::vector<double>> fallback = std::nullopt) const;

  // After a component has read what it knows: keys set for this very node (not through /**)
  // that nobody read are typos; throws ConfigError naming the first.
  void check_all_used() const;

  // After every node of a graph read the same files: a "/**" key (or "*.key" override) that
  // no node read is a typo; throws ConfigError naming the file, the line and "/**.key".
  static void check_wildcards_used(const std::vector<const ParameterSet*>& sets);

  // The file a key came from ("" if not set), for messages.
  std::string origin(const std::string& key) const;
  std::string describe_origin() const;  // the files that were loaded, for messages
  // Throws the ConfigError a getter throws for `key`: its file, its line (read from a file),
  // the key as written, and `message`. For checks across keys (and across nodes).
  [[noreturn]] void fail(const std::string& key, const std::string& message) const;

  const std::vector<std::string>& files() const { return files_; }

  // All keys (for diagnostics and tools).
  std::vector<std::string> keys() const;

  // What the typed getters were asked, per key: the parameter's declaration as its reader made
  // it (type, range, allowed strings, list size) and the value it read (the default when the
  // key is not set). A node's parameter services (describe_parameters, get_parameters) serve
  // these, so the ranges a tool sees are the ones the loader enforces.
  struct Declaration {
    enum class Kind { Double, Int, Bool, String, Doubles };
    Kind kind = Kind::Double;
    Range range;
    std::vector<std::string> allowed;  // String: the values allowed (empty: any)
    int size = -1;                     // Doubles: the list's length (-1: any)
    YAML::Node value;                  // the value read
  };
  const std::map<std::string, Declaration>& declarations() const { return declared_; }
  // set(), and the declaration's value follows (a value validated elsewhere: a run-time change).
  void assign(const std::string& key, const YAML::Node& value, const std::string& origin);

 private:
  struct Entry {
    YAML::Node value;
    std::string origin;
    bool wildcard = false;  // came from "/**"
  };
  const Entry* find(const std::string& key) const;

  std::string node_;
  std::vector<std::string> files_;
  std::string ns_;
  std::map<std::string, Entry> entries_;
  mutable std::set<std::string> used_;
  mutable std::map<std::string, Declaration> declared_;
  void declare(const std::string& key, Declaration::Kind kind, const Range& range, const YAML::Node& value,
               const std::vector<std::string>& allowed = {}, int size = -1) const;
};

// Node names a section of a parameter file may address: every component registers its
// default node name, the direct runner its four; a graph adds its own node names.
void declare_node_name(const std::string& name);
std::set<std::string> declared_node_names();

// Every top-level section of `files` must be "/**", a pattern ending in a wildcard, or name a
// node (bare, /ns/name or /**/name) of declared_node_names() or `more_names`; else ConfigError naming the file, the line and the
// section, with "did you mean controller?" for the closest known name.
void check_node_sections(const std::vector<std::string>& files, const std::set<std::string>& more_names = {});

// Split "a=b" -> ("a", "b"); throws std::invalid_argument.
std::pair<std::string, std::string> split_assignment(const std::string& text);

}  // namespace omni::params
