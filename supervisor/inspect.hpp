// detour-inspect's library: reads LCM logs (or listens live), tallies lcm-spy style per-channel
// statistics, and turns any detour message into JSON, readable text or CSV from one field list.
#pragma once

#include <atomic>
#include <cstdint>
#include <functional>
#include <iosfwd>
#include <map>
#include <optional>
#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

#include "lcmtypes/record_stream.hpp"

namespace detour {
class Bus;
}

namespace detour::inspect {

// Bad command line (exit code 2).
struct UsageError : std::runtime_error {
  using std::runtime_error::runtime_error;
};
// Unreadable or unusable input: missing file, not a log, unknown channel (exit code 1).
using InputError = record::InputError;

// Receives a message's fields in declaration order. Arrays arrive as begin_array, their elements
// (with an empty name), end_array; `fixed` tells a declared size from a length-field size.
class FieldSink {
 public:
  virtual ~FieldSink() = default;
  virtual void integer(std::string_view name, int64_t v) = 0;
  virtual void real(std::string_view name, double v) = 0;
  virtual void boolean(std::string_view name, bool v) = 0;
  virtual void text(std::string_view name, const std::string& v) = 0;
  virtual void bytes(std::string_view name, const std::vector<uint8_t>& v) = 0;
  virtual void begin_array(std::string_view name, std::size_t size, bool fixed) = 0;
  virtual void end_array() = 0;
  // Values derived from a byte field (a depth frame's decoded metres), shown like the bytes in
  // full only on request (--bytes); nothing by default.
  virtual void samples(std::string_view name, const std::vector<float>& v) {}
  // false: the sink ignores values (a well-formedness check), so nothing needs decoding for it.
  virtual bool wants_values() const { return true; }
};

// One message type of lcmtypes/: its name, fingerprint and field list.
struct TypeInfo {
  std::string_view name;
  int64_t hash;
  // Decodes size bytes and lists the fields; false when decoding fails or leaves bytes over.
  bool (*visit)(const uint8_t* data, int size, FieldSink& sink);
  // Lists the fields of a zero message (only the layout matters: CSV headers).
  void (*visit_zero)(FieldSink& sink);
};

const std::vector<TypeInfo>& known_types();
const TypeInfo* find_type(int64_t fingerprint);  // nullptr when unknown
// The big-endian fingerprint that starts every encoded message; nullopt when shorter than 8 bytes.
std::optional<int64_t> fingerprint(const uint8_t* data, std::size_t size);
// The type of the message, when its fingerprint is known and it decodes completely.
const TypeInfo* decodable_type(const uint8_t* data, std::size_t size);

// ---- conversions ----
struct ConvertOptions {
  bool full_bytes = false;     // byte arrays in full rather than their length only
  std::size_t text_max = 12;   // text form: array elements shown before "…" (0 = all)
};
// {"field": value, ...}; NaN/Inf become null. Returns false (out untouched) when it does not decode.
bool to_json(const TypeInfo& type, const uint8_t* data, int size, std::string& out,
             const ConvertOptions& opt = {});
// One "key: value" line per field, each prefixed by indent.
bool to_text(const TypeInfo& type, const uint8_t* data, int size, std::string& out,
             const ConvertOptions& opt = {}, std::string_view indent = "  ");
// Flattened columns: fixed arrays as name_0, name_1, ...; variable arrays and byte arrays are left
// out (their length field is a column of its own).
std::string csv_header(const TypeInfo& type);
bool csv_row(const TypeInfo& type, const uint8_t* data, int size, std::string& out);
std::string json_escape(std::string_view s);  // with the quotes; invalid UTF-8 becomes U+FFFD

// ---- logs: the record stream (lcmtypes/record_stream.hpp) ----
using record::LogEvent;
using record::LogSummary;
using record::read_log;

// ---- statistics ----
enum class TimeBase { kReceive, kSim };  // logger/receiver wall clock, or each message's utime

// What is counted of a channel's messages, as it goes (Traffic) and in its row.
struct ChannelCounts {
  int64_t count = 0;
  int64_t bytes = 0;
  int64_t undecodable = 0;  // unknown fingerprint, decode failure or leftover bytes
  int64_t timed = 0;        // messages that gave a timestamp (all, or the decodable ones for sim time)
  int64_t first_us = 0, last_us = 0;
};

struct ChannelRow : ChannelCounts {
  std::string channel;
  std::string type;      // known type names seen on it ("|"-joined), "?" when none decoded
  double hz = 0;            // 1 / mean inter-arrival; 0 when unknown (fewer than 2 timed)
  double jitter_ms = 0;     // standard deviation of the inter-arrival times
  double kib_per_s = 0;     // hz · mean message size / 1024 (as lcm-spy)
};

class Traffic {
 public:
  explicit Traffic(TimeBase base = TimeBase::kReceive) : base_(base) {}
  void add(const std::string& channel, int64_t receive_utime, const uint8_t* data, int size);
  std::vector<ChannelRow> rows() const;  // sorted by channel
  int64_t messages() const { return messages_; }
  int64_t bytes() const { return bytes_; }
  // Span of the timestamps over all channels [s]; 0 with fewer than two.
  double duration_s() const;
  TimeBase base() const { return base_; }

 private:
  struct Tally : ChannelCounts {
    double gap_mean = 0, gap_m2 = 0;  // Welford over inter-arrival gaps [us]
    std::vector<std::string> types;
  };
  TimeBase base_;
  std::map<std::string, Tally> channels_;
  int64_t messages_ = 0, bytes_ = 0;
  int64_t min_time_ = 0, max_time_ = 0;
  bool any_time_ = false;
};

// Markdown table: | channel | type | count | Hz | jitter ms | KB/s | undecodable |
std::string format_table(const std::vector<ChannelRow>& rows);
// One line above the table: messages, channels, span, bytes.
std::string format_summary(const std::string& source, const Traffic& traffic);

// Reads a whole log into a Traffic.
Traffic log_traffic(const std::string& path, TimeBase base, LogSummary* summary = nullptr);

// Listens on every channel of bus for the given wall-clock time (or until *stop turns true);
// on_listening runs once the subscription is in place.
Traffic listen(Bus& bus, double seconds, TimeBase base, const std::atomic<bool>* stop = nullptr,
               const std::function<void()>& on_listening = {});

// ---- dump / csv ----
struct DumpOptions {
  std::string channel;  // exact name; "" = every channel
  bool json = false;
  int64_t limit = -1;   // messages to print (-1 = all)
  ConvertOptions convert;
};
struct ExtractResult {
  LogSummary log;
  int64_t written = 0;
  int64_t skipped = 0;  // on the channel but not decodable (or, for CSV, of another type)
};
// Throws InputError when the channel never appears in the log.
ExtractResult dump(const std::string& path, const DumpOptions& opt, std::ostream& out);
// Opens the output only once the channel's type is known (open_out is called with it once);
// throws InputError when the channel is missing or carries no decodable message.
ExtractResult write_csv(const std::string& path, const std::string& channel,
                        const std::function<std::ostream&()>& open_out);

}  // namespace detour::inspect
