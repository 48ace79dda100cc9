// Foxglove's WebSocket protocol over websocketpp; see omni/foxglove/server.hpp.
#include "omni/foxglove/server.hpp"

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstring>
#include <deque>
#include <mutex>
#include <set>
#include <stdexcept>
#include <thread>

#include <nlohmann/json.hpp>
#include <websocketpp/config/asio_no_tls.hpp>
#include <websocketpp/server.hpp>

namespace omni::foxglove {

namespace {

using WsServer = websocketpp::server<websocketpp::config::asio>;
using Hdl = websocketpp::connection_hdl;
using json = nlohmann::json;

constexpr uint8_t kOpMessageData = 0x01;
constexpr uint8_t kOpTime = 0x02;
constexpr size_t kLatencyBins = 1000000;  // 1 us each, up to 1 s; beyond: the last bin
constexpr int kPumpBatch = 64;            // frames per turn before the socket thread serves others

int64_t steady_ns() {
  return std::chrono::duration_cast<std::chrono::nanoseconds>(std::chrono::steady_clock::now().time_since_epoch())
      .count();
}

void put_le(std::string& s, size_t at, uint64_t v, int bytes) {
  for (int i = 0; i < bytes; ++i) s[at + i] = static_cast<char>((v >> (8 * i)) & 0xff);
}

std::string dump(const json& j) { return j.dump(-1, ' ', false, json::error_handler_t::replace); }

json channel_json(const Channel& c) {
  return {{"id", c.id},           {"topic", c.topic},   {"encoding", c.encoding}, {"schemaName", c.schema_name},
          {"schema", c.schema},   {"schemaEncoding", c.schema_encoding}};
}

// Ops of the protocol this server does not offer (no capability for them).
const std::set<std::string>& unoffered_ops() {
  static const std::set<std::string> ops = {"advertise", "unadvertise", "getParameters", "setParameters",
                                            "subscribeParameterUpdates", "unsubscribeParameterUpdates",
                                            "subscribeConnectionGraph", "unsubscribeConnectionGraph", "fetchAsset",
                                            "serviceCallRequest"};
  return ops;
}

}  // namespace

bool is_ip_address(const std::string& text) {
  boost::system::error_code ec;
  boost::asio::ip::make_address(text, ec);
  return !ec;
}

struct Server::Impl {
  struct Frame {
    std::string bytes;
    bool binary = false;
    bool data = false;        // messageData, time, status: may be dropped; advertise/serverInfo never are
    int64_t enqueued_ns = 0;  // steady clock at send_message() (messageData only)
  };
  struct Client {
    uint64_t id = 0;
    Hdl hdl;
    std::string address;
    std::map<uint32_t, uint32_t> subs;        // subscription id -> channel
    std::map<uint32_t, uint32_t> by_channel;  // channel -> subscription id
    std::deque<Frame> queue;
    size_t queued_bytes = 0, queued_data = 0;
    bool pump_scheduled = false, open = true;
    uint64_t sent = 0, dropped = 0, dropped_reported = 0, bad_input = 0;
  };

  ServerOptions opt;
  Callbacks cb;
  WsServer ws;
  std::thread thread;
  std::atomic<bool> running{false};
  uint16_t port = 0;
  std::string session_id;

  mutable std::mutex m;  // everything below
  std::map<uint32_t, Channel> channels;
  std::map<uint32_t, size_t> subscribers;  // channel -> clients subscribed
  std::map<Hdl, std::shared_ptr<Client>, std::owner_less<Hdl>> clients;
  uint64_t next_client = 1, connections = 0, sent = 0, dropped = 0;
  std::map<std::string, uint64_t> bad;
  std::vector<std::weak_ptr<Client>> pending;  // clients waiting for the batch's flush
  bool flush_armed = false;
  std::unique_ptr<boost::asio::steady_timer> flush_timer;
  std::vector<uint32_t> latency_bins = std::vector<uint32_t>(kLatencyBins, 0);
  uint64_t latency_samples = 0;
  double latency_max_us = 0;

  void log(const std::string& line) {
    if (cb.log) cb.log(line);
  }

  // --- queues (m held) ------------------------------------------------------------------
  void push(const std::shared_ptr<Client>& c, Frame f) {
    if (!c->open) return;
    const bool data = f.data;
    c->queued_bytes += f.bytes.size();
    if (data) ++c->queued_data;
    c->queue.push_back(std::move(f));
    if (data) {
      while (c->queued_data > opt.queue_messages || c->queued_bytes > opt.queue_bytes) {
        auto it = std::find_if(c->queue.begin(), c->queue.end(), [](const Frame& q) { return q.data; });
        if (it == c->queue.end()) break;
        c->queued_bytes -= it->bytes.size();
        --c->queued_data;
        c->queue.erase(it);
        ++c->dropped;
        ++dropped;
      }
    }
    schedule_pump(c);
  }
  void push_json(const std::shared_ptr<Client>& c, const json& j) { push(c, Frame{dump(j), false, false, 0}); }
  // Status messages share the bound of messageData (a client that sends garbage and never
  // reads must not grow its queue without end).
  void status(const std::shared_ptr<Client>& c, int level, const std::string& message) {
    push(c, Frame{dump({{"op", "status"}, {"level", level}, {"message", message}}), false, true, 0});
  }
  void refuse(const std::shared_ptr<Client>& c, const std::string& kind, const std::string& message, int level = 2) {
    ++bad[kind];
    ++c->bad_input;
    status(c, level, message);
    constexpr uint64_t kLogged = 20;  // per client; the rest is counted (and in the summary)
    if (c->bad_input <= kLogged)
      log("client " + std::to_string(c->id) + " (" + c->address + "): " + kind + ": " + message +
          (c->bad_input == kLogged ? " (further bad input from this client is counted, not logged)" : ""));
  }
  // Frames wait up to Options::batch, then every client's are handed over together: one
  // socket write per client per batch rather than one per message (a control step is a burst
  // of messages). m held.
  void schedule_pump(const std::shared_ptr<Client>& c) {
    if (c->pump_scheduled || !running) return;
    c->pump_scheduled = true;
    if (opt.batch.count() == 0) {
      boost::asio::post(ws.get_io_service(), [this, w = std::weak_ptr<Client>(c)] { pump(w); });
      return;
    }
    pending.push_back(c);
    if (flush_armed) return;
    flush_armed = true;
    boost::asio::post(ws.get_io_service(), [this] {
      flush_timer->expires_after(opt.batch);
      flush_timer->async_wait([this](const boost::system::error_code&) { flush(); });
    });
  }
  void flush() {
    std::vector<std::weak_ptr<Client>> due;
    {
      std::lock_guard<std::mutex> lk(m);
      flush_armed = false;
      due.swap(pending);
    }
    for (const auto& w : due) pump(w);
  }
  void record_latency(int64_t enqueued_ns) {
    const double us = static_cast<double>(steady_ns() - enqueued_ns) / 1000.0;
    const size_t bin = std::min<size_t>(kLatencyBins - 1, static_cast<size_t>(std::max(0.0, us)));
    ++latency_bins[bin];
    ++latency_samples;
    latency_max_us = std::max(latency_max_us, us);
  }
  double latency_quantile(double q) const {
    if (latency_samples == 0) return 0;
    const uint64_t want = static_cast<uint64_t>(q * static_cast<double>(latency_samples - 1)) + 1;
    uint64_t seen = 0;
    for (size_t i = 0; i < latency_bins.size(); ++i) {
      seen += latency_bins[i];
      if (seen >= want) return static_cast<double>(i) + 0.5;
    }
    return static_cast<double>(kLatencyBins);
  }

  // --- the socket thread ------------------------------------------------------------------
  // Hands queued frames to websocketpp while it holds less than kSocketHighWater for the
  // client; otherwise looks again in 1 ms (the client is slow, or a burst is on its way).
  void pump(const std::weak_ptr<Client>& w) {
    auto c = w.lock();
    if (!c) return;
    for (int n = 0;; ++n) {
      Frame f;
      {
        std::lock_guard<std::mutex> lk(m);
        if (!c->open || c->queue.empty()) {
          c->pump_scheduled = false;
          return;
        }
        websocketpp::lib::error_code ec;
        auto con = ws.get_con_from_hdl(c->hdl, ec);
        if (ec) {
          c->pump_scheduled = false;
          return;
        }
        if (con->get_buffered_amount() >= kSocketHighWater) {
          ws.set_timer(1, [this, w](const websocketpp::lib::error_code&) { pump(w); });
          return;
        }
        if (n == kPumpBatch) {  // let the socket's writes complete and other clients go
          boost::asio::post(ws.get_io_service(), [this, w] { pump(w); });
          return;
        }
        f = std::move(c->queue.front());
        c->queue.pop_front();
        c->queued_bytes -= f.bytes.size();
        if (f.data) {
          --c->queued_data;
          ++c->sent;
          ++sent;
          if (f.enqueued_ns > 0) record_latency(f.enqueued_ns);
        }
      }
      websocketpp::lib::error_code ec;
      ws.send(c->hdl, f.bytes, f.binary ? websocketpp::frame::opcode::binary : websocketpp::frame::opcode::text, ec);
    }
  }

  bool on_validate(Hdl hdl) {
    auto con = ws.get_con_from_hdl(hdl);
    const auto& protocols = con->get_requested_subprotocols();
    if (std::find(protocols.begin(), protocols.end(), kSubprotocol) != protocols.end()) {
      con->select_subprotocol(kSubprotocol);
      return true;
    }
    {
      std::lock_guard<std::mutex> lk(m);
      ++bad["handshake"];
    }
    con->set_status(websocketpp::http::status_code::bad_request);
    con->set_body(std::string("this server speaks only the subprotocol ") + kSubprotocol + "\n");
    log("refused a connection from " + con->get_remote_endpoint() + ": it did not ask for the subprotocol " +
        kSubprotocol);
    return false;
  }

  void on_http(Hdl hdl) {
    auto con = ws.get_con_from_hdl(hdl);
    con->set_status(websocketpp::http::status_code::ok);
    con->append_header("Content-Type", "text/plain");
    con->set_body(opt.name + ": a Foxglove WebSocket server (" + kSubprotocol +
                  "); open it in Foxglove with \"Open connection\" -> \"Foxglove WebSocket\".\n");
  }

  void on_open(Hdl hdl) {
    auto con = ws.get_con_from_hdl(hdl);
    auto c = std::make_shared<Client>();
    c->hdl = hdl;
    c->address = con->get_remote_endpoint();
    json info = {{"op", "serverInfo"},
                 {"name", opt.name},
                 {"capabilities", opt.time_capability ? json::array({"time"}) : json::array()},
                 {"supportedEncodings", json::array()},
                 {"metadata", opt.metadata},
                 {"sessionId", session_id}};
    {
      std::lock_guard<std::mutex> lk(m);
      c->id = next_client++;
      ++connections;
      clients[hdl] = c;
      push_json(c, info);
      if (!channels.empty()) {
        json list = json::array();
        for (const auto& [id, ch] : channels) list.push_back(channel_json(ch));
        push_json(c, {{"op", "advertise"}, {"channels", list}});
      }
    }
    log("client " + std::to_string(c->id) + " connected from " + c->address);
  }

  void on_close(Hdl hdl) {
    std::shared_ptr<Client> c;
    std::vector<uint32_t> emptied;
    bool too_big = false;
    {
      websocketpp::lib::error_code ec;
      auto con = ws.get_con_from_hdl(hdl, ec);
      if (!ec) too_big = con->get_local_close_code() == websocketpp::close::status::message_too_big;
      std::lock_guard<std::mutex> lk(m);
      auto it = clients.find(hdl);
      if (it == clients.end()) return;
      c = it->second;
      clients.erase(it);
      c->open = false;
      for (const auto& [ch, sub] : c->by_channel) {
        auto s = subscribers.find(ch);
        if (s != subscribers.end() && --s->second == 0) {
          subscribers.erase(s);
          emptied.push_back(ch);
        }
      }
      c->queue.clear();
      if (too_big) {
        ++bad["oversized"];
        ++c->bad_input;
      }
    }
    if (too_big)
      log("client " + std::to_string(c->id) + " (" + c->address + "): oversized: a message larger than " +
          std::to_string(16 * opt.max_client_message_bytes) + " bytes; websocketpp closed the connection (1009)");
    log("client " + std::to_string(c->id) + " (" + c->address + ") closed: sent " + std::to_string(c->sent) +
        ", dropped " + std::to_string(c->dropped) + " (send queue full), bad input " + std::to_string(c->bad_input));
    for (uint32_t ch : emptied)
      if (cb.on_last_unsubscribed) cb.on_last_unsubscribed(ch);
  }

  void on_message(Hdl hdl, WsServer::message_ptr msg) {
    std::vector<uint32_t> first, emptied;
    {
      std::lock_guard<std::mutex> lk(m);
      auto it = clients.find(hdl);
      if (it == clients.end()) return;
      auto c = it->second;
      const std::string& payload = msg->get_payload();
      if (payload.size() > opt.max_client_message_bytes) {
        refuse(c, "oversized", "message of " + std::to_string(payload.size()) + " bytes refused: the limit is " +
                                   std::to_string(opt.max_client_message_bytes) + " bytes");
        return;
      }
      if (msg->get_opcode() == websocketpp::frame::opcode::binary) {
        refuse(c, "binary", "binary client message refused: this server offers no clientPublish or services");
        return;
      }
      const json j = json::parse(payload, nullptr, /*allow_exceptions=*/false);
      if (j.is_discarded() || !j.is_object() || !j.contains("op") || !j["op"].is_string()) {
        refuse(c, "malformed", "malformed message: expected a JSON object with a string \"op\"");
        return;
      }
      const std::string op = j["op"].get<std::string>();
      if (op == "subscribe") {
        if (!j.contains("subscriptions") || !j["subscriptions"].is_array()) {
          refuse(c, "malformed", "malformed subscribe: expected an array \"subscriptions\"");
          return;
        }
        for (const auto& s : j["subscriptions"]) {
          if (!s.is_object() || !s.contains("id") || !s.contains("channelId") || !s["id"].is_number_unsigned() ||
              !s["channelId"].is_number_unsigned() || s["id"].get<uint64_t>() > UINT32_MAX ||
              s["channelId"].get<uint64_t>() > UINT32_MAX) {
            refuse(c, "malformed", "malformed subscription: expected {\"id\": uint32, \"channelId\": uint32}");
            continue;
          }
          const auto id = s["id"].get<uint32_t>();
          const auto ch = s["channelId"].get<uint32_t>();
          if (channels.count(ch) == 0) {
            refuse(c, "unknown_channel", "subscribe " + std::to_string(id) + ": channel " + std::to_string(ch) +
                                             " is not advertised");
            continue;
          }
          if (c->subs.count(id)) {
            refuse(c, "malformed", "subscribe: subscription id " + std::to_string(id) + " is already in use");
            continue;
          }
          if (c->by_channel.count(ch)) {
            refuse(c, "malformed", "subscribe " + std::to_string(id) + ": channel " + std::to_string(ch) +
                                       " is already subscribed (subscription " +
                                       std::to_string(c->by_channel[ch]) + ")");
            continue;
          }
          c->subs[id] = ch;
          c->by_channel[ch] = id;
          if (subscribers[ch]++ == 0) first.push_back(ch);
        }
      } else if (op == "unsubscribe") {
        if (!j.contains("subscriptionIds") || !j["subscriptionIds"].is_array()) {
          refuse(c, "malformed", "malformed unsubscribe: expected an array \"subscriptionIds\"");
          return;
        }
        for (const auto& s : j["subscriptionIds"]) {
          if (!s.is_number_unsigned() || s.get<uint64_t>() > UINT32_MAX) {
            refuse(c, "malformed", "malformed unsubscribe: subscription ids are uint32");
            continue;
          }
          const auto id = s.get<uint32_t>();
          auto sub = c->subs.find(id);
          if (sub == c->subs.end()) {
            refuse(c, "unknown_subscription", "unsubscribe: no subscription " + std::to_string(id), 1);
            continue;
          }
          const uint32_t ch = sub->second;
          c->subs.erase(sub);
          c->by_channel.erase(ch);
          auto n = subscribers.find(ch);
          if (n != subscribers.end() && --n->second == 0) {
            subscribers.erase(n);
            emptied.push_back(ch);
          }
        }
      } else if (unoffered_ops().count(op)) {
        refuse(c, "unsupported_op", "op \"" + op + "\" is not offered by this server (capabilities: " +
                                        std::string(opt.time_capability ? "time" : "none") + ")");
      } else {
        refuse(c, "unknown_op", "unknown op \"" + op.substr(0, 64) + "\"");
      }
    }
    for (uint32_t ch : first)
      if (cb.on_first_subscriber) cb.on_first_subscriber(ch);
    for (uint32_t ch : emptied)
      if (cb.on_last_unsubscribed) cb.on_last_unsubscribed(ch);
  }

  // Once a second: tell each client that drops (and the log) how many since the last time.
  void housekeeping() {
    {
      std::lock_guard<std::mutex> lk(m);
      for (auto& [hdl, c] : clients) {
        if (c->dropped == c->dropped_reported) continue;
        const uint64_t n = c->dropped - c->dropped_reported;
        c->dropped_reported = c->dropped;
        const std::string text = "dropped " + std::to_string(n) + " messages (" + std::to_string(c->dropped) +
                                 " in all): the send queue (" + std::to_string(opt.queue_messages) +
                                 " messages) is full, the client reads too slowly";
        status(c, 1, text);
        log("client " + std::to_string(c->id) + " (" + c->address + "): " + text);
      }
    }
    if (running) ws.set_timer(1000, [this](const websocketpp::lib::error_code& ec) {
      if (!ec) housekeeping();
    });
  }
};

Server::Server(ServerOptions options, Callbacks callbacks) : impl_(std::make_unique<Impl>()) {
  impl_->opt = std::move(options);
  impl_->cb = std::move(callbacks);
  impl_->session_id = std::to_string(std::chrono::system_clock::now().time_since_epoch().count());
}

Server::~Server() { stop(); }

void Server::start() {
  Impl& s = *impl_;
  s.ws.clear_access_channels(websocketpp::log::alevel::all);
  s.ws.clear_error_channels(websocketpp::log::elevel::all);
  s.ws.init_asio();
  s.ws.set_reuse_addr(true);
  s.flush_timer = std::make_unique<boost::asio::steady_timer>(s.ws.get_io_service());
  s.ws.set_max_message_size(16 * s.opt.max_client_message_bytes);
  s.ws.set_socket_init_handler([](Hdl, boost::asio::ip::tcp::socket& sock) {
    boost::system::error_code ec;
    sock.set_option(boost::asio::ip::tcp::no_delay(true), ec);
  });
  s.ws.set_validate_handler([&s](Hdl h) { return s.on_validate(h); });
  s.ws.set_http_handler([&s](Hdl h) { s.on_http(h); });
  s.ws.set_open_handler([&s](Hdl h) { s.on_open(h); });
  s.ws.set_close_handler([&s](Hdl h) { s.on_close(h); });
  s.ws.set_fail_handler([&s](Hdl h) { s.on_close(h); });
  s.ws.set_message_handler([&s](Hdl h, WsServer::message_ptr m) { s.on_message(h, m); });
  const std::string where = s.opt.address + ":" + std::to_string(s.opt.port);
  boost::system::error_code aec;
  const auto address = boost::asio::ip::make_address(s.opt.address, aec);
  if (aec) throw std::runtime_error("foxglove bridge: '" + s.opt.address + "' is not an IP address: " + aec.message());
  const boost::asio::ip::tcp::endpoint endpoint(address, s.opt.port);
  {
    // The OS's reason when the address cannot be bound (websocketpp reports only "Underlying
    // Transport Error"), with the options websocketpp binds with.
    boost::asio::ip::tcp::acceptor probe(s.ws.get_io_service());
    probe.open(endpoint.protocol(), aec);
    if (!aec) probe.set_option(boost::asio::socket_base::reuse_address(true), aec);
    if (!aec) probe.bind(endpoint, aec);
    if (aec) throw std::runtime_error("foxglove bridge: cannot listen on " + where + ": " + aec.message());
  }
  websocketpp::lib::error_code ec;
  s.ws.listen(endpoint, ec);
  if (ec) throw std::runtime_error("foxglove bridge: cannot listen on " + where + ": " + ec.message());
  s.ws.start_accept(ec);
  if (ec) throw std::runtime_error("foxglove bridge: cannot accept on " + where + ": " + ec.message());
  s.port = s.ws.get_local_endpoint(aec).port();
  s.running = true;
  s.ws.set_timer(1000, [&s](const websocketpp::lib::error_code& e) {
    if (!e) s.housekeeping();
  });
  s.thread = std::thread([&s] {
    for (;;) {
      try {
        s.ws.run();
        return;
      } catch (const std::exception& e) {  // a handler threw: say so, keep serving
        s.log(std::string("socket thread: ") + e.what());
      }
    }
  });
}

void Server::stop() {
  Impl& s = *impl_;
  if (!s.running.exchange(false)) return;
  boost::asio::post(s.ws.get_io_service(), [&s] {
    websocketpp::lib::error_code ec;
    s.ws.stop_listening(ec);
    std::vector<Hdl> open;
    {
      std::lock_guard<std::mutex> lk(s.m);
      for (const auto& [h, c] : s.clients) open.push_back(h);
    }
    for (const auto& h : open) s.ws.close(h, websocketpp::close::status::going_away, "server shutting down", ec);
  });
  // Let the closing handshakes go out, then stop the loop.
  const auto until = std::chrono::steady_clock::now() + std::chrono::milliseconds(500);
  while (std::chrono::steady_clock::now() < until) {
    {
      std::lock_guard<std::mutex> lk(s.m);
      if (s.clients.empty()) break;
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  s.ws.stop();
  if (s.thread.joinable()) s.thread.join();
  s.flush_timer.reset();
}

uint16_t Server::port() const { return impl_->port; }

void Server::advertise(const Channel& channel) {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lk(s.m);
  s.channels[channel.id] = channel;
  const json msg = {{"op", "advertise"}, {"channels", json::array({channel_json(channel)})}};
  for (auto& [h, c] : s.clients) s.push_json(c, msg);
}

void Server::unadvertise(uint32_t channel_id) {
  Impl& s = *impl_;
  std::lock_guard<std::mutex> lk(s.m);
  if (s.channels.erase(channel_id) == 0) return;
  s.subscribers.erase(channel_id);
  const json msg = {{"op", "unadvertise"}, {"channelIds", json::array({channel_id})}};
  for (auto& [h, c] : s.clients) {
    auto it = c->by_channel.find(channel_id);
    if (it != c->by_channel.end()) {
      c->subs.erase(it->second);
      c->by_channel.erase(it);
    }
    s.push_json(c, msg);
  }
}

void Server::send_message(uint32_t channel_id, uint64_t timestamp_ns, const uint8_t* payload, size_t size) {
  Impl& s = *impl_;
  const int64_t now = steady_ns();
  std::lock_guard<std::mutex> lk(s.m);
  if (s.subscribers.count(channel_id) == 0) return;
  for (auto& [h, c] : s.clients) {
    auto it = c->by_channel.find(channel_id);
    if (it == c->by_channel.end()) continue;
    Impl::Frame f;
    f.bytes.resize(1 + 4 + 8 + size);
    f.bytes[0] = static_cast<char>(kOpMessageData);
    put_le(f.bytes, 1, it->second, 4);
    put_le(f.bytes, 5, timestamp_ns, 8);
    if (size > 0) std::memcpy(&f.bytes[13], payload, size);
    f.binary = true;
    f.data = true;
    f.enqueued_ns = now;
    s.push(c, std::move(f));
  }
}

void Server::send_time(uint64_t timestamp_ns) {
  Impl& s = *impl_;
  if (!s.opt.time_capability) return;
  std::lock_guard<std::mutex> lk(s.m);
  for (auto& [h, c] : s.clients) {
    Impl::Frame f;
    f.bytes.resize(1 + 8);
    f.bytes[0] = static_cast<char>(kOpTime);
    put_le(f.bytes, 1, timestamp_ns, 8);
    f.binary = true;
    f.data = true;
    s.push(c, std::move(f));
  }
}

bool Server::has_subscribers(uint32_t channel_id) const {
  std::lock_guard<std::mutex> lk(impl_->m);
  return impl_->subscribers.count(channel_id) > 0;
}

ServerStats Server::stats() const {
  const Impl& s = *impl_;
  std::lock_guard<std::mutex> lk(s.m);
  ServerStats st;
  st.connections = s.connections;
  st.sent = s.sent;
  st.dropped = s.dropped;
  st.bad_input = s.bad;
  st.latency_p50_us = s.latency_quantile(0.5);
  st.latency_p99_us = s.latency_quantile(0.99);
  st.latency_max_us = s.latency_max_us;
  st.latency_samples = s.latency_samples;
  for (const auto& [h, c] : s.clients)
    st.clients.push_back({c->id, c->address, c->sent, c->dropped, c->bad_input, c->queue.size(), c->subs.size()});
  return st;
}

}  // namespace omni::foxglove
