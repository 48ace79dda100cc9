// MCAP (https://mcap.dev/spec, format version 0), written and read without a library.
//
// Layout the Writer produces (the one rosbag2's mcap storage plugin writes):
//   magic, Header(profile "ros2"), then in the data section Schema and Channel records
//   as they are added and Chunks of Message records (uncompressed, or zstd / lz4 frames,
//   Options::compression), each chunk followed by its MessageIndex records; Metadata
//   records; DataEnd with the CRC of the data section; the summary section (Schema,
//   Channel, Statistics, ChunkIndex, MetadataIndex groups) and its SummaryOffset
//   records; Footer with the summary CRC; magic.
//
// Crash safety: the file is written as "<path>.active" and renamed to <path> by close()
// only after the summary and footer are on disk, so a file named *.mcap is always
// complete. A chunk goes to the OS as soon as it is full or flush() is called (the
// recorder flushes once a second), so after a crash "<path>.active" holds every closed
// chunk: read() reads it linearly and says that it is incomplete; reindex() (`omni bag
// reindex`) rewrites it into a complete file.
#pragma once

#include <cstdint>
#include <cstdio>
#include <map>
#include <stdexcept>
#include <string>
#include <vector>

namespace omni::bringup::mcap {

class McapError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Schema {
  uint16_t id = 0;
  std::string name;      // "omni_msgs/msg/Reference"
  std::string encoding;  // "ros2idl" | "ros2msg"
  std::string data;      // the definition text
};

struct Channel {
  uint16_t id = 0;
  uint16_t schema_id = 0;
  std::string topic;             // ROS name: "/omni/reference"
  std::string message_encoding;  // "cdr"
  std::map<std::string, std::string> metadata;
};

struct Metadata {
  std::string name;  // "rosbag2"
  std::map<std::string, std::string> metadata;
};

struct Message {
  uint16_t channel_id = 0;
  uint32_t sequence = 0;
  uint64_t log_time = 0;      // ns since epoch
  uint64_t publish_time = 0;  // ns since epoch
  std::vector<uint8_t> data;
};

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc = 0);

// Chunk compression, as the spec names it in Chunk records: "" (none), "zstd", "lz4" (LZ4
// frame format).
enum class Compression { None, Zstd, Lz4 };
std::string compression_name(Compression c);  // "", "zstd", "lz4"
// "none" | "zstd" | "lz4" -> Compression; std::invalid_argument otherwise.
Compression parse_compression(const std::string& name);

class Writer {
 public:
  struct Options {
    std::string library = "omni-rbf";
    size_t chunk_size = 1 << 20;  // bytes of records per chunk before it is written
    Compression compression = Compression::None;
    // The file is written as path + active_suffix and renamed to path by close().
    std::string active_suffix = ".active";
  };
  // Creates "<path>.active" (McapError naming it if it cannot).
  Writer(std::string path, Options options);
  explicit Writer(std::string path) : Writer(std::move(path), Options{}) {}
  // An unclosed writer is closed (summary, footer, rename); errors are printed, not thrown.
  ~Writer();
  Writer(const Writer&) = delete;
  Writer& operator=(const Writer&) = delete;

  uint16_t add_schema(const std::string& name, const std::string& encoding, const std::string& data);
  uint16_t add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                       const std::map<std::string, std::string>& metadata = {});
  void write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time, const uint8_t* data,
             size_t size);
  // A Metadata record (name -> key/value pairs), written to the data section at once and
  // indexed in the summary.
  void add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata);
  // Writes the open chunk (if any) and hands the file to the OS.
  void flush();
  // Finishes the file and renames it into place. Idempotent.
  void close();

  const std::string& path() const { return path_; }
  uint64_t message_count() const { return message_count_; }
  // Bytes written to the file so far plus the open chunk's records (uncompressed).
  uint64_t size() const { return offset_ + chunk_.size(); }
  // Log time span of the messages written so far (0 when fewer than two).
  uint64_t first_log_time() const { return message_count_ ? first_time_ : 0; }
  uint64_t last_log_time() const { return last_time_; }

 private:
  void put(const std::string& bytes);  // to the file, updating the data CRC and offset
  void close_chunk();
  std::string path_, active_;
  Options options_;
  std::FILE* file_ = nullptr;
  uint64_t offset_ = 0;
  uint32_t data_crc_ = 0;
  std::vector<Schema> schemas_;
  std::vector<Channel> channels_;
  struct MetadataInfo {
    uint64_t offset, length;
    std::string name;
  };
  std::vector<MetadataInfo> metadata_;
  // open chunk
  std::string chunk_;
  uint64_t chunk_start_ = 0, chunk_end_ = 0;
  std::map<uint16_t, std::vector<std::pair<uint64_t, uint64_t>>> chunk_index_;  // channel -> (log_time, offset)
  struct ChunkInfo {
    uint64_t start_time, end_time, offset, length;
    std::map<uint16_t, uint64_t> index_offsets;
    uint64_t index_length, size, compressed_size;
  };
  std::vector<ChunkInfo> chunks_;
  std::map<uint16_t, uint64_t> channel_counts_;
  uint64_t message_count_ = 0, first_time_ = UINT64_MAX, last_time_ = 0;
  bool closed_ = false;
};

struct Recording {
  std::string profile, library;
  std::map<uint16_t, Schema> schemas;
  std::map<uint16_t, Channel> channels;
  std::vector<Message> messages;  // in file order (log_time order for our recordings)
  std::vector<Metadata> metadata;
  std::vector<std::string> chunk_compressions;  // per chunk, in file order ("" = none)
  uint64_t file_size = 0;
  bool complete = false;          // DataEnd, summary and footer present and CRCs right
  bool has_summary = false;       // complete with a Statistics record in the summary
  std::string problem;            // why not complete ("" if complete)
};

// Reads a whole file linearly (every record of the data section, chunks included; CRCs
// checked). Throws McapError naming the file if it is not MCAP at all or a record is
// corrupt; a file cut short (a crashed recorder's *.active) is returned with
// complete == false and `problem` saying what is missing.
Recording read(const std::string& path);

// Rewrites a recording that a crash left without its summary (a "<name>.mcap.active", or a
// .mcap cut short) into a complete file that seeking readers open: every record the linear
// read recovers, with the chunks' compression, then summary and footer. The result is
// "<name>.mcap" (written as "<name>.mcap.reindex" and renamed into place; the .active file
// is removed only after that). Returns the path written, or "" when `path` was complete
// already (nothing is touched). McapError naming the file when it is not MCAP, is corrupt,
// or the output exists and is another file.
std::string reindex(const std::string& path);

}  // namespace omni::bringup::mcap
