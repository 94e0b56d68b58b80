// The record stream: a run's log as a sequence of decoded events {channel, timestamp, bytes}, read
// from and written to the LCM event-log file format (what lcm-logger and detour-recorder write)
// without liblcm, and typed decoding through the generated registry (detour/registry.hpp). The
// analysis code (metrics, inspect, replay, the MCAP export), the synthetic logs of the tests, the
// benches and the fuzz seed maker read and write logs only through here.
#pragma once

#include <detour/registry.hpp>

#include <cstdint>
#include <cstdio>
#include <functional>
#include <stdexcept>
#include <string>
#include <vector>

namespace detour {

// Decodes exactly `size` bytes into msg; false when they are not one well-formed message of type Msg
// (wrong fingerprint, truncated, lengths that do not fit, trailing bytes). The registry's walk of
// the encoded layout (detour/registry.hpp, generated from lcmtypes/) comes first, without allocating:
// lcm-gen's decoders trust the lengths a message declares.
template <class Msg>
bool decode_message(const void* data, int size, Msg& msg) {
  if (data == nullptr || size < 8 || !registry::Type<Msg>::well_formed(static_cast<const uint8_t*>(data), size))
    return false;
  try {  // still: a well-formed message may be too large for the memory left
    return msg.decode(data, 0, size) == size;
  } catch (const std::exception&) {
    return false;
  }
}

// A message's encoded bytes (fingerprint first), as the bus sends them and the log stores them.
template <class Msg>
std::vector<uint8_t> encode_message(const Msg& m) {
  std::vector<uint8_t> b(static_cast<std::size_t>(m.getEncodedSize()));
  m.encode(b.data(), 0, static_cast<int>(b.size()));
  return b;
}

namespace record {

// Unreadable or unusable input: a missing file, a directory, not an LCM log.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// One event of a log. channel and data stay valid only during the callback that receives it.
struct LogEvent {
  int64_t index;      // 0-based position in the log
  int64_t timestamp;  // wall clock when the logger received it [us since epoch]
  const std::string& channel;
  const uint8_t* data;
  int size;
  int64_t offset = 0;  // file offset where the event starts (its sync word)
};

struct LogSummary {
  int64_t events = 0;
  int64_t file_bytes = 0;
  int64_t skipped_bytes = 0;  // garbage between events that the reader jumped over
  bool truncated = false;     // the file ends inside an event (or with garbage)
  int64_t good_bytes = 0;     // offset where the last complete event ends
  std::string problem() const;  // "" when clean, else one line for the user
};

// Calls fn for every event in order until fn returns false. Throws InputError when the file is
// missing, unreadable or does not start like an LCM log; a damaged tail is reported in the summary.
// Garbage between events is skipped up to the next sync word (as lcm's reader does), and counted.
LogSummary read_log(const std::string& path, const std::function<bool(const LogEvent&)>& fn);

// The decoded message of an event: false when it is not one well-formed Msg.
template <class Msg>
bool decode(const LogEvent& ev, Msg& msg) {
  return decode_message(ev.data, ev.size, msg);
}

// Big-endian fields of the format (and of every encoded message).
int64_t be64(const uint8_t* p);
int32_t be32(const uint8_t* p);

// Writes an LCM event log, byte for byte as lcm::LogFile(path, "w") does: event numbers count from 0.
class LogWriter {
 public:
  // Throws InputError when the file cannot be created.
  explicit LogWriter(const std::string& path);
  ~LogWriter();
  LogWriter(const LogWriter&) = delete;
  LogWriter& operator=(const LogWriter&) = delete;

  // Throws std::runtime_error when the write fails (a full disk).
  void write(const std::string& channel, int64_t timestamp, const void* data, std::size_t size);
  void write(const std::string& channel, int64_t timestamp, const std::vector<uint8_t>& bytes) {
    write(channel, timestamp, bytes.data(), bytes.size());
  }
  template <class Msg>
  void write_message(const std::string& channel, int64_t timestamp, const Msg& m) {
    write(channel, timestamp, encode_message(m));
  }
  void flush();
  int64_t events() const { return events_; }

 private:
  std::string path_;
  std::FILE* f_ = nullptr;
  int64_t events_ = 0;
};

}  // namespace record
}  // namespace detour
