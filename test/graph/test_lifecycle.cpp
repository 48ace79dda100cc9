// Managed lifecycle: a configured but inactive component publishes nothing; deactivating
// and activating again resumes the run, and the run's log is still the direct runner's.
#include <gtest/gtest.h>

#include <unistd.h>

#include <atomic>
#include <future>
#include <thread>

#include "../support/domain.hpp"
#include "../support/run_command.hpp"
#include "omni/core/container.hpp"

using namespace omni;
using namespace std::chrono_literals;

namespace {
const std::string kPaper = std::string(OMNI_SOURCE_DIR) + "/config/paper_scenario.yaml";

struct Loaded {
  std::unique_ptr<core::Node> node;
  std::unique_ptr<core::Component> component;
};

template <class F>
bool eventually(F f, std::chrono::milliseconds timeout) {
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  while (std::chrono::steady_clock::now() < deadline) {
    if (f()) return true;
    std::this_thread::sleep_for(5ms);
  }
  return f();
}
}  // namespace

TEST(Lifecycle, InactivePublishesNothingAndDeactivateActivateResumes) {
  const std::string dir = ::testing::TempDir() + "omni_lifecycle_" + std::to_string(::getpid());
  omni::test::run_command("rm -rf " + dir + " && mkdir -p " + dir);
  core::ContextOptions co;
  co.domain_id = omni::test::claim_domain();
  co.profile_file = OMNI_LOOPBACK_PROFILE;
  core::Context ctx(co);
  core::TimerService timers(ctx);
  core::ContainerOptions opts;
  opts.param_files = {kPaper};
  opts.ns = "/omni";

  std::map<std::string, Loaded> graph;
  std::atomic<bool> controller_done{false};
  for (const char* plugin : {"trajectory", "plant", "observer", "controller"}) {
    const core::ComponentInfo* info = core::find_component(plugin);
    ASSERT_NE(info, nullptr) << plugin;
    core::NodeOptions no;
    no.log_dir = dir;
    no.sibling_params = [&opts](const std::string& n) { return core::node_parameters(opts, n); };
    Loaded l{std::make_unique<core::Node>(ctx, timers, plugin, opts.ns, core::node_parameters(opts, plugin), no),
             info->create()};
    if (std::string(plugin) == "controller") l.node->set_on_finished([&] { controller_done = true; });
    l.component->on_configure(*l.node);
    l.node->set_state(core::LifecycleState::Inactive);
    graph[plugin] = std::move(l);
  }
  auto apply = [&](const char* plugin, bool activate) {  // on the executor thread
    Loaded& l = graph[plugin];
    if (activate) {
      l.node->set_state(core::LifecycleState::Active);
      l.component->on_activate();
    } else {
      l.node->set_state(core::LifecycleState::Inactive);
      l.component->on_deactivate();
    }
  };
  auto transition = [&](const char* plugin, bool activate) {
    std::promise<void> done;
    ctx.post([&] {
      apply(plugin, activate);
      done.set_value();
    });
    done.get_future().wait();
  };

  // The simulator is deactivated from the executor at the 200th controller_status: a
  // transition posted from the test thread once it had seen 200 could come after the
  // remaining 400 steps, which take only a few ms in one process.
  std::atomic<long> poses{0}, statuses{0};
  std::promise<void> paused;
  auto pose_sub = ctx.create_subscription<omni_msgs::msg::MeasuredPose>(
      "rt/omni/measured_pose", [&](const omni_msgs::msg::MeasuredPose&, const core::MessageInfo&) { ++poses; });
  auto status_sub = ctx.create_subscription<omni_msgs::msg::ControllerStatus>(
      "rt/omni/controller_status", [&](const omni_msgs::msg::ControllerStatus&, const core::MessageInfo&) {
        if (++statuses == 200)
          ctx.post([&] {
            apply("plant", false);
            paused.set_value();
          });
      });
  std::thread spinner([&] { ctx.spin(); });

  for (const char* p : {"trajectory", "observer", "controller"}) transition(p, true);
  std::this_thread::sleep_for(400ms);
  EXPECT_EQ(poses.load(), 0) << "the configured but inactive simulator published";
  EXPECT_EQ(statuses.load(), 0);
  EXPECT_EQ(graph["plant"].node->state(), core::LifecycleState::Inactive);

  transition("plant", true);
  ASSERT_EQ(paused.get_future().wait_for(10s), std::future_status::ready) << "200 steps did not come";
  // Deliveries of poses published before the deactivation may still be queued behind it:
  // let the executor drain them, then nothing more may come.
  std::promise<void> drained;
  ctx.post([&] { drained.set_value(); });
  drained.get_future().wait();
  const long frozen = poses.load();
  std::this_thread::sleep_for(400ms);  // longer than the retransmission timeout (200 ms)
  EXPECT_EQ(poses.load(), frozen) << "a deactivated simulator kept publishing";
  EXPECT_LT(statuses.load(), 600);

  transition("plant", true);
  ASSERT_TRUE(eventually([&] { return controller_done.load(); }, 20s)) << "the run did not resume";
  ctx.shutdown();
  spinner.join();
  timers.stop();
  for (auto& [name, l] : graph) l.component->on_shutdown();

  const auto direct = omni::test::run_command(std::string(OMNI_BIN) + " simulate --quiet --scenario " + kPaper +
                                              " --log " + dir + "/direct.log");
  ASSERT_EQ(direct.exit_code, 0) << direct.output;
  EXPECT_EQ(omni::test::run_command("cmp " + dir + "/direct.log " + dir + "/omni.log").exit_code, 0)
      << "the paused and resumed run differs from the direct runner";
}
