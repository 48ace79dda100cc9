// A server of Foxglove's WebSocket protocol (foxglove.websocket.v1, the public specification
// of foxglove/ws-protocol), over websocketpp and Boost.Asio. No DDS: the bridge component
// (foxglove_bridge_component.cpp) tells it which channels exist and hands it the messages.
//
// What it speaks:
//   server -> client: serverInfo (on connect, capability "time"), advertise, unadvertise,
//                     status, messageData (binary op 0x01), time (binary op 0x02);
//   client -> server: subscribe, unsubscribe. Every other op (client publishing, parameters,
//                     services, connection graph, assets) is answered with an error status.
//
// Threads. One thread of its own runs the sockets (Boost.Asio). send_message() and
// send_time() are called from any thread (the bridge's DDS listener threads) and never block
// on a client: they append to each subscribed client's send queue under a short lock and
// return; the socket thread hands each client its queued frames once per batch (5 ms), so a
// control step's burst of messages is one socket write per client. A client's queue is bounded (Options::queue_messages, queue_bytes); when it is full
// the oldest message is dropped for that client and counted, and the client gets a warning
// status once a second while it drops. The socket thread hands a client the next queued
// message only while websocketpp holds less than kSocketHighWater bytes for it, so a client
// that stops reading costs its queue's bound, nothing more.
//
// Bad input never reaches the graph: a frame that is not a JSON object with a known op, a
// subscribe to a channel that is not advertised, a client message larger than
// Options::max_client_message_bytes, a binary frame (client publishing is not offered) get an
// error status naming the problem and are counted (Stats::bad_input, by kind); a message
// larger than 16 x that bound is refused by websocketpp, which closes the connection (1009),
// also counted. A handshake without the subprotocol foxglove.websocket.v1 is refused (400).
#pragma once

#include <chrono>
#include <cstddef>
#include <cstdint>
#include <functional>
#include <map>
#include <memory>
#include <string>
#include <vector>

namespace omni::foxglove {

inline constexpr const char* kSubprotocol = "foxglove.websocket.v1";

// An IPv4 or IPv6 address in numeric form ("127.0.0.1", "0.0.0.0", "::1"): what
// ServerOptions::address takes.
bool is_ip_address(const std::string& text);

struct Channel {
  uint32_t id = 0;
  std::string topic;            // "/omni/state_estimate"
  std::string encoding;         // "cdr"
  std::string schema_name;      // "omni_msgs/msg/StateEstimate"
  std::string schema;           // the ros2msg text
  std::string schema_encoding;  // "ros2msg"
};

struct ServerOptions {
  std::string address = "127.0.0.1";  // the interface to listen on: loopback unless told otherwise
  uint16_t port = 8765;                // 0: any free port (Server::port() tells which)
  std::string name = "omni foxglove_bridge";
  size_t queue_messages = 1000;           // per client
  size_t queue_bytes = 16u << 20;         // per client
  size_t max_client_message_bytes = 64u << 10;
  // How long queued frames wait before they are handed to the sockets together (0: at once).
  std::chrono::microseconds batch{5000};
  bool time_capability = true;
  std::map<std::string, std::string> metadata;  // serverInfo.metadata
};

struct ClientStats {
  uint64_t id = 0;
  std::string address;     // "127.0.0.1:45678"
  uint64_t sent = 0;       // messageData and time frames handed to the socket
  uint64_t dropped = 0;    // dropped from a full send queue
  uint64_t bad_input = 0;  // frames refused with an error status
  size_t queued = 0;
  size_t subscriptions = 0;
};

struct ServerStats {
  uint64_t connections = 0;  // accepted since start
  uint64_t sent = 0;         // messageData and time frames, every client
  uint64_t dropped = 0;
  std::map<std::string, uint64_t> bad_input;  // kind -> count: malformed, unknown_op, unknown_channel,
                                              // unknown_subscription, oversized, binary, handshake
  // steady-clock microseconds from Server::send_message() (the DDS receive) to the frame's
  // hand-over to the socket (websocketpp send), over every messageData frame sent.
  double latency_p50_us = 0, latency_p99_us = 0, latency_max_us = 0;
  uint64_t latency_samples = 0;
  std::vector<ClientStats> clients;  // connected now
};

class Server {
 public:
  struct Callbacks {
    // A channel got its first subscriber / lost its last one. Called on the socket thread
    // with no lock held (the bridge creates or deletes its DDS reader there).
    std::function<void(uint32_t channel)> on_first_subscriber;
    std::function<void(uint32_t channel)> on_last_unsubscribed;
    // A line for the log (client connected, dropping, refused input, closed).
    std::function<void(const std::string&)> log;
  };

  Server(ServerOptions options, Callbacks callbacks);
  ~Server();  // stop()
  Server(const Server&) = delete;
  Server& operator=(const Server&) = delete;

  // Binds and starts the socket thread. Throws std::runtime_error naming the address and port
  // when it cannot listen (port in use, no such address).
  void start();
  void stop();
  uint16_t port() const;  // the bound port

  // Thread-safe. advertise() sends the channel to every client (and to each new one on
  // connect); unadvertise() removes it and its subscriptions.
  void advertise(const Channel& channel);
  void unadvertise(uint32_t channel_id);

  // Thread-safe, never blocks on a client. `payload`: the CDR sample with its encapsulation
  // header, as on DDS; `timestamp_ns`: the messageData timestamp.
  void send_message(uint32_t channel_id, uint64_t timestamp_ns, const uint8_t* payload, size_t size);
  // The time capability: the server's current time (sim time), to every client.
  void send_time(uint64_t timestamp_ns);
  // Whether any client is subscribed to the channel (cheap; the bridge skips decoding otherwise).
  bool has_subscribers(uint32_t channel_id) const;

  ServerStats stats() const;

  // Beyond this many bytes held by websocketpp for a client, its frames wait in its queue.
  static constexpr size_t kSocketHighWater = 256u << 10;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

}  // namespace omni::foxglove
