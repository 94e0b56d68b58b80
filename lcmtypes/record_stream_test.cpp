// The record stream: what the writer writes is the LCM event-log format byte for byte (as
// lcm::LogFile writes it), the reader gives back every event with its offset, and typed decoding
// refuses a foreign or damaged message.
#include "lcmtypes/record_stream.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>
#include <vector>

#include <unistd.h>

#include <detour/vehicle_state_t.hpp>

namespace detour::record {
namespace {

namespace fs = std::filesystem;

class RecordStream : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::path(::testing::TempDir()) / ("record_stream_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static std::vector<uint8_t> bytes_of(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    return {std::istreambuf_iterator<char>(f), {}};
  }
  fs::path dir_;
};

TEST_F(RecordStream, WritesTheLcmEventLogFormat) {
  const std::string p = path("one.lcm");
  {
    LogWriter w(p);
    w.write("AB", 0x0102030405060708, std::vector<uint8_t>{9, 8, 7});
    w.write("C", 5, std::vector<uint8_t>{});
    EXPECT_EQ(w.events(), 2);
  }
  // sync, event number, timestamp, channel length, data length, channel, data (big endian).
  const std::vector<uint8_t> expected = {
      0xED, 0xA1, 0xDA, 0x01, 0, 0, 0, 0, 0, 0, 0, 0, 1, 2, 3, 4, 5, 6, 7, 8, 0, 0, 0, 2, 0, 0, 0, 3, 'A', 'B', 9, 8, 7,
      0xED, 0xA1, 0xDA, 0x01, 0, 0, 0, 0, 0, 0, 0, 1, 0, 0, 0, 0, 0, 0, 0, 5, 0, 0, 0, 1, 0, 0, 0, 0, 'C'};
  EXPECT_EQ(bytes_of(p), expected);
}

TEST_F(RecordStream, ReadsBackEveryEventWithItsOffset) {
  const std::string p = path("round.lcm");
  vehicle_state_t v{};
  v.utime = 1'250'000;
  v.position[0] = 3.5;
  {
    LogWriter w(p);
    for (int i = 0; i < 3; ++i) w.write_message(channel::kVehicleState, 100 + i, v);
  }
  std::vector<int64_t> offsets, stamps;
  LogSummary s = read_log(p, [&](const LogEvent& ev) {
    offsets.push_back(ev.offset);
    stamps.push_back(ev.timestamp);
    vehicle_state_t back{};
    EXPECT_TRUE(decode(ev, back));
    EXPECT_EQ(back.utime, 1'250'000);
    EXPECT_EQ(back.position[0], 3.5);
    return true;
  });
  const int64_t event_bytes = 28 + static_cast<int64_t>(std::string(channel::kVehicleState).size()) + v.getEncodedSize();
  EXPECT_EQ(offsets, (std::vector<int64_t>{0, event_bytes, 2 * event_bytes}));
  EXPECT_EQ(stamps, (std::vector<int64_t>{100, 101, 102}));
  EXPECT_EQ(s.events, 3);
  EXPECT_EQ(s.problem(), "");
  EXPECT_EQ(s.good_bytes, s.file_bytes);
}

TEST_F(RecordStream, DecodeRefusesForeignAndTruncatedMessages) {
  vehicle_state_t v{};
  std::vector<uint8_t> b = encode_message(v);
  vehicle_state_t out{};
  EXPECT_TRUE(decode_message(b.data(), static_cast<int>(b.size()), out));
  EXPECT_FALSE(decode_message(b.data(), static_cast<int>(b.size()) - 1, out));
  b[7] ^= 0x5a;  // another fingerprint
  EXPECT_FALSE(decode_message(b.data(), static_cast<int>(b.size()), out));
  EXPECT_FALSE(decode_message(nullptr, 0, out));
}

TEST_F(RecordStream, ReportsADamagedTailAndBadFiles) {
  const std::string p = path("cut.lcm");
  {
    LogWriter w(p);
    w.write("A", 1, std::vector<uint8_t>(10, 1));
    w.write("A", 2, std::vector<uint8_t>(10, 2));
  }
  fs::resize_file(p, fs::file_size(p) - 4);
  int n = 0;
  LogSummary s = read_log(p, [&](const LogEvent&) { return ++n, true; });
  EXPECT_EQ(n, 1);
  EXPECT_TRUE(s.truncated);
  EXPECT_NE(s.problem().find("truncated"), std::string::npos);

  EXPECT_THROW(read_log(path("missing.lcm"), [](const LogEvent&) { return true; }), InputError);
  std::ofstream(path("text.lcm")) << "not a log";
  EXPECT_THROW(read_log(path("text.lcm"), [](const LogEvent&) { return true; }), InputError);
  EXPECT_THROW(LogWriter(path("no/such/dir/x.lcm")), InputError);
}

}  // namespace
}  // namespace detour::record
