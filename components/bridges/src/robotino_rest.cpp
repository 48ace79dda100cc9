#include "omni/hardware/robotino_rest.hpp"
#include "http_backend.hpp"

#include <httplib.h>

#include <algorithm>
#include <atomic>
#include <cmath>
#include <chrono>
#include <condition_variable>
#include <cstdio>
#include <nlohmann/json.hpp>
#include <thread>
#include <vector>

namespace omni::hardware {

using Clock = std::chrono::steady_clock;

// ------------------------------------------------------------------ the bridge
namespace {
using Ms = std::chrono::duration<double, std::milli>;

struct RestImpl {
  explicit RestImpl(RobotinoRestConfig c) : config(std::move(c)) {}
  RobotinoRestConfig config;

  mutable std::mutex mutex;
  std::condition_variable wake;  // the drive thread: a stop or fault must go out now
  bool active = false;
  bool urgent = false;
  std::atomic<bool> running{false};
  std::thread drive_thread, safety_thread;
  std::vector<std::thread> drive_workers, odometry_threads;

  // Shared state (under mutex).
  HardwareStatus status;
  Fault fault = Fault::None;
  uint64_t resets = 0;          // reset_fault() calls: a thread backing off retries at once
  Vec3 target = Vec3::Zero();   // robot-frame velocity the controller asks for (before limits)
  bool stop_requested = false;
  // The command in force was followed: its velocity (speed-limited) has been handed out.
  // A command replaced before that, or cut by the speed limits, counts as limited once.
  bool target_reached = true;
  bool watchdog_tripped = false;
  Clock::time_point last_write{};
  bool have_command = false;
  Vec3 sent = Vec3::Zero();     // last velocity POSTed (the newest of those answered)
  uint64_t sent_order = 0;
  // The drive connections' queue: the newest velocity decided, taken by a free connection.
  std::condition_variable post_wake;
  Vec3 handed = Vec3::Zero();   // the last velocity decided (the acceleration limit's previous)
  Vec3 pending = Vec3::Zero();
  uint64_t pending_order = 0, handed_order = 0;
  bool has_pending = false;
  static constexpr int kDriveConnections = 3;
  static constexpr int kOdometryConnections = 2;
  bool have_odometry = false;
  OdometryReading odometry;
  Clock::time_point odometry_acquired{};  // estimated: the middle of its request's round trip
  double poll_interval_ms = 0.0;          // smoothed wall time between new odometry samples
  uint64_t returned_seq = 0;
  bool returned_any = false;
  bool have_odometry_seq = false;
  uint64_t last_odometry_seq = 0, first_odometry_seq = 0;
  double latest_phi = 0.0;
  // One endpoint's run of failed calls (mutex held). It is lost after
  // max_consecutive_failures in a row. When each of them was a timeout (what a lossy link
  // makes: a lost segment waits a TCP retransmission, longer than the request timeout), only
  // once it has gone unanswered for link_loss_ms of robot time while no other endpoint
  // answered either (the link is down), or for endpoint_loss_ms while the others answer (that
  // endpoint is down).
  struct Endpoint {
    int in_a_row = 0;
    bool only_timeouts = true;
    Clock::time_point failing_since{};
    bool lost = false;
    int lost_at = 0;  // in_a_row when it was lost: the back-off doubles from there
    void reset() { *this = Endpoint{}; }
  };
  Endpoint drive_ep, odometry_ep, bumper_ep, distance_ep;
  Clock::time_point last_answer{};  // the newest answer on any endpoint
  void reset_endpoints() {
    for (Endpoint* e : {&drive_ep, &odometry_ep, &bumper_ep, &distance_ep}) e->reset();
  }

  // The link: RFC 6298 smoothing of the answered requests' round trips (wall ms).
  bool have_rtt = false;
  double srtt_ms = 0.0, rttvar_ms = 0.0;
  static constexpr double kServerMarginMs = 20.0;  // the robot's own handling time on top of the link

  // While down: one summary line a second.
  bool down = false;
  Clock::time_point down_since{}, next_summary{};
  uint64_t down_failures = 0, window_failures = 0;
  std::string last_failure;

  std::chrono::nanoseconds wall(double robot_seconds) const {
    return std::chrono::nanoseconds(static_cast<int64_t>(robot_seconds / config.time_scale * 1e9));
  }

  // The timeout every request gets now (mutex held). Before the first answer there is no
  // estimate: the ceiling, as RFC 6298's initial RTO (1 s). With the floor instead, a link
  // slower than it would never be measured (every request a timeout, no sample: Karn).
  double timeout_ms() const {
    const double adaptive = have_rtt ? srtt_ms + 4.0 * rttvar_ms + kServerMarginMs : config.request_timeout_max_ms;
    return std::clamp(adaptive, config.request_timeout_ms, std::max(config.request_timeout_ms, config.request_timeout_max_ms));
  }
  void add_round_trip(double r) {  // mutex held
    if (!have_rtt) {
      have_rtt = true;
      srtt_ms = r;
      rttvar_ms = r / 2.0;
    } else {
      rttvar_ms = 0.75 * rttvar_ms + 0.25 * std::abs(srtt_ms - r);
      srtt_ms = 0.875 * srtt_ms + 0.125 * r;
    }
  }
  // Robot s: the oldest sample read() still uses (mutex held).
  double pose_age_limit() const {
    const double wall_ms = srtt_ms / 2.0 + 4.0 * rttvar_ms + 2.0 * std::max(poll_interval_ms, 1e3 / config.poll_rate / config.time_scale);
    return std::clamp(wall_ms * 1e-3 * config.time_scale, config.min_pose_age, std::max(config.min_pose_age, config.max_pose_age));
  }

  std::unique_ptr<httplib::Client> make_client() const {
    auto c = std::make_unique<httplib::Client>(config.address, config.port);
    c->set_keep_alive(true);
    c->set_tcp_nodelay(true);  // small requests: no Nagle/delayed-ACK stall of 40 ms each
    c->set_connection_timeout(us(config.connect_timeout_ms));
    c->set_read_timeout(us(config.request_timeout_ms));
    c->set_write_timeout(us(config.request_timeout_ms));
    return c;
  }
  static std::chrono::microseconds us(double ms) { return std::chrono::microseconds(static_cast<int64_t>(ms * 1000.0)); }

  // One request with the timeout of the moment; its round trip feeds the estimate when
  // answered. *sent / *received: wall clock around it.
  template <class F>
  httplib::Result request(httplib::Client& client, F call, Clock::time_point* sent = nullptr,
                          Clock::time_point* received = nullptr) {
    double t;
    {
      std::lock_guard<std::mutex> lock(mutex);
      t = timeout_ms();
    }
    client.set_read_timeout(us(t));
    client.set_write_timeout(us(t));
    const auto t0 = Clock::now();
    httplib::Result r = call(client);
    const auto t1 = Clock::now();
    if (r) {
      std::lock_guard<std::mutex> lock(mutex);
      add_round_trip(Ms(t1 - t0).count());
    }
    if (sent) *sent = t0;
    if (received) *received = t1;
    return r;
  }

  // Latch (mutex held): the drive thread sends zero at once when the fault is new.
  void latch(Fault f, const char* why) {
    if (fault != Fault::None) return;  // already latched: nothing new to send
    fault = f;
    ++status.faults_latched;
    if (f == Fault::Bumper) ++status.bumper_stops;
    if (f == Fault::Obstacle) ++status.obstacle_stops;
    if (f == Fault::Communication) ++status.communication_stops;
    std::fprintf(stderr, "robotino_rest: fault %s (%s): stopping the robot\n", fault_name(f), why);
    urgent = true;
    wake.notify_all();
  }

  bool any_lost() const { return drive_ep.lost || odometry_ep.lost || bumper_ep.lost || distance_ep.lost; }

  // Counts a failed call (mutex held).
  void failed(const httplib::Result& r, Endpoint* ep, const char* endpoint) {
    std::string what;
    bool timeout = false;
    if (!r) {
      const auto e = r.error();
      if (e == httplib::Error::Read || e == httplib::Error::ConnectionTimeout || e == httplib::Error::Write) {
        ++status.timeouts;
        timeout = true;
        // No answer in time: a longer round trip than the estimate (Karn: not a sample,
        // but the timeout backs off as TCP's does).
        if (have_rtt) rttvar_ms = std::min(2.0 * rttvar_ms + 1.0, config.request_timeout_max_ms);
      } else {
        ++status.connection_errors;
      }
      what = httplib::to_string(e);
    } else {
      ++status.http_errors;
      what = "status " + std::to_string(r->status);
    }
    count_failure(ep, timeout, endpoint, what);
  }
  void bad_body(bool non_finite, Endpoint* ep, const char* endpoint) {
    if (non_finite) ++status.non_finite; else ++status.malformed;
    count_failure(ep, false, endpoint, non_finite ? "non-finite value" : "malformed answer");
  }
  void count_failure(Endpoint* ep, bool timeout, const char* endpoint, const std::string& what) {
    const auto now = Clock::now();
    if (ep->in_a_row++ == 0) ep->failing_since = now;
    ep->only_timeouts = ep->only_timeouts && timeout;
    last_failure = std::string(endpoint) + ": " + what;
    const auto unanswered = now - ep->failing_since, link_loss = wall(config.link_loss_ms * 1e-3);
    const bool link_down = unanswered >= link_loss && now - last_answer >= link_loss;
    if (!ep->lost && ep->in_a_row >= config.max_consecutive_failures &&
        (!ep->only_timeouts || link_down || unanswered >= wall(config.endpoint_loss_ms * 1e-3))) {
      ep->lost = true;
      ep->lost_at = ep->in_a_row;
    }
    if (ep->lost) latch(Fault::Communication, endpoint);
    if (!down && ep->lost) {
      down = true;
      down_since = now;
      next_summary = now + std::chrono::seconds(1);
      down_failures = window_failures = 0;
      std::fprintf(stderr,
                   "robotino_rest: the robot does not answer (%s, %d in a row): retrying with a back-off of %g ms "
                   "doubling to %g ms, one summary line a second\n",
                   last_failure.c_str(), ep->in_a_row, config.backoff_min_ms, config.backoff_max_ms);
    }
    if (!down) return;
    ++down_failures;
    ++window_failures;
    if (now >= next_summary) {
      std::fprintf(stderr, "robotino_rest: no answer for %.1f s: %llu failed calls in the last second (last %s); fault %s\n",
                   std::chrono::duration<double>(now - down_since).count(), (unsigned long long)window_failures,
                   last_failure.c_str(), fault_name(fault));
      window_failures = 0;
      next_summary = now + std::chrono::seconds(1);
    }
  }
  // A call was answered (mutex held): the endpoint's run of failures ends; the link is up
  // again once no endpoint is lost.
  void answered(Endpoint* ep) {
    ep->reset();
    last_answer = Clock::now();
    if (!down || any_lost()) return;
    down = false;
    std::fprintf(stderr, "robotino_rest: the robot answers again after %.1f s (%llu failed calls meanwhile)%s\n",
                 std::chrono::duration<double>(Clock::now() - down_since).count(), (unsigned long long)down_failures,
                 fault != Fault::None ? (std::string("; fault ") + fault_name(fault) + " stays latched until reset_fault").c_str()
                                      : "");
  }

  // The wait before a thread's next call while its endpoint keeps failing: 0 until it is
  // lost, then backoff_min_ms doubling to backoff_max_ms (wall clock).
  std::chrono::nanoseconds backoff(const Endpoint& ep) const {
    if (!ep.lost) return std::chrono::nanoseconds(0);
    const int over = ep.in_a_row - ep.lost_at;
    const double ms = std::min(config.backoff_max_ms, config.backoff_min_ms * std::ldexp(1.0, std::min(over, 30)));
    return std::chrono::nanoseconds(static_cast<int64_t>(ms * 1e6));
  }
  // Sleeps `d` unless stopped or reset meanwhile (mutex held through `lock`).
  void back_off(std::unique_lock<std::mutex>& lock, std::chrono::nanoseconds d) {
    const uint64_t r = resets;
    wake.wait_for(lock, d, [this, r] { return !running || resets != r; });
  }

  // POSTs one velocity; `order`: its place among the commands handed out (a later one that
  // completed first stays what was sent).
  bool post_velocity(httplib::Client& client, const Vec3& v, uint64_t order = 0) {
    const nlohmann::json body = {v(0), v(1), v(2)};
    const std::string text = body.dump();
    auto r = request(client, [&](httplib::Client& c) { return c.Post("/data/omnidrive", text, "application/json"); });
    std::lock_guard<std::mutex> lock(mutex);
    if (r && r->status == 200) {
      ++status.writes_ok;
      answered(&drive_ep);
      if (order == 0 || order > sent_order) {
        sent = v;
        sent_order = order;
      }
      return true;
    }
    failed(r, &drive_ep, "omnidrive");
    return false;
  }

  // Decides the velocity at every re-send tick and at once on a new command or a stop, and
  // hands it to whichever of the drive connections is free: a POST lost on the link (held
  // up a TCP retransmission timeout on its connection) does not hold up the next one.
  void drive_loop() {
    const auto tick = wall(1.0 / config.resend_rate);
    auto last = Clock::now();
    bool was_zero = true;
    while (running) {
      std::unique_lock<std::mutex> lock(mutex);
      const auto pause = backoff(drive_ep);
      if (pause.count() > 0) back_off(lock, pause);  // unreachable: no tight retry loop
      else wake.wait_for(lock, tick, [this] { return urgent || !running; });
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
      Vec3 v = Vec3::Zero();
      if (halt) {
        if (!was_zero) ++status.zero_commands;  // stops bypass the acceleration limit: zero now, the robot brakes
        target_reached = true;                  // not followed because of the stop, not of a limit
      } else {
        bool limited = false;
        v = limit_velocity(config.limits, target, handed, dt, &limited);
        target_reached = !limited;  // a ramp that gets there within its period is no cut
      }
      was_zero = halt;
      handed = v;
      pending = v;
      pending_order = ++handed_order;
      has_pending = true;
      post_wake.notify_one();
    }
    post_wake.notify_all();
  }

  void drive_worker() {
    auto client = make_client();
    while (true) {
      Vec3 v;
      uint64_t order;
      {
        std::unique_lock<std::mutex> lock(mutex);
        post_wake.wait(lock, [this] { return has_pending || !running; });
        if (!running) return;
        v = pending;
        order = pending_order;
        has_pending = false;
      }
      post_velocity(*client, v, order);
    }
  }

  // Polls every `every` (robot s) starting `offset` later, or back to back when a round
  // trip takes longer; backs off while the endpoint(s) keep failing.
  template <class Poll, class Backoff>
  void poll_loop(Poll poll, Backoff backoff, double every, double offset = 0.0) {
    auto client = make_client();
    const auto tick = wall(every);
    auto next = Clock::now() + wall(offset);
    {
      std::unique_lock<std::mutex> lock(mutex);
      wake.wait_until(lock, next, [this] { return !running; });
    }
    while (running) {
      poll(*client);
      next += tick;
      const auto now = Clock::now();
      if (next < now) next = now;  // a slow answer: no burst of catch-up requests
      std::unique_lock<std::mutex> lock(mutex);
      const auto pause = backoff();
      if (pause.count() > 0) {
        back_off(lock, pause);
        next = Clock::now();
      } else {
        wake.wait_until(lock, next, [this] { return !running; });
      }
    }
  }

  void poll_odometry(httplib::Client& client) {
    Clock::time_point sent, received;
    auto r = request(client, [](httplib::Client& c) { return c.Get("/data/odometry"); }, &sent, &received);
    std::lock_guard<std::mutex> lock(mutex);
    if (!r || r->status != 200) {
      failed(r, &odometry_ep, "odometry");
      return;
    }
    OdometryReading o;
    bool non_finite = false;
    if (!parse_odometry(r->body, &o, &non_finite)) {
      bad_body(non_finite, &odometry_ep, "odometry");
      return;
    }
    answered(&odometry_ep);
    if (have_odometry_seq && o.seq > last_odometry_seq + 1) status.seq_gaps += o.seq - last_odometry_seq - 1;
    if (have_odometry_seq && o.seq <= last_odometry_seq) {
      // Not newer: never used. One the other odometry connection overtook was counted as a
      // gap when the newer one came; it arrived after all.
      if (o.seq > first_odometry_seq && o.seq < last_odometry_seq && status.seq_gaps > 0) --status.seq_gaps;
      return;
    }
    if (!have_odometry_seq) first_odometry_seq = o.seq;
    // The robot sampled it while the request was with it: the middle of the round trip
    // (a symmetric link; the REST answer carries no time of its own).
    const auto acquired = sent + (received - sent) / 2;
    if (have_odometry) {
      const double gap = Ms(acquired - odometry_acquired).count();
      poll_interval_ms = poll_interval_ms == 0.0 ? gap : 0.875 * poll_interval_ms + 0.125 * gap;
    }
    have_odometry_seq = true;
    last_odometry_seq = o.seq;
    odometry = o;
    odometry_acquired = acquired;
    have_odometry = true;
    latest_phi = o.rot;
  }

  void poll_bumper(httplib::Client& client) {
    auto r = request(client, [](httplib::Client& c) { return c.Get("/data/bumper"); });
    std::lock_guard<std::mutex> lock(mutex);
    if (!r || r->status != 200) return failed(r, &bumper_ep, "bumper");
    bool pressed = false;
    if (!parse_bumper(r->body, &pressed)) return bad_body(false, &bumper_ep, "bumper");
    answered(&bumper_ep);
    if (pressed) latch(Fault::Bumper, "bumper pressed");
  }

  void poll_distances(httplib::Client& client) {
    auto r = request(client, [](httplib::Client& c) { return c.Get("/data/distancesensorarray"); });
    std::lock_guard<std::mutex> lock(mutex);
    if (!r || r->status != 200) return failed(r, &distance_ep, "distancesensorarray");
    std::vector<double> d;
    bool non_finite = false;
    if (!parse_distances(r->body, &d, &non_finite)) return bad_body(non_finite, &distance_ep, "distancesensorarray");
    answered(&distance_ep);
    for (double x : d) {
      if (config.min_distance > 0.0 && x < config.min_distance) {
        latch(Fault::Obstacle, "distance sensor below min_distance");
        break;
      }
    }
  }

  // The drive scheduler and its connections; the odometry on connections of its own, each
  // polling at poll_rate / kOdometryConnections, evenly staggered (a GET held up on one
  // leaves the others polling; the robot's seq orders what arrives); bumper and distances
  // on one more.
  void start_threads() {
    running = true;
    handed = sent = Vec3::Zero();
    has_pending = false;
    drive_thread = std::thread([this] { drive_loop(); });
    for (int i = 0; i < kDriveConnections; ++i) drive_workers.emplace_back([this] { drive_worker(); });
    const double every = kOdometryConnections / config.poll_rate;
    for (int i = 0; i < kOdometryConnections; ++i)
      odometry_threads.emplace_back([this, every, i] {
        poll_loop([this](httplib::Client& c) { poll_odometry(c); }, [this] { return backoff(odometry_ep); }, every,
                  every * i / kOdometryConnections);
      });
    if (config.use_bumper || config.use_distance_sensors)
      safety_thread = std::thread([this] {
        poll_loop(
            [this](httplib::Client& c) {
              if (config.use_bumper) poll_bumper(c);
              if (config.use_distance_sensors) poll_distances(c);
            },
            [this] { return std::max(backoff(bumper_ep), backoff(distance_ep)); }, 1.0 / config.poll_rate);
      });
  }

  void stop_threads() {
    {
      std::lock_guard<std::mutex> lock(mutex);
      running = false;
      wake.notify_all();
      post_wake.notify_all();
    }
    for (auto* t : {&drive_thread, &safety_thread})
      if (t->joinable()) t->join();
    for (auto* v : {&drive_workers, &odometry_threads}) {
      for (auto& t : *v)
        if (t.joinable()) t.join();
      v->clear();
    }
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
  // Reach the robot once before starting: a wrong address is an error at activation. Nothing
  // is known of the link yet: this request may take the timeout's ceiling.
  auto client = m.make_client();
  const auto ceiling = RestImpl::us(std::max(m.config.request_timeout_ms, m.config.request_timeout_max_ms));
  client->set_read_timeout(ceiling);
  client->set_write_timeout(ceiling);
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
    m.reset_endpoints();
    m.down = false;
  }
  m.start_threads();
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
  const double age = std::max(0.0, std::chrono::duration<double>(Clock::now() - m.odometry_acquired).count() * m.config.time_scale);
  if (age > m.pose_age_limit()) {
    ++m.status.stale_reads;  // new, but too old to steer by
    ++m.status.too_old;
    return s;
  }
  s.q = Vec3(m.odometry.x, m.odometry.y, m.odometry.rot);
  s.seq = m.odometry.seq;
  s.age = age;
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
  if (m.have_command && !m.stop_requested && !m.target_reached) ++m.status.limited;
  m.stop_requested = c.stop || !finite;
  m.target_reached = false;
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
  m.reset_endpoints();
  ++m.resets;  // a thread backing off tries again now
  m.wake.notify_all();
  m.sent.setZero();  // resume from rest under the acceleration limit
  m.handed.setZero();
}

HardwareStatus RestHttp::status() const {
  auto& m = *impl_;
  std::lock_guard<std::mutex> lock(m.mutex);
  HardwareStatus s = m.status;
  s.fault = m.fault;
  s.link_down = m.down;
  s.round_trip_ms = m.srtt_ms;
  s.round_trip_dev_ms = m.rttvar_ms;
  s.request_timeout_ms = m.timeout_ms();
  s.pose_age_limit = m.pose_age_limit();
  return s;
}

Vec3 RestHttp::sent_velocity() const {
  std::lock_guard<std::mutex> lock(impl_->mutex);
  return impl_->sent;
}

}  // namespace

detail::RestBackend* detail::make_rest_http(const RobotinoRestConfig& config) { return new RestHttp(config); }

}  // namespace omni::hardware
