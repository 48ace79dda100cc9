#include "omni/hardware/robotino_rest.hpp"
#include "http_backend.hpp"

#include <httplib.h>

#include <atomic>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>

namespace omni::hardware {

using Clock = std::chrono::steady_clock;

// ------------------------------------------------------------------ the bridge
namespace {
struct RestImpl {
  explicit RestImpl(RobotinoRestConfig c) : config(std::move(c)) {}
  RobotinoRestConfig config;

  mutable std::mutex mutex;
  std::condition_variable wake;  // the drive thread: a stop or fault must go out now
  bool active = false;
  bool urgent = false;
  std::atomic<bool> running{false};
  std::thread drive_thread, sensor_thread;

  // Shared state (under mutex).
  HardwareStatus status;
  Fault fault = Fault::None;
  Vec3 target = Vec3::Zero();   // robot-frame velocity the controller asks for (before limits)
  bool stop_requested = false;
  bool watchdog_tripped = false;
  Clock::time_point last_write{};
  bool have_command = false;
  Vec3 sent = Vec3::Zero();     // last velocity POSTed
  bool have_odometry = false;
  OdometryReading odometry;
  uint64_t returned_seq = 0;
  bool returned_any = false;
  bool have_odometry_seq = false;
  uint64_t last_odometry_seq = 0;
  double latest_phi = 0.0;
  int failures_drive = 0, failures_odometry = 0, failures_bumper = 0, failures_distance = 0;

  std::chrono::nanoseconds wall(double robot_seconds) const {
    return std::chrono::nanoseconds(static_cast<int64_t>(robot_seconds / config.time_scale * 1e9));
  }

  std::unique_ptr<httplib::Client> make_client() const {
    auto c = std::make_unique<httplib::Client>(config.address, config.port);
    const auto ms = [](double v) { return std::chrono::microseconds(static_cast<int64_t>(v * 1000.0)); };
    c->set_keep_alive(true);
    c->set_tcp_nodelay(true);  // small requests: no Nagle/delayed-ACK stall of 40 ms each
    c->set_connection_timeout(ms(config.connect_timeout_ms));
    c->set_read_timeout(ms(config.request_timeout_ms));
    c->set_write_timeout(ms(config.request_timeout_ms));
    return c;
  }

  // Latch (mutex held).
  void latch(Fault f, const char* why) {
    if (fault == Fault::None) {
      fault = f;
      ++status.faults_latched;
      if (f == Fault::Bumper) ++status.bumper_stops;
      if (f == Fault::Obstacle) ++status.obstacle_stops;
      if (f == Fault::Communication) ++status.communication_stops;
      std::fprintf(stderr, "robotino_rest: fault %s (%s): stopping the robot\n", fault_name(f), why);
    }
    urgent = true;
    wake.notify_all();
  }

  // Counts a failed call (mutex held); returns the consecutive count afterwards.
  void failed(const httplib::Result& r, int* consecutive, const char* endpoint) {
    if (!r) {
      const auto e = r.error();
      if (e == httplib::Error::Read || e == httplib::Error::ConnectionTimeout || e == httplib::Error::Write)
        ++status.timeouts;
      else
        ++status.connection_errors;
    } else {
      ++status.http_errors;
    }
    if (++*consecutive >= config.max_consecutive_failures) latch(Fault::Communication, endpoint);
  }
  void bad_body(bool non_finite, int* consecutive, const char* endpoint) {
    if (non_finite) ++status.non_finite; else ++status.malformed;
    if (++*consecutive >= config.max_consecutive_failures) latch(Fault::Communication, endpoint);
  }

  bool post_velocity(httplib::Client& client, const Vec3& v) {
    const nlohmann::json body = {v(0), v(1), v(2)};
    auto r = client.Post("/data/omnidrive", body.dump(), "application/json");
    std::lock_guard<std::mutex> lock(mutex);
    if (r && r->status == 200) {
      ++status.writes_ok;
      failures_drive = 0;
      sent = v;
      return true;
    }
    failed(r, &failures_drive, "omnidrive");
    return false;
  }

  void drive_loop() {
    auto client = make_client();
    const auto tick = wall(1.0 / config.resend_rate);
    auto last = Clock::now();
    bool was_zero = true;
    while (running) {
      Vec3 v = Vec3::Zero();
      {
        std::unique_lock<std::mutex> lock(mutex);
        wake.wait_for(lock, tick, [this] { return urgent || !running; });
        urgent = false;
        if (!running) break;
        const auto now = Clock::now();
        const double dt = std::chrono::duration<double>(now - last).count() * config.time_scale;
        last = now;
        if (have_command && !watchdog_tripped && now - last_write > wall(config.command_timeout)) {
          watchdog_tripped = true;
          std::fprintf(stderr, "robotino_rest: no fresh wheel command for %.3g s: commanding zero\n",
                       config.command_timeout);
        }
        const bool halt = !active || fault != Fault::None || stop_requested || watchdog_tripped || !have_command;
        if (halt) {
          v.setZero();  // stops bypass the acceleration limit: zero now, the robot brakes
          if (!was_zero) ++status.zero_commands;
        } else {
          bool limited = false;
          v = limit_velocity(config.limits, target, sent, dt, &limited);
          if (limited) ++status.limited;
        }
        was_zero = halt;
      }
      post_velocity(*client, v);
    }
  }

  void sensor_loop() {
    auto client = make_client();
    const auto tick = wall(1.0 / config.poll_rate);
    auto next = Clock::now();
    while (running) {
      poll_odometry(*client);
      if (config.use_bumper) poll_bumper(*client);
      if (config.use_distance_sensors) poll_distances(*client);
      next += tick;
      const auto now = Clock::now();
      if (next < now) next = now;  // a slow answer: no burst of catch-up requests
      std::unique_lock<std::mutex> lock(mutex);
      wake.wait_until(lock, next, [this] { return !running; });
    }
  }

  void poll_odometry(httplib::Client& client) {
    auto r = client.Get("/data/odometry");
    std::lock_guard<std::mutex> lock(mutex);
    if (!r || r->status != 200) {
      failed(r, &failures_odometry, "odometry");
      return;
    }
    OdometryReading o;
    bool non_finite = false;
    if (!parse_odometry(r->body, &o, &non_finite)) {
      bad_body(non_finite, &failures_odometry, "odometry");
      return;
    }
    failures_odometry = 0;
    if (have_odometry_seq && o.seq > last_odometry_seq + 1) status.seq_gaps += o.seq - last_odometry_seq - 1;
    if (have_odometry_seq && o.seq <= last_odometry_seq) return;  // not newer: nothing to use
    have_odometry_seq = true;
    last_odometry_seq = o.seq;
    odometry = o;
    have_odometry = true;
    latest_phi = o.rot;
  }

  void poll_bumper(httplib::Client& client) {
    auto r = client.Get("/data/bumper");
    std::lock_guard<std::mutex> lock(mutex);
    if (!r || r->status != 200) return failed(r, &failures_bumper, "bumper");
    bool pressed = false;
    if (!parse_bumper(r->body, &pressed)) return bad_body(false, &failures_bumper, "bumper");
    failures_bumper = 0;
    if (pressed) latch(Fault::Bumper, "bumper pressed");
  }

  void poll_distances(httplib::Client& client) {
    auto r = client.Get("/data/distancesensorarray");
    std::lock_guard<std::mutex> lock(mutex);
    if (!r || r->status != 200) return failed(r, &failures_distance, "distancesensorarray");
    std::vector<double> d;
    bool non_finite = false;
    if (!parse_distances(r->body, &d, &non_finite)) return bad_body(non_finite, &failures_distance, "distancesensorarray");
    failures_distance = 0;
    for (double x : d) {
      if (config.min_distance > 0.0 && x < config.min_distance) {
        latch(Fault::Obstacle, "distance sensor below min_distance");
        break;
      }
    }
  }

  void stop_threads() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      running = false;
      wake.notify_all();
    }
    if (drive_thread.joinable()) drive_thread.join();
    if (sensor_thread.joinable()) sensor_thread.join();
  }
};

// The bridge behind RobotinoRest (robotino_rest.hpp), created by the module's entry point.
class RestHttp final : public detail::RestBackend {
 public:
  explicit RestHttp(RobotinoRestConfig config);
  ~RestHttp() override;
  bool activate(std::string* error) override;
  void deactivate() override;
  PoseSample read(double time) override;
  void write(const HardwareCommand& command) override;
  void raise_fault(Fault fault) override;
  void reset_fault() override;
  HardwareStatus status() const override;
  Vec3 sent_velocity() const override;

 private:
  std::unique_ptr<RestImpl> impl_;
};

RestHttp::RestHttp(RobotinoRestConfig config) : impl_(std::make_unique<RestImpl>(std::move(config))) {}

RestHttp::~RestHttp() { deactivate(); }

bool RestHttp::activate(std::string* error) {
  auto& m = *impl_;
  if (m.running) return true;
  // Reach the robot once before starting: a wrong address is an error at activation.
  auto client = m.make_client();
  auto r = client->Get("/data/odometry");
  if (!r || r->status != 200) {
    if (error)
      *error = "robotino_rest: no answer from http://" + m.config.address + ":" + std::to_string(m.config.port) +
               "/data/odometry (" + (r ? "status " + std::to_string(r->status) : httplib::to_string(r.error())) + ")";
    return false;
  }
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.active = true;
    m.fault = Fault::None;  // deactivate/activate clears a latched fault
    m.have_command = false;
    m.stop_requested = false;
    m.watchdog_tripped = false;
    m.sent.setZero();
    m.failures_drive = m.failures_odometry = m.failures_bumper = m.failures_distance = 0;
  }
  m.running = true;
  m.drive_thread = std::thread([&m] { m.drive_loop(); });
  m.sensor_thread = std::thread([&m] { m.sensor_loop(); });
  return true;
}

void RestHttp::deactivate() {
  auto& m = *impl_;
  if (!m.running) return;
  m.stop_threads();
  {
    std::lock_guard<std::mutex> lock(m.mutex);
    m.active = false;
    m.fault = Fault::None;
    ++m.status.zero_commands;
  }
  // Zero velocity before returning (a few tries; the robot's own 200 ms timeout is the
  // last line if all of them fail).
  auto client = m.make_client();
  for (int attempt = 0; attempt < 3; ++attempt)
    if (m.post_velocity(*client, Vec3::Zero())) break;
}

PoseSample RestHttp::read(double /*time*/) {
  auto& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  PoseSample s;
  if (!m.have_odometry || (m.returned_any && m.odometry.seq == m.returned_seq)) {
    ++m.status.stale_reads;  // nothing new since the last period: skip, never repeat
    return s;
  }
  s.q = Vec3(m.odometry.x, m.odometry.y, m.odometry.rot);
  s.seq = m.odometry.seq;
  s.valid = true;
  m.returned_seq = m.odometry.seq;
  m.returned_any = true;
  ++m.status.reads_ok;
  return s;
}

void RestHttp::write(const HardwareCommand& c) {
  auto& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  bool finite = true;
  for (int i = 0; i < 3; ++i) finite = finite && std::isfinite(c.wheel_speed_rpm(i));
  m.stop_requested = c.stop || !finite;
  if (!finite) ++m.status.malformed;
  m.target = finite ? rpm_to_robot_velocity(m.config.kinematics, c.wheel_speed_rpm, m.latest_phi) : Vec3::Zero();
  m.last_write = Clock::now();
  m.have_command = true;
  m.watchdog_tripped = false;
  // A new set point goes out now, not at the next re-send tick (that would add up to a
  // quarter of the control period of dead time).
  m.urgent = true;
  m.wake.notify_all();
}

void RestHttp::raise_fault(Fault f) {
  auto& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  m.latch(f, "raised by the bridge");
}

void RestHttp::reset_fault() {
  auto& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  if (m.fault != Fault::None) std::fprintf(stderr, "robotino_rest: fault %s reset\n", fault_name(m.fault));
  m.fault = Fault::None;
  m.failures_drive = m.failures_odometry = m.failures_bumper = m.failures_distance = 0;
  m.sent.setZero();  // resume from rest under the acceleration limit
}

HardwareStatus RestHttp::status() const {
  auto& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  HardwareStatus s = m.status;
  s.fault = m.fault;
  return s;
}

Vec3 RestHttp::sent_velocity() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->sent;
}

}  // namespace

detail::RestBackend* detail::make_rest_http(const RobotinoRestConfig& config) { return new RestHttp(config); }

}  // namespace omni::hardware
