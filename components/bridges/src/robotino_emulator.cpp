#include "omni/hardware/robotino_emulator.hpp"
#include "http_backend.hpp"

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <cstdarg>
#include <optional>
#include <chrono>
#include <cstdio>
#include <mutex>
#include <nlohmann/json.hpp>
#include <random>
#include <stdexcept>
#include <thread>

namespace omni::hardware {

using Clock = std::chrono::steady_clock;
using model::Vec3;

namespace {
struct EmulatorImpl {
  explicit EmulatorImpl(EmulatorConfig c)
      : config(std::move(c)), plant(config.plant), rng(config.seed), link_rng(config.seed * 2654435761u + 1u) {
    state.q = config.initial_pose;
  }
  EmulatorConfig config;
  sim::WheelSpeedPlant plant;
  httplib::Server server;
  std::thread server_thread, physics_thread;
  std::atomic<bool> running{false};
  int bound_port = 0;

  mutable std::mutex mutex;
  sim::PlantState state;
  Vec3 command = Vec3::Zero();  // robot-frame velocity being driven
  double robot_time = 0.0;      // integrated so far
  double last_command_time = -1.0;
  bool timed_out = false;
  Clock::time_point start_wall;
  std::mt19937 rng;
  std::mt19937 link_rng;  // its own stream: the link's draws do not shift the odometry noise
  uint64_t link_messages = 0, link_drops = 0;
  uint64_t odometry_served = 0, commands = 0, rejected = 0, timeouts = 0, faults_applied = 0;
  std::vector<EmulatorFault> faults;  // remaining
  std::FILE* log = nullptr;
  std::FILE* truth = nullptr;
  double next_truth = 0.0;

  double now_robot() const {
    return std::chrono::duration<double>(Clock::now() - start_wall).count() * config.time_scale;
  }
  static double mono_now() {
    return std::chrono::duration<double>(Clock::now().time_since_epoch()).count();
  }
  void log_line(const char* fmt, ...) __attribute__((format(printf, 2, 3))) {
    if (!log) return;
    va_list ap;
    va_start(ap, fmt);
    std::vfprintf(log, fmt, ap);
    va_end(ap);
    std::fflush(log);
  }

  // The wheel set points that realise a robot-frame velocity: omega = T_r(0)^-1 v.
  Vec3 rpm_for(const Vec3& v) const {
    const Vec3 omega = plant.body_to_wheel0 * v;
    Vec3 rpm;
    for (int i = 0; i < 3; ++i) rpm(i) = sim::wheel_speed_to_motor_rpm(omega(i), config.plant.gear_ratio);
    return rpm;
  }

  void physics_loop() {
    const double h = 1.0 / config.rate;
    while (running) {
      std::this_thread::sleep_for(std::chrono::milliseconds(1));
      std::lock_guard<std::mutex> lock(mutex);
      const double target = now_robot();
      while (robot_time + h <= target) {
        if (!timed_out && last_command_time >= 0.0 && robot_time - last_command_time > config.command_timeout &&
            command != Vec3::Zero()) {
          // The real robot's own safety: no command for 200 ms -> stop.
          timed_out = true;
          ++timeouts;
          command.setZero();
          log_line("timeout %.6f %.6f\n", mono_now(), robot_time);
        }
        sim::rk4_step(plant, state, rpm_for(command), h);
        robot_time += h;
        ++state.period;
        if (truth && robot_time >= next_truth) {
          // The wall time this robot time stands for (the loop may run behind it).
          const double mono = mono_now() - (target - robot_time) / config.time_scale;
          std::fprintf(truth, "pose %.6f %.6f %.9g %.9g %.9g\n", mono, robot_time, state.q(0), state.q(1), state.q(2));
          std::fflush(truth);
          next_truth = robot_time + 0.01 - 1e-9;
        }
      }
    }
  }

  // One message's trip over the emulated link, in wall time (mutex held).
  std::chrono::nanoseconds link_trip() {
    const LinkParams& l = config.link;
    if (!l.active()) return std::chrono::nanoseconds(0);
    std::normal_distribution<double> n(l.latency_ms, l.jitter_ms);
    std::uniform_real_distribution<double> u(0.0, 1.0);
    double ms = l.jitter_ms > 0.0 ? std::max(0.0, n(link_rng)) : l.latency_ms;
    ++link_messages;
    if (l.drop_rate > 0.0 && u(link_rng) < l.drop_rate) {
      ++link_drops;
      ms += std::max(200.0, 2.0 * l.latency_ms + 4.0 * l.jitter_ms);  // TCP's retransmission
    }
    return std::chrono::nanoseconds(static_cast<int64_t>(ms / config.time_scale * 1e6));
  }
  // The request's way to the robot: sleeps it; returns the reply's way back, for reply_trip.
  std::chrono::nanoseconds request_trip() {
    std::chrono::nanoseconds up, down;
    {
      std::lock_guard<std::mutex> lock(mutex);
      up = link_trip();
      down = link_trip();
    }
    if (up.count() > 0) std::this_thread::sleep_for(up);
    return down;
  }
  static void reply_trip(std::chrono::nanoseconds down) {
    if (down.count() > 0) std::this_thread::sleep_for(down);
  }
  // An endpoint behind the link.
  template <class H>
  httplib::Server::Handler linked(H handler) {
    return [this, handler](const httplib::Request& req, httplib::Response& res) {
      const auto down = request_trip();
      handler(req, res);
      reply_trip(down);
    };
  }

  // The reply fault due now for `endpoint`, if any (mutex held); consumes one count.
  std::optional<EmulatorFault> take_fault(const std::string& endpoint) {
    const double t = now_robot();
    for (auto it = faults.begin(); it != faults.end(); ++it) {
      if (it->endpoint != endpoint || it->kind == "bumper" || it->kind == "obstacle" || it->at > t) continue;
      EmulatorFault f = *it;
      if (--it->count <= 0) faults.erase(it);
      ++faults_applied;
      log_line("fault %.6f %.6f %s %s\n", mono_now(), t, f.kind.c_str(), f.endpoint.c_str());
      return f;
    }
    return std::nullopt;
  }
  bool condition_active(const std::string& kind, double* value) const {
    const double t = now_robot();
    for (const auto& f : faults)
      if (f.kind == kind && f.at <= t && t < f.at + f.duration) {
        if (value) *value = f.value;
        return true;
      }
    return false;
  }

  // Applies a reply fault; returns true when the normal answer must not be produced.
  bool apply(const std::optional<EmulatorFault>& f, httplib::Response& res, const std::string& wrong_body) {
    if (!f) return false;
    if (f->kind == "latency") {
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(f->latency_ms * 1000)));
      return false;
    }
    if (f->kind == "drop") {
      // Withhold the answer until the client has given up on it.
      std::this_thread::sleep_for(std::chrono::microseconds(static_cast<int64_t>(f->latency_ms * 1000)));
      res.status = 503;
      return true;
    }
    if (f->kind == "status500") {
      res.status = 500;
      res.set_content("internal error", "text/plain");
      return true;
    }
    if (f->kind == "malformed") {
      res.set_content("[0.5, -0.0, 1.2,", "application/json");
      return true;
    }
    if (f->kind == "wrong_length") {
      res.set_content(wrong_body, "application/json");
      return true;
    }
    return false;  // nan: handled by the endpoint
  }

  void routes() {
    server.Get("/data/odometry", linked([this](const httplib::Request&, httplib::Response& res) {
      std::optional<EmulatorFault> f;
      {
        std::lock_guard<std::mutex> lock(mutex);
        ++odometry_served;  // the robot produced this sample whether or not it arrives
        f = take_fault("odometry");
      }
      if (apply(f, res, "[0.0, 0.0, 0.0, 0.0, 0.0, 0.0]")) return;
      std::lock_guard<std::mutex> lock(mutex);
      std::normal_distribution<double> n(0.0, 1.0);
      const double phi = state.q(2);
      const Vec3 v = model::rotate(-phi, state.q_dot);
      double x = state.q(0) + config.odometry_noise(0) * n(rng);
      const double y = state.q(1) + config.odometry_noise(1) * n(rng);
      const double rot = std::remainder(phi + config.odometry_noise(2) * n(rng), 2.0 * M_PI);
      if (f && f->kind == "nan") x = std::nan("");
      const nlohmann::json j = {x, y, rot, v(0), v(1), v(2), odometry_served};
      res.set_content(j.dump(), "application/json");  // NaN serialises as null, as in JSON it must
    }));
    server.Post("/data/omnidrive", linked([this](const httplib::Request& req, httplib::Response& res) {
      std::optional<EmulatorFault> f;
      {
        std::lock_guard<std::mutex> lock(mutex);
        f = take_fault("omnidrive");
      }
      if (f && f->kind != "latency") {
        apply(f, res, "[]");  // the command is lost
        return;
      }
      apply(f, res, "");
      const auto j = nlohmann::json::parse(req.body, nullptr, false);
      std::lock_guard<std::mutex> lock(mutex);
      bool ok = !j.is_discarded() && j.is_array() && j.size() == 3;
      Vec3 v = Vec3::Zero();
      for (int i = 0; ok && i < 3; ++i) {
        ok = j[i].is_number() && std::isfinite(j[i].get<double>());
        if (ok) v(i) = j[i].get<double>();
      }
      if (!ok) {
        ++rejected;
        res.status = 400;
        res.set_content("expected [vx, vy, omega]", "text/plain");
        return;
      }
      ++commands;
      command = v;
      last_command_time = now_robot();
      timed_out = false;
      log_line("cmd %.6f %.6f %.9g %.9g %.9g\n", mono_now(), last_command_time, v(0), v(1), v(2));
      res.set_content("{}", "application/json");
    }));
    server.Get("/data/bumper", linked([this](const httplib::Request&, httplib::Response& res) {
      std::optional<EmulatorFault> f;
      bool pressed;
      {
        std::lock_guard<std::mutex> lock(mutex);
        f = take_fault("bumper");
        pressed = condition_active("bumper", nullptr);
      }
      if (apply(f, res, "{}")) return;
      res.set_content(nlohmann::json({{"value", pressed}}).dump(), "application/json");
    }));
    server.Get("/data/distancesensorarray", linked([this](const httplib::Request&, httplib::Response& res) {
      std::optional<EmulatorFault> f;
      double near = config.free_distance;
      {
        std::lock_guard<std::mutex> lock(mutex);
        f = take_fault("distancesensorarray");
        condition_active("obstacle", &near);
      }
      if (apply(f, res, "[0.4, 0.4]")) return;
      nlohmann::json j = nlohmann::json::array();
      for (int i = 0; i < 9; ++i) j.push_back(i == 0 ? near : config.free_distance);
      if (f && f->kind == "nan") j[1] = std::nan("");
      res.set_content(j.dump(), "application/json");
    }));
    server.Post("/emulator/fault", [this](const httplib::Request& req, httplib::Response& res) {
      const auto j = nlohmann::json::parse(req.body, nullptr, false);
      try {
        if (j.is_discarded() || !j.is_object() || !j.contains("kind") || !j["kind"].is_string())
          throw std::invalid_argument("expected {\"kind\": ..., ...}");
        EmulatorFault f = parse_emulator_fault(j["kind"].get<std::string>() + ":" +
                                               j.value("endpoint", std::string("odometry")) + ":" +
                                               std::to_string(j.value("count", 1)));
        std::lock_guard<std::mutex> lock(mutex);
        f.at = j.value("at", now_robot());
        f.latency_ms = j.value("latency_ms", f.latency_ms);
        f.duration = j.value("duration", f.duration);
        f.value = j.value("value", f.value);
        faults.push_back(f);
        log_line("inject %.6f %.6f %s %s %d\n", mono_now(), now_robot(), f.kind.c_str(), f.endpoint.c_str(), f.count);
        res.set_content("{}", "application/json");
      } catch (const std::exception& e) {
        res.status = 400;
        res.set_content(e.what(), "text/plain");
      }
    });
    server.Get("/emulator/state", [this](const httplib::Request&, httplib::Response& res) {
      res.set_content(state_json(), "application/json");
    });
  }

  std::string state_json() const {
    std::lock_guard<std::mutex> lock(mutex);
    nlohmann::json j;
    j["robot_time"] = robot_time;
    j["q"] = {state.q(0), state.q(1), state.q(2)};
    j["q_dot"] = {state.q_dot(0), state.q_dot(1), state.q_dot(2)};
    j["command"] = {command(0), command(1), command(2)};
    j["commands"] = commands;
    j["rejected"] = rejected;
    j["timeouts"] = timeouts;
    j["odometry_served"] = odometry_served;
    j["faults_applied"] = faults_applied;
    j["timed_out"] = timed_out;
    j["link_messages"] = link_messages;  // messages over the emulated link (requests and replies)
    j["link_drops"] = link_drops;
    return j.dump();
  }
};

class EmulatorHttp final : public detail::EmulatorBackend {
 public:
  explicit EmulatorHttp(EmulatorConfig config);
  ~EmulatorHttp() override;
  bool start(std::string* error) override;
  void stop() override;
  int port() const override;
  void inject(const EmulatorFault& fault) override;
  std::string state_json() const override;
  double robot_time() const override;
  std::string summary() const override;

 private:
  std::unique_ptr<EmulatorImpl> impl_;
};

EmulatorHttp::EmulatorHttp(EmulatorConfig config) : impl_(std::make_unique<EmulatorImpl>(std::move(config))) {}
EmulatorHttp::~EmulatorHttp() { stop(); }

bool EmulatorHttp::start(std::string* error) {
  auto& m = *impl_;
  if (!m.config.command_log.empty()) {
    m.log = std::fopen(m.config.command_log.c_str(), "w");
    if (!m.log) {
      if (error) *error = "cannot write the command log " + m.config.command_log;
      return false;
    }
  }
  if (!m.config.truth_log.empty()) {
    m.truth = std::fopen(m.config.truth_log.c_str(), "w");
    if (!m.truth) {
      if (error) *error = "cannot write the truth log " + m.config.truth_log;
      return false;
    }
  }
  m.faults = m.config.faults;
  m.routes();
  m.server.set_keep_alive_max_count(1000000);
  // One thread per open connection: the bridge keeps five, and a connection it gave up on
  // (a lost message) holds its thread until the retransmission is served.
  m.server.new_task_queue = [] { return new httplib::ThreadPool(32); };
  m.server.set_tcp_nodelay(true);
  if (m.config.port == 0) {
    m.bound_port = m.server.bind_to_any_port(m.config.host);
  } else {
    m.bound_port = m.server.bind_to_port(m.config.host, m.config.port) ? m.config.port : -1;
  }
  if (m.bound_port <= 0) {
    if (error) *error = "cannot listen on " + m.config.host + ":" + std::to_string(m.config.port);
    return false;
  }
  m.start_wall = Clock::now();
  m.running = true;
  m.physics_thread = std::thread([&m] { m.physics_loop(); });
  m.server_thread = std::thread([&m] { m.server.listen_after_bind(); });
  while (!m.server.is_running()) std::this_thread::sleep_for(std::chrono::milliseconds(1));
  return true;
}

void EmulatorHttp::stop() {
  auto& m = *impl_;
  if (!m.running) return;
  m.running = false;
  m.server.stop();
  if (m.server_thread.joinable()) m.server_thread.join();
  if (m.physics_thread.joinable()) m.physics_thread.join();
  if (m.log) std::fclose(m.log);
  m.log = nullptr;
  if (m.truth) std::fclose(m.truth);
  m.truth = nullptr;
}

int EmulatorHttp::port() const { return impl_->bound_port; }

void EmulatorHttp::inject(const EmulatorFault& fault) {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  impl_->faults.push_back(fault);
}

std::string EmulatorHttp::state_json() const { return impl_->state_json(); }

double EmulatorHttp::robot_time() const { return impl_->now_robot(); }

std::string EmulatorHttp::summary() const {
  auto& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  char buf[512];
  int n = std::snprintf(buf, sizeof buf,
                        "robotino-emulator: %.2f s robot time, %llu commands, %llu rejected, %llu timeout stops, "
                        "%llu odometry samples, %llu faults injected",
                        m.robot_time, (unsigned long long)m.commands, (unsigned long long)m.rejected,
                        (unsigned long long)m.timeouts, (unsigned long long)m.odometry_served,
                        (unsigned long long)m.faults_applied);
  if (m.config.link.active() && n > 0 && n < static_cast<int>(sizeof buf))
    std::snprintf(buf + n, sizeof buf - n, "; link %g +- %g ms each way, %llu of %llu messages dropped and retransmitted",
                  m.config.link.latency_ms, m.config.link.jitter_ms, (unsigned long long)m.link_drops,
                  (unsigned long long)m.link_messages);
  return buf;
}

}  // namespace

detail::EmulatorBackend* detail::make_emulator_http(const EmulatorConfig& config) { return new EmulatorHttp(config); }

}  // namespace omni::hardware
