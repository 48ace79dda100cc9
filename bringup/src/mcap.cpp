// MCAP writer and linear reader; see omni/bringup/mcap.hpp and https://mcap.dev/spec.
#include "omni/bringup/mcap.hpp"

#include <algorithm>
#include <array>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <iterator>
#include <unistd.h>

#include <lz4frame.h>
#include <zstd.h>

namespace omni::bringup::mcap {

namespace {

constexpr char kMagic[] = "\x89MCAP0\r\n";  // 8 bytes
constexpr size_t kMagicSize = 8;

enum Op : uint8_t {
  kHeader = 0x01,
  kFooter = 0x02,
  kSchema = 0x03,
  kChannel = 0x04,
  kMessage = 0x05,
  kChunk = 0x06,
  kMessageIndex = 0x07,
  kChunkIndex = 0x08,
  kStatistics = 0x0B,
  kMetadata = 0x0C,
  kMetadataIndex = 0x0D,
  kSummaryOffset = 0x0E,
  kDataEnd = 0x0F,
};

// Little-endian encoders (every MCAP integer is LE).
void u8(std::string& s, uint8_t v) { s.push_back(static_cast<char>(v)); }
void u16(std::string& s, uint16_t v) { for (int i = 0; i < 2; ++i) s.push_back(static_cast<char>(v >> (8 * i))); }
void u32(std::string& s, uint32_t v) { for (int i = 0; i < 4; ++i) s.push_back(static_cast<char>(v >> (8 * i))); }
void u64(std::string& s, uint64_t v) { for (int i = 0; i < 8; ++i) s.push_back(static_cast<char>(v >> (8 * i))); }
void str(std::string& s, const std::string& v) {
  u32(s, static_cast<uint32_t>(v.size()));
  s += v;
}
void str_map(std::string& s, const std::map<std::string, std::string>& m) {
  std::string body;
  for (const auto& [k, v] : m) { str(body, k); str(body, v); }
  u32(s, static_cast<uint32_t>(body.size()));
  s += body;
}
std::string record(uint8_t op, const std::string& body) {
  std::string r;
  u8(r, op);
  u64(r, body.size());
  r += body;
  return r;
}
std::string schema_record(const Schema& sc) {
  std::string b;
  u16(b, sc.id);
  str(b, sc.name);
  str(b, sc.encoding);
  str(b, sc.data);  // Bytes with a uint32 length: same layout as a string
  return record(kSchema, b);
}
std::string channel_record(const Channel& c) {
  std::string b;
  u16(b, c.id);
  u16(b, c.schema_id);
  str(b, c.topic);
  str(b, c.message_encoding);
  str_map(b, c.metadata);
  return record(kChannel, b);
}

std::string metadata_record(const Metadata& m) {
  std::string b;
  str(b, m.name);
  str_map(b, m.metadata);
  return record(kMetadata, b);
}

std::string compress(Compression c, const std::string& in, const std::string& what) {
  std::string out;
  if (c == Compression::Zstd) {
    out.resize(ZSTD_compressBound(in.size()));
    // Level 1: rosbag2's mcap default preset ("fastwrite"-like) keeps up with a recorder.
    const size_t n = ZSTD_compress(&out[0], out.size(), in.data(), in.size(), 1);
    if (ZSTD_isError(n)) throw McapError(what + ": zstd compression failed: " + ZSTD_getErrorName(n));
    out.resize(n);
  } else if (c == Compression::Lz4) {
    out.resize(LZ4F_compressFrameBound(in.size(), nullptr));
    const size_t n = LZ4F_compressFrame(&out[0], out.size(), in.data(), in.size(), nullptr);
    if (LZ4F_isError(n)) throw McapError(what + ": lz4 compression failed: " + LZ4F_getErrorName(n));
    out.resize(n);
  } else {
    out = in;
  }
  return out;
}

// The uncompressed records of a chunk (exactly `size` bytes, else McapError).
std::vector<uint8_t> decompress(const std::string& compression, const uint8_t* p, size_t n, uint64_t size,
                                const std::string& where) {
  std::vector<uint8_t> out(size);
  if (compression == "zstd") {
    const size_t got = ZSTD_decompress(out.data(), out.size(), p, n);
    if (ZSTD_isError(got)) throw McapError(where + ": zstd chunk is corrupt: " + ZSTD_getErrorName(got));
    if (got != size) throw McapError(where + ": zstd chunk holds " + std::to_string(got) + " bytes, not " + std::to_string(size));
  } else if (compression == "lz4") {
    LZ4F_dctx* ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) throw McapError(where + ": lz4: no context");
    size_t in_pos = 0, out_pos = 0, rc = 1;
    while (rc != 0 && in_pos < n) {
      size_t in_len = n - in_pos, out_len = out.size() - out_pos;
      rc = LZ4F_decompress(ctx, out.data() + out_pos, &out_len, p + in_pos, &in_len, nullptr);
      if (LZ4F_isError(rc)) {
        LZ4F_freeDecompressionContext(ctx);
        throw McapError(where + ": lz4 chunk is corrupt: " + LZ4F_getErrorName(rc));
      }
      in_pos += in_len;
      out_pos += out_len;
      if (in_len == 0 && out_len == 0) break;
    }
    LZ4F_freeDecompressionContext(ctx);
    if (rc != 0 || out_pos != size) throw McapError(where + ": lz4 chunk is truncated or of the wrong size");
  } else {
    throw McapError(where + ": chunk compression '" + compression + "' is not supported (none, zstd, lz4)");
  }
  return out;
}

// Bounds-checked little-endian decoder over one record body.
class Cursor {
 public:
  Cursor(const uint8_t* p, size_t n, const std::string& what) : p_(p), n_(n), what_(what) {}
  template <class T>
  T num() {
    need(sizeof(T));
    T v = 0;
    for (size_t i = 0; i < sizeof(T); ++i) v |= static_cast<T>(static_cast<T>(p_[pos_ + i]) << (8 * i));
    pos_ += sizeof(T);
    return v;
  }
  std::string str() {
    const uint32_t n = num<uint32_t>();
    need(n);
    std::string s(reinterpret_cast<const char*>(p_ + pos_), n);
    pos_ += n;
    return s;
  }
  std::map<std::string, std::string> str_map() {
    const uint32_t n = num<uint32_t>();
    need(n);
    Cursor inner(p_ + pos_, n, what_);
    pos_ += n;
    std::map<std::string, std::string> m;
    while (inner.left() > 0) {
      std::string k = inner.str();
      m[k] = inner.str();
    }
    return m;
  }
  const uint8_t* here() const { return p_ + pos_; }
  size_t left() const { return n_ - pos_; }
  void skip(size_t n) { need(n); pos_ += n; }

 private:
  void need(size_t n) const {
    if (n > n_ - pos_) throw McapError(what_ + ": record is truncated");
  }
  const uint8_t* p_;
  size_t n_, pos_ = 0;
  std::string what_;
};

}  // namespace

uint32_t crc32(const uint8_t* data, size_t size, uint32_t crc) {
  // CRC-32 (ISO-HDLC, reflected polynomial 0xEDB88320), as the spec requires; the table
  // is built once.
  static const auto table = [] {
    std::array<uint32_t, 256> t{};
    for (uint32_t i = 0; i < 256; ++i) {
      uint32_t c = i;
      for (int k = 0; k < 8; ++k) c = (c & 1) ? 0xEDB88320u ^ (c >> 1) : c >> 1;
      t[i] = c;
    }
    return t;
  }();
  crc = ~crc;
  for (size_t i = 0; i < size; ++i) crc = table[(crc ^ data[i]) & 0xFF] ^ (crc >> 8);
  return ~crc;
}

std::string compression_name(Compression c) {
  switch (c) {
    case Compression::Zstd: return "zstd";
    case Compression::Lz4: return "lz4";
    default: return "";
  }
}

Compression parse_compression(const std::string& name) {
  if (name == "none" || name.empty()) return Compression::None;
  if (name == "zstd") return Compression::Zstd;
  if (name == "lz4") return Compression::Lz4;
  throw std::invalid_argument("compression '" + name + "' is not one of none, zstd, lz4");
}

// ---------------------------------------------------------------------------
// Writer

Writer::Writer(std::string path, Options options)
    : path_(std::move(path)), active_(path_ + options.active_suffix), options_(std::move(options)) {
  file_ = std::fopen(active_.c_str(), "wb");
  if (file_ == nullptr) throw McapError(active_ + ": cannot create the recording: " + std::strerror(errno));
  put(std::string(kMagic, kMagicSize));
  std::string h;
  str(h, "ros2");  // profile: ROS 2 conventions (cdr messages, ros2msg/ros2idl schemas)
  str(h, options_.library);
  put(record(kHeader, h));
}

Writer::~Writer() {
  try {
    close();
  } catch (const std::exception& e) {
    std::fprintf(stderr, "omni: %s\n", e.what());
  }
}

void Writer::put(const std::string& bytes) {
  if (std::fwrite(bytes.data(), 1, bytes.size(), file_) != bytes.size())
    throw McapError(active_ + ": write failed: " + std::strerror(errno));
  data_crc_ = crc32(reinterpret_cast<const uint8_t*>(bytes.data()), bytes.size(), data_crc_);
  offset_ += bytes.size();
}

uint16_t Writer::add_schema(const std::string& name, const std::string& encoding, const std::string& data) {
  // Schema ids start at 1: 0 means "no schema" in a Channel record.
  Schema s{static_cast<uint16_t>(schemas_.size() + 1), name, encoding, data};
  schemas_.push_back(s);
  put(schema_record(s));
  return s.id;
}

uint16_t Writer::add_channel(uint16_t schema_id, const std::string& topic, const std::string& message_encoding,
                             const std::map<std::string, std::string>& metadata) {
  Channel c{static_cast<uint16_t>(channels_.size()), schema_id, topic, message_encoding, metadata};
  channels_.push_back(c);
  put(channel_record(c));
  return c.id;
}

void Writer::write(uint16_t channel_id, uint32_t sequence, uint64_t log_time, uint64_t publish_time,
                   const uint8_t* data, size_t size) {
  if (closed_) throw McapError(path_ + ": write after close");
  if (channel_id >= channels_.size()) throw McapError(path_ + ": unknown channel " + std::to_string(channel_id));
  std::string b;
  u16(b, channel_id);
  u32(b, sequence);
  u64(b, log_time);
  u64(b, publish_time);
  b.append(reinterpret_cast<const char*>(data), size);
  if (chunk_.empty()) {
    chunk_start_ = log_time;
    chunk_end_ = log_time;
  }
  chunk_start_ = std::min(chunk_start_, log_time);
  chunk_end_ = std::max(chunk_end_, log_time);
  chunk_index_[channel_id].emplace_back(log_time, chunk_.size());
  chunk_ += record(kMessage, b);
  ++message_count_;
  ++channel_counts_[channel_id];
  first_time_ = std::min(first_time_, log_time);
  last_time_ = std::max(last_time_, log_time);
  if (chunk_.size() >= options_.chunk_size) close_chunk();
}

void Writer::add_metadata(const std::string& name, const std::map<std::string, std::string>& metadata) {
  if (closed_) throw McapError(path_ + ": metadata after close");
  const std::string rec = metadata_record(Metadata{name, metadata});
  metadata_.push_back(MetadataInfo{offset_, rec.size(), name});
  put(rec);
}

void Writer::close_chunk() {
  if (chunk_.empty()) return;
  ChunkInfo info{};
  info.start_time = chunk_start_;
  info.end_time = chunk_end_;
  info.offset = offset_;
  info.size = chunk_.size();
  const std::string records = compress(options_.compression, chunk_, active_);
  info.compressed_size = records.size();
  std::string b;
  u64(b, chunk_start_);
  u64(b, chunk_end_);
  u64(b, chunk_.size());  // uncompressed_size
  u32(b, crc32(reinterpret_cast<const uint8_t*>(chunk_.data()), chunk_.size()));  // of the uncompressed records
  str(b, compression_name(options_.compression));
  u64(b, records.size());  // records: uint64-length-prefixed bytes
  b += records;
  const std::string rec = record(kChunk, b);
  info.length = rec.size();
  put(rec);
  const uint64_t index_start = offset_;
  for (const auto& [channel, entries] : chunk_index_) {
    std::string m;
    u16(m, channel);
    u32(m, static_cast<uint32_t>(entries.size() * 16));
    for (const auto& [t, off] : entries) { u64(m, t); u64(m, off); }
    info.index_offsets[channel] = offset_;
    put(record(kMessageIndex, m));
  }
  info.index_length = offset_ - index_start;
  chunks_.push_back(info);
  chunk_.clear();
  chunk_index_.clear();
}

void Writer::flush() {
  if (closed_) return;
  close_chunk();
  if (std::fflush(file_) != 0) throw McapError(active_ + ": flush failed: " + std::strerror(errno));
}

void Writer::close() {
  if (closed_) return;
  closed_ = true;
  close_chunk();
  std::string de;
  u32(de, data_crc_);
  put(record(kDataEnd, de));

  // Summary section: one group per record kind, each indexed by a SummaryOffset.
  const uint64_t summary_start = offset_;
  std::string summary;
  struct Group { uint8_t op; uint64_t start, length; };
  std::vector<Group> groups;
  auto group = [&](uint8_t op, const std::string& bytes) {
    if (bytes.empty()) return;
    groups.push_back(Group{op, summary_start + summary.size(), bytes.size()});
    summary += bytes;
  };
  std::string g;
  for (const auto& s : schemas_) g += schema_record(s);
  group(kSchema, g);
  g.clear();
  for (const auto& c : channels_) g += channel_record(c);
  group(kChannel, g);
  {
    std::string b;
    u64(b, message_count_);
    u16(b, static_cast<uint16_t>(schemas_.size()));
    u32(b, static_cast<uint32_t>(channels_.size()));
    u32(b, 0);  // attachments
    u32(b, static_cast<uint32_t>(metadata_.size()));
    u32(b, static_cast<uint32_t>(chunks_.size()));
    u64(b, message_count_ ? first_time_ : 0);
    u64(b, message_count_ ? last_time_ : 0);
    std::string counts;
    for (const auto& [ch, n] : channel_counts_) { u16(counts, ch); u64(counts, n); }
    u32(b, static_cast<uint32_t>(counts.size()));
    b += counts;
    group(kStatistics, record(kStatistics, b));
  }
  g.clear();
  for (const auto& c : chunks_) {
    std::string b;
    u64(b, c.start_time);
    u64(b, c.end_time);
    u64(b, c.offset);
    u64(b, c.length);
    std::string offs;
    for (const auto& [ch, off] : c.index_offsets) { u16(offs, ch); u64(offs, off); }
    u32(b, static_cast<uint32_t>(offs.size()));
    b += offs;
    u64(b, c.index_length);
    str(b, compression_name(options_.compression));
    u64(b, c.compressed_size);
    u64(b, c.size);
    g += record(kChunkIndex, b);
  }
  group(kChunkIndex, g);
  g.clear();
  for (const auto& m : metadata_) {
    std::string b;
    u64(b, m.offset);
    u64(b, m.length);
    str(b, m.name);
    g += record(kMetadataIndex, b);
  }
  group(kMetadataIndex, g);
  const uint64_t summary_offset_start = summary_start + summary.size();
  for (const auto& gr : groups) {
    std::string b;
    u8(b, gr.op);
    u64(b, gr.start);
    u64(b, gr.length);
    summary += record(kSummaryOffset, b);
  }
  // Footer; its CRC covers the summary section and the footer up to summary_offset_start.
  std::string footer;
  u8(footer, kFooter);
  u64(footer, 8 + 8 + 4);
  u64(footer, summary_start);
  u64(footer, summary_offset_start);
  std::string crc_input = summary + footer;
  u32(footer, crc32(reinterpret_cast<const uint8_t*>(crc_input.data()), crc_input.size()));
  put(summary);
  put(footer);
  put(std::string(kMagic, kMagicSize));
  if (std::fflush(file_) != 0 || ::fsync(fileno(file_)) != 0)
    throw McapError(active_ + ": cannot flush the recording: " + std::strerror(errno));
  std::fclose(file_);
  file_ = nullptr;
  if (std::rename(active_.c_str(), path_.c_str()) != 0)
    throw McapError(path_ + ": cannot move the finished recording into place: " + std::strerror(errno));
}

// ---------------------------------------------------------------------------
// Reader

namespace {

// Parses the records in [p, p + n); Chunk contents recurse. Returns false at DataEnd.
bool parse_records(const uint8_t* p, size_t n, bool in_chunk, Recording& r, const std::string& path,
                   size_t& consumed, bool& truncated) {
  size_t pos = 0;
  truncated = false;
  while (pos < n) {
    if (n - pos < 9) { truncated = true; break; }
    const uint8_t op = p[pos];
    uint64_t len = 0;
    for (int i = 0; i < 8; ++i) len |= static_cast<uint64_t>(p[pos + 1 + i]) << (8 * i);
    if (len > n - pos - 9) { truncated = true; break; }
    const std::string where = path + " (record 0x" + [op] {
      char b[4];
      std::snprintf(b, sizeof b, "%02x", op);
      return std::string(b);
    }() + " at byte " + std::to_string(pos) + (in_chunk ? " of a chunk)" : ")");
    Cursor c(p + pos + 9, len, where);
    switch (op) {
      case kHeader:
        r.profile = c.str();
        r.library = c.str();
        break;
      case kSchema: {
        Schema s;
        s.id = c.num<uint16_t>();
        s.name = c.str();
        s.encoding = c.str();
        s.data = c.str();
        r.schemas[s.id] = s;
        break;
      }
      case kChannel: {
        Channel ch;
        ch.id = c.num<uint16_t>();
        ch.schema_id = c.num<uint16_t>();
        ch.topic = c.str();
        ch.message_encoding = c.str();
        ch.metadata = c.str_map();
        r.channels[ch.id] = ch;
        break;
      }
      case kMessage: {
        Message m;
        m.channel_id = c.num<uint16_t>();
        m.sequence = c.num<uint32_t>();
        m.log_time = c.num<uint64_t>();
        m.publish_time = c.num<uint64_t>();
        m.data.assign(c.here(), c.here() + c.left());
        if (r.channels.count(m.channel_id) == 0)
          throw McapError(where + ": message on channel " + std::to_string(m.channel_id) + " before its Channel record");
        r.messages.push_back(std::move(m));
        break;
      }
      case kChunk: {
        if (in_chunk) throw McapError(where + ": chunk inside a chunk");
        c.num<uint64_t>();
        c.num<uint64_t>();
        const uint64_t size = c.num<uint64_t>();
        const uint32_t crc = c.num<uint32_t>();
        const std::string compression = c.str();
        const uint64_t rec_len = c.num<uint64_t>();
        if (rec_len > c.left() || (compression.empty() && rec_len != size))
          throw McapError(where + ": chunk sizes are inconsistent");
        std::vector<uint8_t> plain;
        const uint8_t* records = c.here();
        if (!compression.empty()) {
          plain = decompress(compression, c.here(), rec_len, size, where);
          records = plain.data();
        }
        if (crc != 0 && crc32(records, size) != crc) throw McapError(where + ": chunk CRC mismatch");
        r.chunk_compressions.push_back(compression);
        size_t used = 0;
        bool t = false;
        parse_records(records, size, true, r, path, used, t);
        if (t) throw McapError(where + ": chunk records are truncated");
        break;
      }
      case kMetadata: {
        if (in_chunk) break;
        Metadata m;
        m.name = c.str();
        m.metadata = c.str_map();
        r.metadata.push_back(std::move(m));
        break;
      }
      case kDataEnd:
        consumed = pos + 9 + len;
        return false;
      default:
        break;  // MessageIndex and anything a reader may skip (the spec allows unknown opcodes)
    }
    pos += 9 + len;
  }
  consumed = pos;
  return true;
}

}  // namespace

Recording read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw McapError(path + ": cannot open the recording");
  const std::vector<uint8_t> bytes((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  if (bytes.size() < kMagicSize || std::memcmp(bytes.data(), kMagic, kMagicSize) != 0)
    throw McapError(path + ": not an MCAP file (bad magic)");
  Recording r;
  r.file_size = bytes.size();
  size_t used = 0;
  bool truncated = false;
  const bool no_data_end = parse_records(bytes.data() + kMagicSize, bytes.size() - kMagicSize, false, r, path, used,
                                         truncated);
  if (no_data_end) {
    r.problem = truncated ? "the file ends inside a record (the recorder did not finish: crashed or killed)"
                          : "no DataEnd record (the recorder did not finish: crashed or killed)";
    return r;
  }
  const size_t data_end = kMagicSize + used;
  const uint32_t stored_crc = bytes[data_end - 4] | bytes[data_end - 3] << 8 | bytes[data_end - 2] << 16 |
                              static_cast<uint32_t>(bytes[data_end - 1]) << 24;
  if (stored_crc != 0 && stored_crc != crc32(bytes.data(), data_end - 9 - 4))
    throw McapError(path + ": data section CRC mismatch");
  // Footer: the last 8 + 29 bytes.
  const size_t footer_size = 1 + 8 + 20;
  if (bytes.size() < data_end + footer_size + kMagicSize ||
      std::memcmp(bytes.data() + bytes.size() - kMagicSize, kMagic, kMagicSize) != 0) {
    r.problem = "no footer (the summary was not written completely)";
    return r;
  }
  const size_t footer = bytes.size() - kMagicSize - footer_size;
  Cursor f(bytes.data() + footer + 9, 20, path + " (footer)");
  if (bytes[footer] != kFooter) throw McapError(path + ": bad footer record");
  const uint64_t summary_start = f.num<uint64_t>();
  f.num<uint64_t>();
  const uint32_t summary_crc = f.num<uint32_t>();
  if (summary_start != 0) {
    if (summary_start > footer) throw McapError(path + ": footer points past the end of the file");
    if (summary_crc != 0 && summary_crc != crc32(bytes.data() + summary_start, footer + 9 + 16 - summary_start))
      throw McapError(path + ": summary CRC mismatch");
  }
  r.complete = true;
  // A Statistics record in the summary (what seeking readers and `omni bag info` use).
  if (summary_start != 0) {
    size_t pos = summary_start;
    while (pos + 9 <= footer) {
      uint64_t len = 0;
      for (int i = 0; i < 8; ++i) len |= static_cast<uint64_t>(bytes[pos + 1 + i]) << (8 * i);
      if (bytes[pos] == kStatistics) r.has_summary = true;
      if (len > footer - pos - 9) break;
      pos += 9 + len;
    }
  }
  return r;
}

std::string reindex(const std::string& path) {
  const Recording r = read(path);  // the whole file in memory: the input may be replaced below
  const std::string active = ".active";
  const bool is_active = path.size() > active.size() && path.compare(path.size() - active.size(), active.size(), active) == 0;
  if (r.complete && r.has_summary && !is_active) return "";
  const std::string out = is_active ? path.substr(0, path.size() - active.size()) : path;
  if (is_active && std::ifstream(out).good())
    throw McapError(path + ": " + out + " exists already; move it away to reindex this file into its place");
  Writer::Options o;
  o.library = r.library.empty() ? "omni-rbf" : r.library;
  o.active_suffix = ".reindex";
  for (const auto& c : r.chunk_compressions)
    if (!c.empty()) { o.compression = parse_compression(c); break; }
  Writer w(out, o);
  std::map<uint16_t, uint16_t> schema_ids, channel_ids;
  for (const auto& [id, s] : r.schemas) schema_ids[id] = w.add_schema(s.name, s.encoding, s.data);
  for (const auto& [id, c] : r.channels) {
    const auto s = schema_ids.find(c.schema_id);
    channel_ids[id] = w.add_channel(s == schema_ids.end() ? 0 : s->second, c.topic, c.message_encoding, c.metadata);
  }
  for (const auto& m : r.messages)
    w.write(channel_ids.at(m.channel_id), m.sequence, m.log_time, m.publish_time, m.data.data(), m.data.size());
  for (const auto& m : r.metadata) w.add_metadata(m.name, m.metadata);
  w.close();
  if (is_active && std::remove(path.c_str()) != 0)
    throw McapError(path + ": reindexed into " + out + " but cannot remove it: " + std::strerror(errno));
  return out;
}

}  // namespace omni::bringup::mcap
