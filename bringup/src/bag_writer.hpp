// A recording as rosbag2 writes one: MCAP files with the ROS 2 profile, a channel per topic
// carrying offered_qos_profiles, a Metadata record "rosbag2", and (with a size or duration
// limit) split into numbered files FILE_0.mcap, FILE_1.mcap, ... as `ros2 bag record
// --max-bag-size/--max-bag-duration` does. Not thread-safe: the recorder holds its lock.
#pragma once

#include <cstdint>
#include <map>
#include <memory>
#include <string>
#include <vector>

#include "omni/bringup/mcap.hpp"

namespace omni::bringup {

struct BagTopic {
  std::string name;                  // "/omni/reference"
  std::string type;                  // "omni_msgs/msg/Reference"
  std::string offered_qos_profiles;  // YAML (offered_qos_profiles_yaml)
};

class BagWriter {
 public:
  struct Options {
    mcap::Compression compression = mcap::Compression::None;
    std::string schema_encoding = "ros2msg";  // or "ros2idl"
    uint64_t max_bytes = 0;                   // split when a file reaches this size (0: never)
    uint64_t max_duration_ns = 0;             // split when a file spans this much log time (0: never)
  };
  // `path` "run.mcap": the file, or with a limit run_0.mcap, run_1.mcap, ...
  BagWriter(std::string path, Options options);
  ~BagWriter();  // closes (errors printed)
  BagWriter(const BagWriter&) = delete;
  BagWriter& operator=(const BagWriter&) = delete;

  // A topic's index for write(); its channel appears in a file with its first message there.
  size_t add_topic(BagTopic topic);
  void write(size_t topic, uint64_t log_time, uint64_t publish_time, const uint8_t* data, size_t size);
  void flush();
  void close();

  uint64_t message_count() const { return message_count_; }
  const std::vector<std::string>& files() const { return files_; }  // finished and open

 private:
  void open_next();
  void close_current();
  std::string path_;
  Options options_;
  bool split_;
  std::unique_ptr<mcap::Writer> writer_;
  std::vector<BagTopic> topics_;
  std::vector<uint32_t> sequences_;            // per topic, across files
  std::map<size_t, uint16_t> channels_;        // topic -> channel of the open file
  std::map<size_t, uint64_t> counts_;          // topic -> messages in the open file
  std::map<std::string, uint16_t> schemas_;    // type -> schema of the open file
  std::vector<std::string> files_;
  uint64_t message_count_ = 0;
  bool closed_ = false;
};

// The "serialized_metadata" of the rosbag2 Metadata record: rosbag2's BagMetadata as YAML
// (version 5, Humble's layout), for one file.
struct BagFileSummary {
  std::string file;  // relative path
  uint64_t start_ns = 0, end_ns = 0, message_count = 0;
  std::vector<std::pair<BagTopic, uint64_t>> topics;  // with their message counts
};
std::string bag_metadata_yaml(const BagFileSummary& s);

}  // namespace omni::bringup
