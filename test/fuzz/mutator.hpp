// Deterministic, seeded mutations of text configuration files (YAML parameter, scenario and
// launch files): the same (text, seed) always gives the same bytes on every machine (a
// hand-rolled SplitMix64, no std distributions, whose results differ between libraries).
#pragma once

#include <cstdint>
#include <string>
#include <vector>

namespace omni::fuzz {

class Rng {
 public:
  explicit Rng(std::uint64_t seed) : s_(seed * 0x9E3779B97F4A7C15ull + 0x243F6A8885A308D3ull) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  // Uniform in [0, n), n > 0 (the modulo bias is irrelevant here).
  std::size_t below(std::size_t n) { return n == 0 ? 0 : static_cast<std::size_t>(next() % n); }
  bool chance(int percent) { return below(100) < static_cast<std::size_t>(percent); }

 private:
  std::uint64_t s_;
};

// Values of other types, extremes and malformed YAML, swapped in for a line's value.
inline const std::vector<std::string>& replacement_values() {
  static const std::vector<std::string> v = {
      "", "~", "null", "true", "false", "yes", "[]", "{}", "[1, 2", "{a: ", "abc", "\"\"", "'", "\"", "-",
      "1e309", "-1e309", "1e308", "-1e308", "4.9e-324", "-0", "-0.0", "0", "0.0", "1", "-1", "2", "7", "17", "16",
      ".nan", ".NaN", "nan", "NaN", ".inf", "-.inf", "inf", "-inf", "+.inf",
      "0x7fffffffffffffff", "0xffffffffffffffffff", "99999999999999999999999999999", "-2147483649", "2147483648",
      "4294967296", "9223372036854775808", "1e18", "1e7", "1e-300", "0o777", "1_000", "12:30:00",
      "[.nan, .inf, -.inf]", "[1e300, 1e300, 1e300]", "[0.0, 0.0, 0.0]", "[-1, -1, -1]", "[1, 2, 3, 4]", "[1]",
      "[[1, 2, 3]]", "[a, b, c]", "{a: b}", "{x: 1, y: 2, z: 3}", "[1, [2, [3]]]",
      "&anchor 1", "*anchor", "*undefined_alias", "!!binary AA==", "!!str 1.0", "!!float abc", "!!int 1.5",
      "!custom_tag x", "|\n  block\n  text", ">\n  folded", "é漢字🤖", "\xff\xfe\xfd", "\xc3", "\xed\xa0\x80",
      "$(arg controller)", "$(arg nope)", "$(env HOME)", "$(env OMNI_FUZZ_UNSET)", "$(", "$(dirname)", "$(foo bar)",
      "/", ".", "..", "../config/paper_scenario.yaml", "../config/robotino.yaml", "/nonexistent/x.yaml",
      "../../../../../../etc/hostname", "/dev/null", "intelligent", "conventional", "pid", "smc", "circle",
      "lemniscate", "wheel_speed", "sliding_mode", "container", "component", "shutdown", "continue", "trajectory",
      "plant", "observer", "controller", "/omni", "/", "//", "/a b", "ns/with/trailing/",
  };
  return v;
}

// Keys seen in the project's files and near-misses, swapped in for a line's key.
inline const std::vector<std::string>& replacement_keys() {
  static const std::vector<std::string> k = {
      "ros__parameters", "/**", "/omni/controller", "controller", "plant", "trajectory", "observer", "type",
      "control_rate", "duration", "rate", "rbf", "gamma", "eta", "neurons", "layout", "centres", "widths",
      "weight_bound", "friction", "viscous", "initial_state", "processes", "arguments", "components", "plugin",
      "node", "namespace", "parameters", "overrides", "env", "on_exit", "name", "default", "choices",
      "description", "etaa", "", "? complex", "[a, b]", "{k: v}", "&a key", "<<", "é", "0", "1.5", "~", "null",
  };
  return k;
}

inline std::vector<std::string> split_lines(const std::string& text) {
  std::vector<std::string> lines;
  std::string cur;
  for (char c : text) {
    if (c == '\n') {
      lines.push_back(cur);
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) lines.push_back(cur);
  return lines;
}

inline std::string join_lines(const std::vector<std::string>& lines) {
  std::string out;
  for (const auto& l : lines) out += l + "\n";
  return out;
}

inline std::string nesting(Rng& rng) {
  static const std::size_t depths[] = {2, 10, 64, 200, 1000, 3000, 10000};
  const std::size_t depth = depths[rng.below(sizeof depths / sizeof depths[0])];
  std::string s;
  const bool flow_map = rng.chance(50);
  for (std::size_t i = 0; i < depth; ++i) s += flow_map ? "{a: " : "[";
  s += "1";
  for (std::size_t i = 0; i < depth; ++i) s += flow_map ? "}" : "]";
  return s;
}

// One mutation of `text`; `what` receives its name (for failure reports).
inline std::string mutate_once(const std::string& text, Rng& rng, std::string& what) {
  std::string t = text;
  auto lines = split_lines(t);
  const std::size_t kind = rng.below(16);
  switch (kind) {
    case 0: {  // flip one bit
      if (t.empty()) break;
      const std::size_t i = rng.below(t.size());
      t[i] = static_cast<char>(t[i] ^ (1u << rng.below(8)));
      what += "bitflip@" + std::to_string(i) + " ";
      return t;
    }
    case 1: {  // replace one byte with a random byte
      if (t.empty()) break;
      const std::size_t i = rng.below(t.size());
      t[i] = static_cast<char>(rng.below(256));
      what += "byte@" + std::to_string(i) + " ";
      return t;
    }
    case 2: {  // delete a byte range
      if (t.empty()) break;
      const std::size_t i = rng.below(t.size());
      const std::size_t n = 1 + rng.below(40);
      t.erase(i, n);
      what += "erase@" + std::to_string(i) + "+" + std::to_string(n) + " ";
      return t;
    }
    case 3: {  // truncate
      const std::size_t n = rng.below(t.size() + 1);
      what += "truncate@" + std::to_string(n) + " ";
      return t.substr(0, n);
    }
    case 4:
    case 5: {  // delete / duplicate a line
      if (lines.empty()) break;
      const std::size_t i = rng.below(lines.size());
      if (kind == 4) {
        lines.erase(lines.begin() + static_cast<long>(i));
        what += "delete-line " + std::to_string(i) + " ";
      } else {
        const std::size_t copies = rng.chance(80) ? 1 : 1 + rng.below(50);
        lines.insert(lines.begin() + static_cast<long>(i), copies, lines[i]);
        what += "duplicate-line " + std::to_string(i) + "x" + std::to_string(copies) + " ";
      }
      return join_lines(lines);
    }
    case 6: {  // swap two lines
      if (lines.size() < 2) break;
      const std::size_t i = rng.below(lines.size()), j = rng.below(lines.size());
      std::swap(lines[i], lines[j]);
      what += "swap-lines " + std::to_string(i) + "," + std::to_string(j) + " ";
      return join_lines(lines);
    }
    case 7:
    case 8:
    case 9: {  // swap a value for another type / an extreme
      if (lines.empty()) break;
      for (int attempt = 0; attempt < 8; ++attempt) {
        const std::size_t i = rng.below(lines.size());
        std::string& l = lines[i];
        const auto colon = l.find(": ");
        const auto dash = l.find("- ");
        std::size_t at = std::string::npos;
        if (colon != std::string::npos) at = colon + 2;
        else if (dash != std::string::npos) at = dash + 2;
        if (at == std::string::npos) continue;
        const auto& values = replacement_values();
        const std::string v = values[rng.below(values.size())];
        const auto comment = l.find(" #", at);
        l = l.substr(0, at) + v + (comment == std::string::npos ? "" : l.substr(comment));
        what += "value line " + std::to_string(i) + " ";
        return join_lines(lines);
      }
      break;
    }
    case 10: {  // rename a key
      if (lines.empty()) break;
      const std::size_t i = rng.below(lines.size());
      std::string& l = lines[i];
      const auto colon = l.find(':');
      if (colon == std::string::npos) break;
      const auto indent = l.find_first_not_of(" -");
      if (indent == std::string::npos || indent > colon) break;
      const auto& keys = replacement_keys();
      l = l.substr(0, indent) + keys[rng.below(keys.size())] + l.substr(colon);
      what += "key line " + std::to_string(i) + " ";
      return join_lines(lines);
    }
    case 11: {  // change a line's indentation
      if (lines.empty()) break;
      const std::size_t i = rng.below(lines.size());
      if (rng.chance(50)) lines[i] = std::string(1 + rng.below(6), rng.chance(90) ? ' ' : '\t') + lines[i];
      else lines[i].erase(0, std::min<std::size_t>(lines[i].find_first_not_of(' '), 1 + rng.below(4)));
      what += "indent line " + std::to_string(i) + " ";
      return join_lines(lines);
    }
    case 12: {  // a number scaled to an extreme
      for (int attempt = 0; attempt < 16 && !t.empty(); ++attempt) {
        const std::size_t i = rng.below(t.size());
        if (!(t[i] >= '0' && t[i] <= '9')) continue;
        static const char* const suffix[] = {"e308", "e309", "e-320", "000000000000000000000", "e18", ".5", "e2"};
        t.insert(i + 1, suffix[rng.below(sizeof suffix / sizeof suffix[0])]);
        if (rng.chance(30)) t.insert(i, "-");
        what += "number@" + std::to_string(i) + " ";
        return t;
      }
      break;
    }
    case 13: {  // deep nesting in place of a value
      if (lines.empty()) break;
      const std::size_t i = rng.below(lines.size());
      const auto colon = lines[i].find(": ");
      if (colon == std::string::npos) break;
      lines[i] = lines[i].substr(0, colon + 2) + nesting(rng);
      what += "nesting line " + std::to_string(i) + " ";
      return join_lines(lines);
    }
    case 14: {  // unicode / control characters / BOM inserted
      static const char* const insert[] = {"\xef\xbb\xbf", "é", "漢字", "🤖", "\xff", "\xc0\x80", "\t", "\r",
                                           "\r\n", "\x01", "\x1b[31m", "\u202e", "" /* NUL, inserted below */, "%",
                                           "---\n", "...\n", "? ", "!", "&", "*", "|", ">", "#"};
      const std::size_t i = rng.below(t.size() + 1);
      const std::size_t which = rng.below(sizeof insert / sizeof insert[0]);
      if (which == 12) t.insert(i, 1, '\0');
      else t.insert(i, insert[which]);
      what += "insert@" + std::to_string(i) + " ";
      return t;
    }
    case 15: {  // whole-file oddities
      static const char* const whole[] = {"", "\n", "~\n", "[]\n", "{}\n", "- a\n- b\n", "just text\n", "---\n---\n",
                                          "a: 1\na: 2\n", "/**: {ros__parameters: {}}\n"};
      const std::size_t which = rng.below(sizeof whole / sizeof whole[0] + 2);
      if (which == sizeof whole / sizeof whole[0]) {
        what += "doubled ";
        return t + t;
      }
      if (which == sizeof whole / sizeof whole[0] + 1) {
        what += "prefixed ";
        return std::string(whole[rng.below(sizeof whole / sizeof whole[0])]) + t;
      }
      what += "whole-file " + std::to_string(which) + " ";
      return whole[which];
    }
  }
  // Nothing applicable (e.g. empty text): append random bytes.
  const std::size_t n = 1 + rng.below(8);
  for (std::size_t i = 0; i < n; ++i) t += static_cast<char>(rng.below(256));
  what += "append ";
  return t;
}

// 1 to 4 stacked mutations.
inline std::string mutate(const std::string& text, std::uint64_t seed, std::string& what) {
  Rng rng(seed);
  std::string t = text;
  const std::size_t n = 1 + rng.below(rng.chance(70) ? 1 : 4);
  for (std::size_t i = 0; i < n; ++i) t = mutate_once(t, rng, what);
  return t;
}

}  // namespace omni::fuzz
