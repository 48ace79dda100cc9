// Recordings in rosbag2's layout; see bag_writer.hpp.
#include "bag_writer.hpp"

#include <cstdio>

#include "mcap_ros.hpp"

namespace omni::bringup {

namespace {

// A YAML double-quoted scalar (offered_qos_profiles is a YAML document inside a string).
std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\', out += c;
    else if (c == '\n') out += "\\n";
    else out += c;
  }
  return out + "\"";
}

std::string base_name(const std::string& p) {
  const auto slash = p.rfind('/');
  return slash == std::string::npos ? p : p.substr(slash + 1);
}

}  // namespace

std::string bag_metadata_yaml(const BagFileSummary& s) {
  const uint64_t duration = s.end_ns >= s.start_ns ? s.end_ns - s.start_ns : 0;
  std::string y = "version: 5\nstorage_identifier: mcap\n";
  y += "duration:\n  nanoseconds: " + std::to_string(duration) + "\n";
  y += "starting_time:\n  nanoseconds_since_epoch: " + std::to_string(s.start_ns) + "\n";
  y += "message_count: " + std::to_string(s.message_count) + "\n";
  y += "topics_with_message_count:\n";
  for (const auto& [t, n] : s.topics) {
    y += "  - topic_metadata:\n      name: " + t.name + "\n      type: " + t.type +
         "\n      serialization_format: cdr\n      offered_qos_profiles: " + quoted(t.offered_qos_profiles) +
         "\n    message_count: " + std::to_string(n) + "\n";
  }
  if (s.topics.empty()) y += "  []\n";
  // Chunk compression is a storage setting of the MCAP plugin, not rosbag2's file or
  // message compression: rosbag2 leaves these empty for it too.
  y += "compression_format: \"\"\ncompression_mode: \"\"\n";
  y += "relative_file_paths:\n  - " + s.file + "\n";
  y += "files:\n  - path: " + s.file + "\n    starting_time:\n      nanoseconds_since_epoch: " +
       std::to_string(s.start_ns) + "\n    duration:\n      nanoseconds: " + std::to_string(duration) +
       "\n    message_count: " + std::to_string(s.message_count) + "\n";
  return y;
}

BagWriter::BagWriter(std::string path, Options options)
    : path_(std::move(path)), options_(std::move(options)),
      split_(options_.max_bytes > 0 || options_.max_duration_ns > 0) {
  schema_text("rosgraph_msgs/msg/Clock", options_.schema_encoding);  // checks the encoding early
  open_next();
}

BagWriter::~BagWriter() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omni: %s\n", e.what());
  }
}

void BagWriter::open_next() {
  std::string file = path_;
  if (split_) {
    const std::string ext = ".mcap";
    const bool has_ext = file.size() > ext.size() && file.compare(file.size() - ext.size(), ext.size(), ext) == 0;
    const std::string stem = has_ext ? file.substr(0, file.size() - ext.size()) : file;
    file = stem + "_" + std::to_string(files_.size()) + ext;
  }
  mcap::Writer::Options o;
  o.compression = options_.compression;
  writer_ = std::make_unique<mcap::Writer>(file, o);
  files_.push_back(file);
  channels_.clear();
  counts_.clear();
  schemas_.clear();
}

void BagWriter::close_current() {
  if (!writer_) return;
  BagFileSummary s;
  s.file = base_name(writer_->path());
  s.start_ns = writer_->first_log_time();
  s.end_ns = writer_->last_log_time();
  s.message_count = writer_->message_count();
  for (const auto& [topic, n] : counts_) s.topics.emplace_back(topics_[topic], n);
  // Humble's recorder writes ROS_DISTRO; later ones the BagMetadata YAML: both here.
  writer_->add_metadata("rosbag2", {{"ROS_DISTRO", "humble"}, {"serialized_metadata", bag_metadata_yaml(s)}});
  writer_->close();
  writer_.reset();
}

size_t BagWriter::add_topic(BagTopic topic) {
  topics_.push_back(std::move(topic));
  sequences_.push_back(0);
  return topics_.size() - 1;
}

void BagWriter::write(size_t topic, uint64_t log_time, uint64_t publish_time, const uint8_t* data, size_t size) {
  if (closed_) throw mcap::McapError(path_ + ": write after close");
  if (split_ && writer_->message_count() > 0 &&
      ((options_.max_bytes > 0 && writer_->size() >= options_.max_bytes) ||
       (options_.max_duration_ns > 0 && log_time >= writer_->first_log_time() &&
        log_time - writer_->first_log_time() >= options_.max_duration_ns))) {
    close_current();
    open_next();
  }
  auto ch = channels_.find(topic);
  if (ch == channels_.end()) {  // channels appear with their first message, as in ros2 bag
    const BagTopic& t = topics_.at(topic);
    auto s = schemas_.find(t.type);
    if (s == schemas_.end())
      s = schemas_
              .emplace(t.type, writer_->add_schema(t.type, options_.schema_encoding,
                                                   schema_text(t.type, options_.schema_encoding)))
              .first;
    ch = channels_.emplace(topic, writer_->add_channel(s->second, t.name, "cdr",
                                                       {{"offered_qos_profiles", t.offered_qos_profiles}}))
             .first;
  }
  writer_->write(ch->second, sequences_[topic]++, log_time, publish_time, data, size);
  ++counts_[topic];
  ++message_count_;
}

void BagWriter::flush() {
  if (writer_) writer_->flush();
}

void BagWriter::close() {
  if (closed_) return;
  closed_ = true;
  close_current();
}

}  // namespace omni::bringup
