// The omni command line's conventions (issue 20): -h/--help on every command with its options
// one per line, `omni help COMMAND`, --version, "did you mean" for a mistyped command or
// option, usage errors with exit code 2, output folders created when missing.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <fstream>
#include <regex>
#include <sstream>

#include "../support/run_command.hpp"

using omni::test::run_command;

namespace {
const std::string kOmni = OMNI_BIN;
const std::string kSrc = OMNI_SOURCE_DIR;
const std::string kPaper = kSrc + "/config/paper_scenario.yaml";

// The commands `omni help` lists (its "commands:" section).
std::vector<std::string> listed_commands() {
  const auto r = run_command(kOmni + " help");
  std::vector<std::string> names;
  std::istringstream in(r.output);
  std::string line;
  bool in_list = false;
  while (std::getline(in, line)) {
    if (line == "commands:") { in_list = true; continue; }
    if (in_list && line.empty()) break;
    if (in_list) names.push_back(line.substr(2, line.find(' ', 2) - 2));
  }
  return names;
}

std::string fresh_dir(const std::string& name) {
  const std::string d = ::testing::TempDir() + "omni_cli_" + name + "_" + std::to_string(::getpid());
  run_command("rm -rf " + d);
  return d;
}

bool is_dir(const std::string& p) {
  struct stat st;
  return ::stat(p.c_str(), &st) == 0 && S_ISDIR(st.st_mode);
}
}  // namespace

TEST(CliConventions, HelpListsEveryCommand) {
  const auto r = run_command(kOmni + " help");
  EXPECT_EQ(r.exit_code, 0) << r.output;
  const auto names = listed_commands();
  for (const char* c : {"simulate", "report", "launch", "container", "run", "study", "record", "replay", "bag",
                        "security", "robotino-emulator"})
    EXPECT_NE(std::find(names.begin(), names.end(), c), names.end()) << c << " missing from:\n" << r.output;
  EXPECT_EQ(run_command(kOmni + " --help").output, r.output);
  EXPECT_EQ(run_command(kOmni + " -h").exit_code, 0);
  EXPECT_EQ(run_command(kOmni).exit_code, 2);  // no command: usage on stderr
}

TEST(CliConventions, EveryCommandTakesDashHAndDashDashHelpAndListsItsOptionsOnePerLine) {
  const auto names = listed_commands();
  ASSERT_GE(names.size(), 11u);
  for (const auto& c : names) {
    const auto shorth = run_command(kOmni + " " + c + " -h");
    const auto longh = run_command(kOmni + " " + c + " --help");
    const auto helpc = run_command(kOmni + " help " + c);
    EXPECT_EQ(shorth.exit_code, 0) << c << ": " << shorth.output;
    EXPECT_EQ(longh.exit_code, 0) << c << ": " << longh.output;
    EXPECT_EQ(helpc.exit_code, 0) << c << ": " << helpc.output;
    EXPECT_EQ(shorth.output, longh.output) << c;
    EXPECT_EQ(helpc.output, longh.output) << c;  // omni help COMMAND is the command's own help
    EXPECT_NE(longh.output.find("Usage: omni " + c), std::string::npos) << longh.output;
    // An "Options:" list, one option per line, each line starting with the option.
    const auto at = longh.output.find("Options:\n");
    ASSERT_NE(at, std::string::npos) << c << ": " << longh.output;
    std::istringstream in(longh.output.substr(at + 9));
    std::string line;
    int options = 0;
    const std::regex option_line("^  (-[A-Za-z],)?--[a-z][a-z0-9-]*.*");
    while (std::getline(in, line) && !line.empty()) {
      if (line.rfind("  -", 0) == 0) {
        EXPECT_TRUE(std::regex_match(line, option_line)) << c << ": " << line;
        ++options;
      }
    }
    EXPECT_GE(options, 1) << c << ": " << longh.output;
    EXPECT_NE(longh.output.find("  -h,--help"), std::string::npos) << c;
  }
  // Sub-commands have their own help.
  const auto bag_info = run_command(kOmni + " bag info --help");
  EXPECT_EQ(bag_info.exit_code, 0);
  EXPECT_NE(bag_info.output.find("Usage: omni bag info"), std::string::npos) << bag_info.output;
  const auto enclave = run_command(kOmni + " security create-enclave -h");
  EXPECT_NE(enclave.output.find("--subscribe"), std::string::npos) << enclave.output;
}

TEST(CliConventions, VersionIsTheCMakeProjectVersion) {
  std::ifstream in(kSrc + "/CMakeLists.txt");
  std::stringstream ss;
  ss << in.rdbuf();
  std::smatch m;
  const std::string text = ss.str();
  ASSERT_TRUE(std::regex_search(text, m, std::regex("project\\(omni_rbf VERSION ([0-9.]+)")));
  const auto r = run_command(kOmni + " --version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_EQ(r.output.rfind("omni " + m[1].str(), 0), 0u) << r.output;
}

TEST(CliConventions, MistypedCommandsAndOptionsGetADidYouMean) {
  auto r = run_command(kOmni + " lauch bringup/paper_both.yaml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown command 'lauch'; did you mean 'launch'?"), std::string::npos) << r.output;
  EXPECT_LT(r.output.size(), 200u) << "no usage dump: " << r.output;
  r = run_command(kOmni + " simulat --scenario " + kPaper);
  EXPECT_NE(r.output.find("did you mean 'simulate'?"), std::string::npos) << r.output;
  r = run_command(kOmni + " help lauch");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("did you mean 'launch'?"), std::string::npos) << r.output;
  r = run_command(kOmni + " launch " + kSrc + "/bringup/paper_both.yaml --log-dri out");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option '--log-dri'; did you mean '--log-dir'?"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("(see 'omni launch --help')"), std::string::npos) << r.output;
  r = run_command(kOmni + " simulate --scenario " + kPaper + " --controler conventional");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("did you mean '--controller'?"), std::string::npos) << r.output;
  r = run_command(kOmni + " bag inf x.mcap");
  EXPECT_EQ(r.exit_code, 2) << r.output;
  r = run_command(kOmni + " --verison");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("did you mean '--version'?"), std::string::npos) << r.output;
  // Far from everything: no guess.
  r = run_command(kOmni + " launch " + kSrc + "/bringup/paper_both.yaml --zzzzzzzz");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("unknown option '--zzzzzzzz'"), std::string::npos) << r.output;
  EXPECT_EQ(r.output.find("did you mean"), std::string::npos) << r.output;
}

TEST(CliConventions, UsageErrorsNameTheCommandAndExitWith2) {
  auto r = run_command(kOmni + " report a.log");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("omni report: expected two logs"), std::string::npos) << r.output;
  r = run_command(kOmni + " report a.log b.log --from abc");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("omni report: "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("--from"), std::string::npos) << r.output;
  r = run_command(kOmni + " launch");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("FILE is required"), std::string::npos) << r.output;
  r = run_command(kOmni + " simulate --scenario " + kPaper + " --controller fuzzy");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find("--controller must be intelligent, "), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("got 'fuzzy'"), std::string::npos) << r.output;
}

TEST(CliConventions, OutputFoldersAreCreated) {
  const std::string d = fresh_dir("folders");
  const std::string log = d + "/logs/deep/conv.log";
  auto r = run_command(kOmni + " simulate --scenario " + kPaper + " --controller conventional --quiet --log " + log);
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(kOmni + " simulate --scenario " + kPaper + " --controller intelligent --quiet --log " + d + "/i.log");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  r = run_command(kOmni + " report " + log + " " + d + "/i.log --out " + d + "/a/b/report --json");
  ASSERT_EQ(r.exit_code, 0) << r.output;
  EXPECT_TRUE(is_dir(d + "/a/b/report"));
  // A path through a file is refused, naming it.
  std::ofstream(d + "/file") << "x";
  r = run_command(kOmni + " report " + log + " " + d + "/i.log --out " + d + "/file/report");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.output.find(d + "/file exists and is not a folder"), std::string::npos) << r.output;
  run_command("rm -rf " + d);
}
