// Two DDS participants in one process (a container with the Foxglove bridge's own Context, a
// Python tool with two, a test's raw writer) under a storm of liveliness assertions, in a
// child process (liveliness_stress): through omni::core::Context they keep matching new
// endpoints; with Fast DDS 2.9.1's own library settings the same storm deadlocks them, which
// is why the middleware changes those settings (participant.cpp,
// avoid_builtin_intraprocess_deadlock). The second test shows that the storm reproduces the
// deadlock, so the first one would see it; if a Fast DDS release fixes it, the second fails
// and says so.
#include <gtest/gtest.h>

#include <string>

#include "../support/run_command.hpp"
#include "mw_test_util.hpp"

namespace {

std::string stress(const std::string& mode) {
  const char* profile = std::getenv("OMNI_FASTDDS_PROFILE");
  return "OMNI_FASTDDS_PROFILE='" + std::string(profile != nullptr && *profile != '\0' ? profile : OMNI_TEST_FASTDDS_PROFILE) +
         "' ROS_DOMAIN_ID=" + std::to_string(omni::test::test_domain_id()) + " " + OMNI_TEST_LIVELINESS_STRESS + " " + mode +
         " 3 2>&1";
}

}  // namespace

TEST(TwoParticipants, OneProcessUnderALivelinessStormKeepsMatchingNewEndpoints) {
  const auto r = omni::test::run_command(stress("omni"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("probe matched after"), std::string::npos) << r.output;
}

// A raw Fast DDS process that loads the project's profile file gets the same setting from it.
TEST(TwoParticipants, RawFastDdsWithTheProfilesLibrarySettingsKeepsMatching) {
  const auto r = omni::test::run_command(stress("fastdds-profile"));
  EXPECT_EQ(r.exit_code, 0) << r.output;
  EXPECT_NE(r.output.find("intraprocess delivery not FULL"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("probe matched after"), std::string::npos) << r.output;
}

TEST(TwoParticipants, FastDdsOwnSettingsDeadlockUnderTheSameStorm) {
  const auto r = omni::test::run_command(stress("fastdds"));
  EXPECT_EQ(r.exit_code, 1) << "Fast DDS no longer deadlocks two participants of one process under the storm: "
                               "avoid_builtin_intraprocess_deadlock() in components/core/src/participant.cpp may go\n"
                            << r.output;
  EXPECT_NE(r.output.find("intraprocess delivery FULL"), std::string::npos) << r.output;
  EXPECT_NE(r.output.find("deadlocked"), std::string::npos) << r.output;
}
