#include "omni/scenario/params.hpp"
#include "omni/scenario/yaml_file.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <fnmatch.h>
#include <fstream>
#include <iterator>
#include <mutex>
#include <sstream>
#include <unordered_map>

namespace omni::params {

namespace {
std::string format_number(double v) {
  if (v >= 1e308) return "inf";
  if (v <= -1e308) return "-inf";
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.12g", v);
  return buf;
}

std::string node_to_text(const YAML::Node& n) {
  YAML::Emitter e;
  e.SetSeqFormat(YAML::Flow);
  e.SetMapFormat(YAML::Flow);
  e << n;
  return e.c_str();
}

// A map key as text; a list or map used as a key ("? [a, b]: 1") is a mistake in the file.
std::string key_text(const YAML::Node& key, const std::string& file, const std::string& where) {
  if (key.IsNull()) return "null";  // what yaml-cpp's as<std::string>() gave before
  if (!key.IsScalar())
    throw ConfigError(file, where, "a name must be plain text, not a list or map (line " +
                                       std::to_string(key.Mark().line + 1) + ")");
  return key.Scalar();
}

// map[key] = value without assigning onto the value already there (see load_document).
template <class Map, class Value>
void replace(Map& map, const std::string& key, Value value) {
  map.erase(key);
  map.emplace(key, std::move(value));
}

void flatten(const YAML::Node& node, const std::string& prefix, std::map<std::string, YAML::Node>& out,
             const std::string& file) {
  if (node.IsMap()) {
    for (const auto& kv : node) {
      const std::string key = key_text(kv.first, file, prefix);
      if (key.empty()) throw ConfigError(file, prefix, "empty parameter name");
      flatten(kv.second, prefix.empty() ? key : prefix + "." + key, out, file);
    }
  } else {
    replace(out, prefix, node);
  }
}

// The tokens of a fully qualified name or section key ("/a/b/c" -> a, b, c).
std::vector<std::string> name_tokens(const std::string& name) {
  std::vector<std::string> out;
  std::size_t at = 1;
  while (at <= name.size()) {
    const std::size_t next = std::min(name.find('/', at), name.size());
    out.push_back(name.substr(at, next - at));
    at = next + 1;
  }
  return out;
}

// ROS 2's section wildcards, token by token: "**" matches any number of tokens (none too),
// a token with "*" matches one token (fnmatch within it: "robot_*").
bool tokens_match(const std::vector<std::string>& pat, std::size_t p, const std::vector<std::string>& name,
                  std::size_t n) {
  if (p == pat.size()) return n == name.size();
  if (pat[p] == "**") {
    for (std::size_t k = n; k <= name.size(); ++k)
      if (tokens_match(pat, p + 1, name, k)) return true;
    return false;
  }
  return n < name.size() && ::fnmatch(pat[p].c_str(), name[n].c_str(), 0) == 0 && tokens_match(pat, p + 1, name, n + 1);
}

// A section key with a wildcard ("/**/controller", "/robot_*/plant", "/fleet/*"), checked:
// it starts with "/" and has no empty token.
bool is_pattern(const std::string& key) { return key != "/**" && key.find('*') != std::string::npos; }
void check_pattern(const std::string& key, const std::string& file, const YAML::Node& at) {
  bool empty_token = key.empty() || key.front() != '/';
  for (const auto& t : name_tokens(key)) empty_token = empty_token || t.empty();
  if (empty_token)
    throw ConfigError(file, key, "line " + std::to_string(at.Mark().line + 1) +
                                     ": a section name with a wildcard is a full name, /NAMESPACE/NODE, "
                                     "with * for one name and ** for any number of them (e.g. /**/controller)");
}
// Whether the pattern's last token is a wildcard: then it sets several nodes' keys, like "/**".
bool pattern_names_many(const std::string& key) { return name_tokens(key).back().find('*') != std::string::npos; }

// A process reads the same parameter file once per node and once more for the container's
// checks (about ten times for the paper scenario in one container). The parsed document is
// kept per path together with the text it came from: the file is still read every time (a
// changed file is parsed again), only the parse of unchanged text is skipped. The loads share
// the document, so nothing may write into it: yaml-cpp's Node assignment onto a node that
// holds a value rewrites that node in place, hence replace() below instead of map[k] = v.
// The file is read and checked by load_yaml_file's rules (yaml_file.hpp: a regular file,
// bounded size, node count and depth, no duplicate key, not empty); errors are ConfigError.
YAML::Node load_document(const std::string& file) {
  std::string text = read_config_file(file, "parameter file");
  struct Parsed {
    std::string text;
    YAML::Node root;
  };
  static std::mutex mutex;
  static std::unordered_map<std::string, Parsed> cache;
  std::lock_guard<std::mutex> lock(mutex);
  auto it = cache.find(file);
  if (it != cache.end() && it->second.text == text) return it->second.root;
  YAML::Node root = load_yaml_text(text, file, "parameter file");  // throws: nothing is cached
  cache.erase(file);
  cache.emplace(file, Parsed{std::move(text), root});
  return root;
}
}  // namespace

ConfigError::ConfigError(std::string file, std::string key, const std::string& message)
    : std::runtime_error((file.empty() ? std::string("<parameters>") : file) +
                         (key.empty() ? std::string() : ": key '" + key + "'") + ": " + message),
      file_(std::move(file)),
      key_(std::move(key)) {}

bool Range::contains(double v) const {
  if (!std::isfinite(v)) return false;
  if (min_open ? !(v > min) : !(v >= min)) return false;
  if (max_open ? !(v < max) : !(v <= max)) return false;
  return true;
}

std::string Range::describe() const {
  return std::string(min_open ? "(" : "[") + format_number(min) + ", " + format_number(max) +
         (max_open || max >= 1e308 ? ")" : "]");
}

ParameterSet ParameterSet::load(const std::vector<std::string>& files, const std::string& node_name,
                                const std::string& ns) {
  ParameterSet set;
  set.node_ = node_name;
  set.files_ = files;
  set.ns_ = ns;
  std::string full = ns;
  if (!full.empty() && full.back() != '/') full += "/";
  if (!full.empty() && full.front() != '/') full = "/" + full;
  full += node_name;
  for (const auto& file : files) {
    const YAML::Node root = load_document(file);  // shared with other loads of the file: read only
    if (!root.IsMap())
      throw ConfigError(file, "", line_of(root) + ": a parameter file maps node names to {ros__parameters: {...}}");
    // Wildcard first, so that a node's own section overrides it within a file.
    for (int pass = 0; pass < 2; ++pass) {
      for (const auto& kv : root) {
        const std::string key = key_text(kv.first, file, "");
        // Pass 0: "/**" and patterns ending in a wildcard (every node's keys); pass 1: this
        // node's own sections (bare name, full name, or a pattern naming the node).
        bool wildcard = key == "/**", mine = false;
        if (is_pattern(key)) {
          check_pattern(key, file, kv.first);
          const bool match = tokens_match(name_tokens(key), 0, name_tokens(full.front() == '/' ? full : "/" + full), 0);
          wildcard = match && pattern_names_many(key);
          mine = match && !wildcard;
        } else {
          mine = key == node_name || key == full || key == "/" + node_name || (!ns.empty() && key == full.substr(1));
        }
        if ((pass == 0 && !wildcard) || (pass == 1 && !mine)) continue;
        const YAML::Node section = kv.second;
        if (!section.IsMap() || !section["ros__parameters"])
          throw ConfigError(file, key, line_of(kv.first) + ": a node section must hold a 'ros__parameters' map");
        const YAML::Node params = section["ros__parameters"];
        if (!params.IsMap() && !params.IsNull())
          throw ConfigError(file, key + ".ros__parameters", line_of(section["ros__parameters"]) + ": must be a map of parameters");
        std::map<std::string, YAML::Node> flat;
        if (params.IsMap()) flatten(params, "", flat, file);
        for (auto& [k, v] : flat) replace(set.entries_, k, Entry{v, file, wildcard});
      }
    }
  }
  return set;
}

std::pair<std::string, std::string> split_assignment(const std::string& text) {
  const auto eq = text.find('=');
  if (eq == std::string::npos || eq == 0)
    throw std::invalid_argument("expected key=value, got '" + text + "'");
  std::string key = text.substr(0, eq);
  if (!key.empty() && key.back() == ':') key.pop_back();  // accept ROS 2's key:=value
  return {key, text.substr(eq + 1)};
}

void ParameterSet::set_override(const std::string& assignment, const std::string& origin, bool wildcard) {
  std::pair<std::string, std::string> kv;
  try {
    kv = split_assignment(assignment);
  } catch (const std::invalid_argument& e) {
    throw ConfigError(origin, "", e.what());
  }
  YAML::Node value;
  try {
    value = YAML::Load(kv.second);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin, kv.first, std::string("value is not valid YAML: ") + e.what());
  }
  set(kv.first, value, origin, wildcard);
}

void ParameterSet::set(const std::string& key, const YAML::Node& value, const std::string& origin, bool wildcard) {
  replace(entries_, key, Entry{value, origin, wildcard});
}

void ParameterSet::assign(const std::string& key, const YAML::Node& value, const std::string& origin) {
  set(key, value, origin);
  auto it = declared_.find(key);
  if (it == declared_.end()) return;
  Declaration d = it->second;
  d.value.reset(YAML::Clone(value));  // reset(): rebinds this copy only (see declare())
  replace(declared_, key, std::move(d));
}

bool ParameterSet::has(const std::string& key) const { return entries_.count(key) != 0; }

const ParameterSet::Entry* ParameterSet::find(const std::string& key) const {
  auto it = entries_.find(key);
  if (it == entries_.end()) return nullptr;
  used_.insert(key);
  return &it->second;
}

std::string ParameterSet::origin(const std::string& key) const {
  auto it = entries_.find(key);
  return it == entries_.end() ? std::string() : it->second.origin;
}

std::string ParameterSet::describe_origin() const {
  std::string s;
  for (const auto& f : files_) s += (s.empty() ? "" : ", ") + f;
  return s.empty() ? "<no parameter file>" : s;
}

std::vector<std::string> ParameterSet::keys() const {
  std::vector<std::string> k;
  for (const auto& kv : entries_) k.push_back(kv.first);
  return k;
}

void ParameterSet::fail(const std::string& key, const std::string& message) const {
  const std::string file = origin(key);
  auto it = entries_.find(key);
  // A key from the "/**" section is named as written there; a node's own key with its node.
  const std::string prefix = it != entries_.end() && it->second.wildcard ? "/**." : node_.empty() ? "" : node_ + ".";
  // The line only for a value read from one of the files (an override's node knows none).
  bool from_file = false;
  for (const auto& f : files_) from_file = from_file || (it != entries_.end() && it->second.origin == f);
  const std::string line = from_file ? line_of(it->second.value) : std::string();
  throw ConfigError(file.empty() ? describe_origin() : file, prefix + key, (line.empty() ? "" : line + ": ") + message);
}

namespace {
bool to_double(const YAML::Node& n, double& out) {
  if (!n.IsScalar()) return false;
  const std::string text = n.Scalar();
  // yaml-cpp would accept "true" or ".inf"; parameters must be plain finite numbers.
  try {
    size_t used = 0;
    out = std::stod(text, &used);
    if (used != text.size()) return false;
  } catch (...) {
    return false;
  }
  return std::isfinite(out);
}
}  // namespace

namespace {
// The shortest text that reads back as exactly `v` (0.2, not 0.20000000000000001).
YAML::Node exact(double v) {
  char b[40];
  for (int precision = 15; precision <= 17; ++precision) {
    std::snprintf(b, sizeof b, "%.*g", precision, v);
    if (std::strtod(b, nullptr) == v) break;
  }
  return YAML::Node(std::string(b));
}
}  // namespace

void ParameterSet::declare(const std::string& key, Declaration::Kind kind, const Range& range,
                           const YAML::Node& value, const std::vector<std::string>& allowed, int size) const {
  Declaration d;
  d.kind = kind;
  d.range = range;
  d.allowed = allowed;
  d.size = size;
  d.value = YAML::Clone(value);
  // Erase and emplace: assigning a YAML::Node writes through to every copy of it (the
  // declarations of a copied ParameterSet share their nodes).
  replace(declared_, key, std::move(d));
}

double ParameterSet::get_double(const std::string& key, Range range, std::optional<double> fallback) const {
  const Entry* e = find(key);
  if (!e) {
    if (fallback) {
      declare(key, Declaration::Kind::Double, range, exact(*fallback));
      return *fallback;
    }
    fail(key, "missing (a number in " + range.describe() + " is required)");
  }
  double v = 0;
  if (!to_double(e->value, v)) fail(key, "expected a number in " + range.describe() + ", got " + node_to_text(e->value));
  if (!range.contains(v)) fail(key, "value " + format_number(v) + " is outside the allowed range " + range.describe());
  declare(key, Declaration::Kind::Double, range, exact(v));
  return v;
}

int ParameterSet::get_int(const std::string& key, Range range, std::optional<int> fallback) const {
  const Entry* e = find(key);
  if (!e) {
    if (fallback) {
      declare(key, Declaration::Kind::Int, range, YAML::Node(*fallback));
      return *fallback;
    }
    fail(key, "missing (an integer in " + range.describe() + " is required)");
  }
  double v = 0;
  if (!to_double(e->value, v) || std::floor(v) != v || std::fabs(v) > 2e9)
    fail(key, "expected an integer in " + range.describe() + ", got " + node_to_text(e->value));
  if (!range.contains(v)) fail(key, "value " + format_number(v) + " is outside the allowed range " + range.describe());
  declare(key, Declaration::Kind::Int, range, YAML::Node(static_cast<int>(v)));
  return static_cast<int>(v);
}

bool ParameterSet::get_bool(const std::string& key, std::optional<bool> fallback) const {
  const Entry* e = find(key);
  if (!e) {
    if (fallback) {
      declare(key, Declaration::Kind::Bool, Range::any(), YAML::Node(*fallback));
      return *fallback;
    }
    fail(key, "missing (true or false is required)");
  }
  if (e->value.IsScalar()) {
    const std::string s = e->value.Scalar();
    if (s == "true" || s == "True" || s == "false" || s == "False")
      declare(key, Declaration::Kind::Bool, Range::any(), YAML::Node(s == "true" || s == "True"));
    if (s == "true" || s == "True") return true;
    if (s == "false" || s == "False") return false;
  }
  fail(key, "expected true or false, got " + node_to_text(e->value));
}

std::string ParameterSet::get_string(const std::string& key, const std::vector<std::string>& allowed,
                                     std::optional<std::string> fallback) const {
  std::string choices;
  for (const auto& a : allowed) choices += (choices.empty() ? "" : "|") + a;
  const Entry* e = find(key);
  if (!e) {
    if (fallback) {
      declare(key, Declaration::Kind::String, Range::any(), YAML::Node(*fallback), allowed);
      return *fallback;
    }
    fail(key, allowed.empty() ? "missing (a string is required)" : "missing (one of " + choices + ")");
  }
  if (!e->value.IsScalar()) fail(key, "expected a string, got " + node_to_text(e->value));
  const std::string v = e->value.Scalar();
  if (!allowed.empty()) {
    bool ok = false;
    for (const auto& a : allowed) ok = ok || a == v;
    if (!ok) fail(key, "'" + v + "' is not allowed (one of " + choices + ")");
  }
  declare(key, Declaration::Kind::String, Range::any(), YAML::Node(v), allowed);
  return v;
}

std::vector<double> ParameterSet::get_doubles(const std::string& key, int size, Range range,
                                              std::optional<std::vector<double>> fallback) const {
  const std::string shape = size < 0 ? "a list of numbers" : "a list of " + std::to_string(size) + " numbers";
  const Entry* e = find(key);
  if (!e) {
    if (fallback) {
      YAML::Node list(YAML::NodeType::Sequence);
      for (double d : *fallback) list.push_back(exact(d));
      declare(key, Declaration::Kind::Doubles, range, list, {}, size);
      return *fallback;
    }
    fail(key, "missing (" + shape + " in " + range.describe() + " is required)");
  }
  if (!e->value.IsSequence()) fail(key, "expected " + shape + " in " + range.describe() + ", got " + node_to_text(e->value));
  if ((size >= 0 && static_cast<int>(e->value.size()) != size) || e->value.size() == 0)
    fail(key, "expected " + shape + ", got " + std::to_string(e->value.size()) + " elements");
  std::vector<double> out;
  for (size_t i = 0; i < e->value.size(); ++i) {
    double v = 0;
    if (!to_double(e->value[i], v))
      fail(key, "element " + std::to_string(i) + " is not a number: " + node_to_text(e->value[i]));
    if (!range.contains(v))
      fail(key, "element " + std::to_string(i) + " = " + format_number(v) + " is outside the allowed range " + range.describe());
    out.push_back(v);
  }
  YAML::Node list(YAML::NodeType::Sequence);
  for (double d : out) list.push_back(exact(d));
  declare(key, Declaration::Kind::Doubles, range, list, {}, size);
  return out;
}

void ParameterSet::check_wildcards_used(const std::vector<const ParameterSet*>& sets) {
  std::set<std::string> read;
  for (const ParameterSet* p : sets)
    for (const auto& k : p->used_) read.insert(k);
  for (const ParameterSet* p : sets)
    for (const auto& [key, entry] : p->entries_)
      if (entry.wildcard && !read.count(key))
        p->fail(key, "unknown parameter: no node of this graph reads it (a typo?)");
}

// Levenshtein distance, for "did you mean" (params.hpp).
std::size_t edit_distance(const std::string& a, const std::string& b) {
  std::vector<std::size_t> row(b.size() + 1);
  for (std::size_t j = 0; j <= b.size(); ++j) row[j] = j;
  for (std::size_t i = 1; i <= a.size(); ++i) {
    std::size_t diag = row[0];
    row[0] = i;
    for (std::size_t j = 1; j <= b.size(); ++j) {
      const std::size_t up = row[j];
      row[j] = std::min({row[j] + 1, row[j - 1] + 1, diag + (a[i - 1] == b[j - 1] ? 0u : 1u)});
      diag = up;
    }
  }
  return row[b.size()];
}

namespace {
std::mutex& names_mutex() {
  static std::mutex m;
  return m;
}
std::set<std::string>& names() {
  static std::set<std::string> n;
  return n;
}
}  // namespace

void declare_node_name(const std::string& name) {
  std::lock_guard<std::mutex> lock(names_mutex());
  names().insert(name);
}

std::set<std::string> declared_node_names() {
  std::lock_guard<std::mutex> lock(names_mutex());
  return names();
}

void check_node_sections(const std::vector<std::string>& files, const std::set<std::string>& more_names) {
  std::set<std::string> known = declared_node_names();
  known.insert(more_names.begin(), more_names.end());
  for (const auto& file : files) {
    const YAML::Node root = load_document(file);
    if (!root.IsMap()) continue;  // ParameterSet::load names this mistake
    for (const auto& kv : root) {
      const std::string key = key_text(kv.first, file, "");
      if (key == "/**") continue;
      if (is_pattern(key)) {
        check_pattern(key, file, kv.first);
        if (pattern_names_many(key)) continue;  // "/fleet/*": whichever nodes it matches
      }
      const auto slash = key.rfind('/');
      const std::string name = slash == std::string::npos ? key : key.substr(slash + 1);
      if (known.count(name)) continue;
      std::string best;
      std::size_t best_d = 1000;
      for (const auto& k : known) {
        const std::size_t d = edit_distance(name, k);
        if (d < best_d) best_d = d, best = k;
      }
      std::string list;
      for (const auto& k : known) list += (list.empty() ? "" : ", ") + k;
      const std::string hint = !best.empty() && best_d <= std::max<std::size_t>(2, best.size() / 3)
                                   ? " (did you mean " + best + "?)"
                                   : "";
      throw ConfigError(file, key, line_of(kv.first) + ": unknown node section '" + key + "'" + hint +
                                       "; its settings would be ignored (nodes: /**, " + list + ")");
    }
  }
}

void ParameterSet::check_all_used() const {
  for (const auto& [key, entry] : entries_) {
    if (entry.wildcard || used_.count(key)) continue;
    fail(key, "unknown parameter for node '" + node_ + "' (a typo?)");
  }
}

}  // namespace omni::params
