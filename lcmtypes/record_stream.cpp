// The record stream (record_stream.hpp): the LCM event-log format read and written without liblcm.
#include "lcmtypes/record_stream.hpp"

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>

namespace detour::record {

int64_t be64(const uint8_t* p) {
  uint64_t v = 0;
  for (int i = 0; i < 8; ++i) v = (v << 8) | p[i];
  return static_cast<int64_t>(v);
}
int32_t be32(const uint8_t* p) {
  return static_cast<int32_t>((uint32_t(p[0]) << 24) | (uint32_t(p[1]) << 16) | (uint32_t(p[2]) << 8) | p[3]);
}

namespace {
constexpr uint32_t kSync = 0xEDA1DA01;
}  // namespace

std::string LogSummary::problem() const {
  if (truncated)
    return "truncated: the last " + std::to_string(file_bytes - good_bytes) +
           " bytes do not form a complete event (after event " + std::to_string(events) + ")";
  if (skipped_bytes > 0) return "skipped " + std::to_string(skipped_bytes) + " bytes of garbage between events";
  return "";
}

// The LCM event log format: per event a sync word 0xEDA1DA01, event number (int64), timestamp
// (int64), channel length (int32), data length (int32), channel, data; all big-endian. Read here
// rather than through lcm::LogFile so that damage is located and reported instead of ending the
// read silently (and so that a corrupt length can never reach an allocation).
LogSummary read_log(const std::string& path, const std::function<bool(const LogEvent&)>& fn) {
  constexpr int64_t kHeader = 28;
  constexpr int32_t kMaxChannel = 1000;  // lcm's own limit
  std::error_code ec;
  if (std::filesystem::is_directory(path, ec)) throw InputError(path + ": is a directory, not an LCM log");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw InputError(path + ": cannot open (" + std::strerror(errno) + ")");
  in.seekg(0, std::ios::end);
  LogSummary sum;
  sum.file_bytes = static_cast<int64_t>(in.tellg());
  if (sum.file_bytes < 0) throw InputError(path + ": cannot read");
  in.seekg(0);
  auto read_at = [&](int64_t pos, void* dst, int64_t n) {
    in.clear();
    in.seekg(pos);
    return static_cast<bool>(in.read(static_cast<char*>(dst), n));
  };
  uint8_t head[kHeader];
  if (sum.file_bytes > 0 && (sum.file_bytes < 4 || !read_at(0, head, 4) || uint32_t(be32(head)) != kSync))
    throw InputError(path + ": not an LCM log (no event sync word at the start)");
  in.seekg(0);

  // Next sync word at or after from, or -1.
  auto find_sync = [&](int64_t from) -> int64_t {
    std::vector<uint8_t> buf(static_cast<std::size_t>(std::min<int64_t>(sum.file_bytes - from, 1 << 20)));
    while (from + 4 <= sum.file_bytes) {
      int64_t n = std::min<int64_t>(static_cast<int64_t>(buf.size()), sum.file_bytes - from);
      if (!read_at(from, buf.data(), n)) return -1;
      for (int64_t k = 0; k + 4 <= n; ++k)
        if (uint32_t(be32(buf.data() + k)) == kSync) return from + k;
      from += std::max<int64_t>(n - 3, 1);  // overlap: a sync word may straddle two chunks
    }
    return -1;
  };

  std::string channel;
  std::vector<uint8_t> data;
  int64_t pos = 0;
  while (pos < sum.file_bytes) {
    // The stream stays at pos on the normal path: seeking would drop ifstream's buffer.
    int64_t avail = std::min(kHeader, sum.file_bytes - pos);
    std::memset(head, 0, sizeof head);
    if (!in.read(reinterpret_cast<char*>(head), avail)) read_at(pos, head, avail);
    bool sync = avail >= 4 && uint32_t(be32(head)) == kSync;
    if (sync && avail < kHeader) {
      sum.truncated = true;
      break;
    }
    int32_t chan_len = be32(head + 20), data_len = be32(head + 24);
    bool fits = sync && chan_len > 0 && chan_len < kMaxChannel && data_len >= 0 &&
                pos + kHeader + chan_len + data_len <= sum.file_bytes;
    if (!fits) {
      // Garbage or a damaged header: resynchronise on the next sync word, as lcm's reader does;
      // with none left, the tail is a cut-off event (or junk).
      int64_t next = find_sync(pos + 1);
      if (next < 0) {
        sum.truncated = true;
        break;
      }
      sum.skipped_bytes += next - pos;
      pos = next;
      in.clear();
      in.seekg(pos);
      continue;
    }
    channel.resize(static_cast<std::size_t>(chan_len));
    data.resize(static_cast<std::size_t>(data_len));
    if (!in.read(channel.data(), chan_len) || !in.read(reinterpret_cast<char*>(data.data()), data_len)) {
      sum.truncated = true;
      break;
    }
    LogEvent ev{sum.events++, be64(head + 12), channel, data.data(), data_len, pos};
    pos += kHeader + chan_len + data_len;
    if (!fn(ev)) break;
  }
  sum.good_bytes = pos;
  return sum;
}

namespace {
void put64(std::FILE* f, uint64_t v, bool& ok) {
  uint8_t b[8];
  for (int i = 7; i >= 0; --i, v >>= 8) b[i] = static_cast<uint8_t>(v & 0xff);
  ok = ok && std::fwrite(b, 1, 8, f) == 8;
}
void put32(std::FILE* f, uint32_t v, bool& ok) {
  const uint8_t b[4] = {uint8_t(v >> 24), uint8_t(v >> 16), uint8_t(v >> 8), uint8_t(v)};
  ok = ok && std::fwrite(b, 1, 4, f) == 4;
}
}  // namespace

LogWriter::LogWriter(const std::string& path) : path_(path), f_(std::fopen(path.c_str(), "wb")) {
  if (!f_) throw InputError(path + ": cannot create the log (" + std::strerror(errno) + ")");
}

LogWriter::~LogWriter() {
  if (f_) std::fclose(f_);
}

void LogWriter::write(const std::string& channel, int64_t timestamp, const void* data, std::size_t size) {
  bool ok = true;
  put32(f_, kSync, ok);
  put64(f_, static_cast<uint64_t>(events_), ok);
  put64(f_, static_cast<uint64_t>(timestamp), ok);
  put32(f_, static_cast<uint32_t>(channel.size()), ok);
  put32(f_, static_cast<uint32_t>(size), ok);
  ok = ok && std::fwrite(channel.data(), 1, channel.size(), f_) == channel.size();
  ok = ok && (size == 0 || std::fwrite(data, 1, size, f_) == size);
  if (!ok) throw std::runtime_error(path_ + ": cannot write the log (" + std::strerror(errno) + ")");
  ++events_;
}

void LogWriter::flush() {
  if (std::fflush(f_) != 0) throw std::runtime_error(path_ + ": cannot write the log (" + std::strerror(errno) + ")");
}

}  // namespace detour::record
