// The omni command line's conventions, on CLI11 (Debian's libcli11-dev).
#include "omni/bringup/cli.hpp"
#include "omni/scenario/params.hpp"

#include <sys/stat.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <sstream>

#include <CLI/CLI.hpp>

namespace omni::cli {

CommandRunner g_command_runner = nullptr;

std::vector<Command>& commands() {
  static std::vector<Command> all;
  return all;
}

Register::Register(std::string name, std::string summary, Define define) {
  commands().push_back({std::move(name), std::move(summary), std::move(define)});
}

const Command* find_command(const std::string& name) {
  for (const auto& c : commands())
    if (c.name == name) return &c;
  return nullptr;
}

namespace {

// Every command's App: the same formatter, the last value of a repeated option wins.
void configure(CLI::App& app) {
  app.option_defaults()->multi_option_policy(CLI::MultiOptionPolicy::TakeLast);
  app.get_formatter()->column_width(34);
  app.set_help_flag("-h,--help", "print this help and exit");
}

// "--log-dri" -> "--log-dir" among the options of `app` and of its given sub-commands.
std::string suggest_option(const CLI::App& app, const std::string& word) {
  std::vector<std::string> names;
  for (const CLI::Option* opt : app.get_options())
    for (const auto& l : opt->get_lnames()) names.push_back("--" + l);
  const std::string flag = word.substr(0, word.find('='));
  return closest(flag, names);
}

std::string see_help(const std::string& command) { return " (see 'omni " + command + " --help')"; }

// "omni bag info": the names from the top App down.
std::string full_name(const CLI::App& app) {
  const CLI::App* parent = app.get_parent();
  return parent == nullptr ? app.get_name() : full_name(*parent) + " " + app.get_name();
}
}  // namespace

std::string closest(const std::string& word, const std::vector<std::string>& known) {
  std::string best;
  std::size_t best_d = std::string::npos;
  for (const auto& k : known) {
    const std::size_t d = params::edit_distance(word, k);
    if (d < best_d) best_d = d, best = k;
  }
  if (best.empty() || best_d > std::max<std::size_t>(2, best.size() / 3)) return "";
  return best;
}

Options::Options(CLI::App& app, std::string command) : app_(&app), command_(std::move(command)) {}

namespace {
// Words wrapped at 100 columns.
std::string wrap(const std::string& text) {
  std::string out, line, word;
  std::istringstream in(text);
  while (in >> word) {
    if (!line.empty() && line.size() + 1 + word.size() > 100) {
      out += line + "\n";
      line.clear();
    }
    line += (line.empty() ? "" : " ") + word;
  }
  return out + line;
}
}  // namespace

// A sub-command's description is its one-line summary in its parent's list: the paragraph
// goes below its options instead.
void Options::description(const std::string& text) {
  if (app_->get_parent() == nullptr) app_->description(wrap(text));
  else app_->footer(wrap(text) + (app_->get_footer().empty() ? "" : "\n\n" + app_->get_footer()));
}
void Options::footer(const std::string& text) {
  app_->footer((app_->get_footer().empty() ? "" : app_->get_footer() + "\n\n") + wrap(text));
}

void Options::option(const std::string& names, std::string& into, const std::string& value_name,
                     const std::string& help) {
  app_->add_option(names, into, help)->type_name(value_name);
}
void Options::option(const std::string& names, double& into, const std::string& value_name, const std::string& help) {
  app_->add_option(names, into, help)->type_name(value_name);
}
void Options::option(const std::string& names, int& into, const std::string& value_name, const std::string& help) {
  app_->add_option(names, into, help)->type_name(value_name);
}
void Options::choice(const std::string& names, std::string& into, const std::vector<std::string>& choices,
                     const std::string& help) {
  std::string shown;
  for (const auto& c : choices) shown += (shown.empty() ? "" : "|") + c;
  app_->add_option(names, into, help)->type_name(shown)->check(CLI::IsMember(choices));
}
void Options::optional(const std::string& names, std::string& into, const std::string& value_name,
                       const std::string& help) {
  app_->add_option(names, into, help)->type_name("[" + value_name + "]")->expected(0, 1);
}
void Options::list(const std::string& names, std::vector<std::string>& into, const std::string& value_name,
                   const std::string& help) {
  app_->add_option(names, into, help + " (repeatable)")
      ->type_name(value_name)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
}
void Options::pairs(const std::string& names, std::vector<std::string>& into, const std::string& value_names,
                    const std::string& help) {
  app_->add_option(names, into, help + " (repeatable)")
      ->type_name(value_names)
      ->expected(2)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->allow_extra_args(false);
}
void Options::flag(const std::string& names, bool& into, const std::string& help) { app_->add_flag(names, into, help); }
void Options::positional(const std::string& name, std::string& into, const std::string& help, bool required) {
  auto* o = app_->add_option(name, into, help)->type_name("");
  if (required) o->required();
}
void Options::positionals(const std::string& name, std::vector<std::string>& into, const std::string& help,
                          bool required) {
  auto* o = app_->add_option(name, into, help)->type_name("");
  if (required) o->required();
}
Options Options::subcommand(const std::string& name, const std::string& summary) {
  CLI::App* sub = app_->add_subcommand(name, summary);
  configure(*sub);
  return Options(*sub, command_ + " " + name);
}
void Options::require_subcommand() { app_->require_subcommand(1, 1); }
bool Options::chosen() const { return app_->parsed(); }
bool Options::given(const std::string& name) const {
  const CLI::Option* o = app_->get_option_no_throw(name);
  return o != nullptr && o->count() > 0;
}
void Options::fail(const std::string& message) const {
  throw UsageError{"omni " + command_ + ": " + message + see_help(command_)};
}

namespace {
// The command's App, its options declared; `run` receives the function to call once parsed.
std::unique_ptr<CLI::App> build(const Command& command, Run& run) {
  auto app = std::make_unique<CLI::App>(command.summary, "omni " + command.name);
  configure(*app);
  Options o(*app, command.name);
  run = command.define(o);
  return app;
}

// Help of `app` with its full name in the usage line ("Usage: omni bag info ...").
std::string help_of(const CLI::App& app) {
  const CLI::App* parent = app.get_parent();
  return const_cast<CLI::App&>(app).help(parent == nullptr ? "" : full_name(*parent));
}

// The deepest sub-command given (`omni bag info` -> info's App) for help and suggestions.
const CLI::App* deepest(const CLI::App& app) {
  for (const CLI::App* sub : app.get_subcommands())
    if (sub->parsed()) return deepest(*sub);
  return &app;
}
}  // namespace

std::string help_text(const Command& command) {
  Run run;
  auto app = build(command, run);
  return app->help();
}

namespace {
// The usage error for a parse error of `which` (the deepest command given).
UsageError usage_error(const CLI::App& which, const CLI::ParseError& e, const std::vector<std::string>& args) {
  const std::string name = full_name(which);
  const std::string see = " (see '" + name + " --help')";
  // A command of sub-commands given none, or an unknown one: name them.
  const auto subs = which.get_subcommands([](const CLI::App*) { return true; });
  if (!subs.empty()) {
    std::vector<std::string> names;
    std::string list;
    for (const CLI::App* sub : subs) {
      names.push_back(sub->get_name());
      list += (list.empty() ? "" : ", ") + sub->get_name();
    }
    std::string word;
    for (const auto& a : args)
      if (!a.empty() && a[0] != '-') { word = a; break; }
    const std::string hint = word.empty() ? "" : closest(word, names);
    return UsageError{name + ": " + (word.empty() ? "expected a sub-command" : "unknown sub-command '" + word + "'") +
                      (hint.empty() ? "" : "; did you mean '" + hint + "'?") + " (one of: " + list + ")" + see};
  }
  if (dynamic_cast<const CLI::ExtrasError*>(&e) != nullptr) {
    for (const auto& extra : which.remaining()) {
      if (extra.size() > 1 && extra[0] == '-') {
        const std::string hint = suggest_option(which, extra);
        return UsageError{name + ": unknown option '" + extra + "'" +
                          (hint.empty() ? "" : "; did you mean '" + hint + "'?") + see};
      }
      return UsageError{name + ": unexpected argument '" + extra + "'" + see};
    }
  }
  // CLI11's own: "FILE is required", "--log-dir: 1 required DIR missing", "--x: abc not in {...}".
  return UsageError{name + ": " + e.what() + see};
}
}  // namespace

int dispatch(const Command& command, const std::vector<std::string>& args) {
  Run run;
  auto app = build(command, run);
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes them last first
  try {
    app->parse(reversed);
  } catch (const CLI::CallForHelp&) {
    std::fputs(help_of(*deepest(*app)).c_str(), stdout);
    return kExitOk;
  } catch (const CLI::ParseError& e) {
    throw usage_error(*deepest(*app), e, args);
  }
  return run();
}

void make_directory(const Options& o, const std::string& option, const std::string& path) {
  if (path.empty()) return;
  std::string prefix;
  std::size_t at = 0;
  while (at != std::string::npos) {
    at = path.find('/', at + 1);
    prefix = path.substr(0, at);
    if (prefix.empty()) continue;
    struct stat st;
    if (::stat(prefix.c_str(), &st) == 0) {
      if (!S_ISDIR(st.st_mode)) o.fail(option + " " + path + ": " + prefix + " exists and is not a folder");
      continue;
    }
    if (::mkdir(prefix.c_str(), 0777) != 0 && errno != EEXIST)
      o.fail(option + " " + path + ": cannot create the folder " + prefix + ": " + std::strerror(errno));
  }
}

void make_parent_directory(const Options& o, const std::string& option, const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash != std::string::npos && slash > 0) make_directory(o, option, path.substr(0, slash));
}

}  // namespace omni::cli
