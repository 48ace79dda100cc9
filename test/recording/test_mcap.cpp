// MCAP writer/reader (bringup/src/mcap.cpp): round trip over several chunks, a crashed
// writer's .active file, and corruption that a reader must refuse.
#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include "omni/bringup/mcap.hpp"

namespace mcap = omni::bringup::mcap;

namespace {

std::string temp_path(const std::string& name) {
  return ::testing::TempDir() + "omni_mcap_" + std::to_string(::getpid()) + "_" + name;
}
std::vector<uint8_t> slurp(const std::string& p) {
  std::ifstream in(p, std::ios::binary);
  return std::vector<uint8_t>((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}
void spit(const std::string& p, const std::vector<uint8_t>& b) {
  std::ofstream out(p, std::ios::binary);
  out.write(reinterpret_cast<const char*>(b.data()), static_cast<std::streamsize>(b.size()));
}

// 300 messages on two channels, chunks of ~1 KiB -> many chunks.
void write_sample(mcap::Writer& w) {
  const uint16_t s1 = w.add_schema("pkg/msg/A", "ros2idl", "module pkg { module msg { struct A { double x; }; }; };");
  const uint16_t s2 = w.add_schema("pkg/msg/B", "ros2msg", "int32 y");
  const uint16_t a = w.add_channel(s1, "/ns/a", "cdr", {{"offered_qos_profiles", ""}});
  const uint16_t b = w.add_channel(s2, "/ns/b", "cdr");
  for (uint32_t i = 0; i < 300; ++i) {
    std::vector<uint8_t> data(12 + i % 7, static_cast<uint8_t>(i));
    w.write(i % 2 ? b : a, i, 1000 + i, 900 + i, data.data(), data.size());
  }
}

TEST(Mcap, RoundTripOverManyChunks) {
  const std::string p = temp_path("rt.mcap");
  {
    mcap::Writer::Options o;
    o.chunk_size = 1024;
    mcap::Writer w(p, o);
    write_sample(w);
    EXPECT_FALSE(std::ifstream(p).good()) << "the file must not carry its final name before close()";
    w.close();
  }
  const auto r = mcap::read(p);
  EXPECT_TRUE(r.complete) << r.problem;
  EXPECT_EQ(r.profile, "ros2");
  ASSERT_EQ(r.schemas.size(), 2u);
  EXPECT_EQ(r.schemas.at(1).name, "pkg/msg/A");
  EXPECT_EQ(r.schemas.at(2).encoding, "ros2msg");
  ASSERT_EQ(r.channels.size(), 2u);
  EXPECT_EQ(r.channels.at(0).topic, "/ns/a");
  EXPECT_EQ(r.channels.at(0).metadata.at("offered_qos_profiles"), "");
  ASSERT_EQ(r.messages.size(), 300u);
  for (uint32_t i = 0; i < 300; ++i) {
    const auto& m = r.messages[i];
    EXPECT_EQ(m.sequence, i);
    EXPECT_EQ(m.channel_id, i % 2);
    EXPECT_EQ(m.log_time, 1000u + i);
    EXPECT_EQ(m.publish_time, 900u + i);
    ASSERT_EQ(m.data.size(), 12u + i % 7);
    EXPECT_EQ(m.data[0], static_cast<uint8_t>(i));
  }
  std::remove(p.c_str());
}

TEST(Mcap, CrashedWriterLeavesReadableActiveFile) {
  const std::string p = temp_path("crash.mcap");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    mcap::Writer::Options o;
    o.chunk_size = 1 << 20;
    mcap::Writer w(p, o);
    write_sample(w);
    w.flush();
    ::_exit(0);  // no destructor, no close(): a crash after the last flush
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_TRUE(WIFEXITED(status));
  EXPECT_FALSE(std::ifstream(p).good());
  const auto r = mcap::read(p + ".active");
  EXPECT_FALSE(r.complete);
  EXPECT_NE(r.problem.find("did not finish"), std::string::npos) << r.problem;
  EXPECT_EQ(r.messages.size(), 300u);
  std::remove((p + ".active").c_str());
}

TEST(Mcap, CorruptionIsRefusedWithTheFileName) {
  const std::string p = temp_path("bad.mcap");
  {
    mcap::Writer w(p);
    write_sample(w);
  }  // the destructor closes
  auto bytes = slurp(p);
  ASSERT_GT(bytes.size(), 2000u);
  // A byte inside the single chunk's message data.
  auto corrupted = bytes;
  corrupted[bytes.size() / 3] ^= 0xFF;
  spit(p, corrupted);
  try {
    mcap::read(p);
    FAIL() << "a corrupted chunk was accepted";
  } catch (const mcap::McapError& e) {
    EXPECT_NE(std::string(e.what()).find(p), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("CRC"), std::string::npos) << e.what();
  }
  // A byte of the summary section (the Statistics record): the footer CRC catches it.
  corrupted = bytes;
  corrupted[bytes.size() - 8 - 29 - 40] ^= 0x01;
  spit(p, corrupted);
  EXPECT_THROW(mcap::read(p), mcap::McapError);
  // Not MCAP at all.
  spit(p, std::vector<uint8_t>{'h', 'e', 'l', 'l', 'o'});
  try {
    mcap::read(p);
    FAIL();
  } catch (const mcap::McapError& e) {
    EXPECT_NE(std::string(e.what()).find("not an MCAP file"), std::string::npos);
  }
  std::remove(p.c_str());
}

}  // namespace

namespace {

void write_many(mcap::Writer& w) {
  const uint16_t s = w.add_schema("pkg/msg/A", "ros2msg", "float64 x\n");
  const uint16_t a = w.add_channel(s, "/ns/a", "cdr");
  for (uint32_t i = 0; i < 2000; ++i) {
    std::vector<uint8_t> data(64, static_cast<uint8_t>(i % 3));  // compressible
    w.write(a, i, 1000 + i, 900 + i, data.data(), data.size());
  }
}

class McapCompression : public ::testing::TestWithParam<mcap::Compression> {};

TEST_P(McapCompression, RoundTripsAndShrinks) {
  const std::string p = temp_path("c" + mcap::compression_name(GetParam()) + ".mcap");
  uint64_t plain_size = 0;
  {
    mcap::Writer::Options o;
    o.chunk_size = 16 * 1024;
    mcap::Writer plain(p + ".plain", o);
    write_many(plain);
    plain.close();
    plain_size = mcap::read(p + ".plain").file_size;
    o.compression = GetParam();
    mcap::Writer w(p, o);
    write_many(w);
    w.add_metadata("rosbag2", {{"ROS_DISTRO", "humble"}});
    w.close();
  }
  const auto r = mcap::read(p);
  EXPECT_TRUE(r.complete && r.has_summary) << r.problem;
  ASSERT_EQ(r.messages.size(), 2000u);
  EXPECT_EQ(r.messages[1999].data[0], 1999 % 3);
  ASSERT_GT(r.chunk_compressions.size(), 1u);
  for (const auto& c : r.chunk_compressions) EXPECT_EQ(c, mcap::compression_name(GetParam()));
  ASSERT_EQ(r.metadata.size(), 1u);
  EXPECT_EQ(r.metadata[0].name, "rosbag2");
  EXPECT_EQ(r.metadata[0].metadata.at("ROS_DISTRO"), "humble");
  EXPECT_LT(r.file_size * 3, plain_size) << "compressed " << r.file_size << " vs " << plain_size;
  std::remove(p.c_str());
  std::remove((p + ".plain").c_str());
}

INSTANTIATE_TEST_SUITE_P(Modes, McapCompression, ::testing::Values(mcap::Compression::Zstd, mcap::Compression::Lz4),
                         [](const auto& info) { return mcap::compression_name(info.param); });

TEST(Mcap, ParseCompressionNamesTheBadValue) {
  EXPECT_EQ(mcap::parse_compression("none"), mcap::Compression::None);
  EXPECT_EQ(mcap::parse_compression("zstd"), mcap::Compression::Zstd);
  EXPECT_EQ(mcap::parse_compression("lz4"), mcap::Compression::Lz4);
  try {
    mcap::parse_compression("gzip");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("gzip"), std::string::npos);
  }
}

TEST(Mcap, ReindexRepairsACrashedWritersFile) {
  const std::string p = temp_path("reindex.mcap");
  const pid_t pid = ::fork();
  ASSERT_GE(pid, 0);
  if (pid == 0) {
    mcap::Writer::Options o;
    o.chunk_size = 4096;
    o.compression = mcap::Compression::Zstd;
    mcap::Writer w(p, o);
    write_many(w);
    w.flush();
    ::_exit(0);  // a crash after the last flush
  }
  int status = 0;
  ASSERT_EQ(::waitpid(pid, &status, 0), pid);
  ASSERT_FALSE(mcap::read(p + ".active").complete);
  EXPECT_EQ(mcap::reindex(p + ".active"), p);
  EXPECT_FALSE(std::ifstream(p + ".active").good()) << "the .active file is left once reindexed";
  EXPECT_FALSE(std::ifstream(p + ".reindex").good());
  const auto r = mcap::read(p);
  EXPECT_TRUE(r.complete && r.has_summary) << r.problem;
  EXPECT_EQ(r.messages.size(), 2000u);
  for (const auto& c : r.chunk_compressions) EXPECT_EQ(c, "zstd");
  EXPECT_EQ(mcap::reindex(p), "") << "a complete file needs nothing";
  // A .mcap cut inside its summary: repaired in place.
  auto bytes = slurp(p);
  bytes.resize(bytes.size() - 100);
  spit(p, bytes);
  EXPECT_FALSE(mcap::read(p).complete);
  EXPECT_EQ(mcap::reindex(p), p);
  EXPECT_TRUE(mcap::read(p).complete);
  std::remove(p.c_str());
}

}  // namespace
