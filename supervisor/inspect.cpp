// detour-inspect's library (see inspect.hpp): one field list per message type drives the JSON,
// text and CSV writers; a tolerant LCM log reader and lcm-spy style statistics.
#include "supervisor/inspect.hpp"

#include <detour/registry.hpp>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <ostream>
#include <sstream>

#include "components/bus.hpp"
#include "components/core/depth_codec.hpp"

namespace detour::inspect {
namespace {

using record::be32;
using record::be64;

// ---- the field lists: registry::Type<Msg>::visit_fields, generated from lcmtypes/*.lcm ----

// Maps C++ member types onto the FieldSink calls; booleans are int8_t in lcm-gen's C++, so they
// are marked with flag().
struct Fields {
  FieldSink& s;
  template <class T>
    requires std::is_integral_v<T>
  void operator()(std::string_view n, T v) { s.integer(n, static_cast<int64_t>(v)); }
  void operator()(std::string_view n, double v) { s.real(n, v); }
  void operator()(std::string_view n, const std::string& v) { s.text(n, v); }
  void operator()(std::string_view n, const std::vector<uint8_t>& v) { s.bytes(n, v); }
  template <class T, std::size_t N>
  void operator()(std::string_view n, const T (&a)[N]) {
    s.begin_array(n, N, true);
    for (const T& x : a) (*this)("", x);
    s.end_array();
  }
  template <class T>
  void operator()(std::string_view n, const std::vector<T>& a) {
    s.begin_array(n, a.size(), false);
    for (const T& x : a) (*this)("", x);
    s.end_array();
  }
  void flag(std::string_view n, int8_t v) { s.boolean(n, v != 0); }
};

// Keys added to a depth frame beyond its fields (lcm_json_schema.py's DERIVED describes them).
void derived(Fields& f, const depth_image_t& m) {
  // The frame decoded, whatever its encoding (old float logs and zstd alike): "" or why not, pixels
  // with a return, their least and largest depth [m].
  std::vector<float> depth;
  std::string error;
  int64_t returns = 0;
  double lo = NAN, hi = NAN;
  if (f.s.wants_values()) {
    error = mapper::decode_depth(m.encoding, m.data.data(), m.data.size(), m.width, m.height, &depth);
    if (!error.empty()) depth.clear();
    for (float d : depth) {
      if (!(d > 0.0f) || !std::isfinite(d)) continue;
      ++returns;
      lo = returns == 1 ? d : std::min<double>(lo, d);
      hi = returns == 1 ? d : std::max<double>(hi, d);
    }
  }
  auto tenth_mm = [](double m) { return std::round(m * 1e4) / 1e4; };  // 1.665, not 1.6649999618530273
  f("depth_error", error), f("depth_returns", returns), f("depth_min_m", tenth_mm(lo)), f("depth_max_m", tenth_mm(hi));
  f.s.samples("depth_m", depth);
}

template <class Msg>
void list(Fields& f, const Msg& m) {
  registry::Type<Msg>::visit_fields(m, f);  // generated from lcmtypes/*.lcm
  if constexpr (std::is_same_v<Msg, depth_image_t>) derived(f, m);
}

template <class Msg>
TypeInfo entry() {
  return TypeInfo{
      Msg::getTypeName(), Msg::getHash(),
      [](const uint8_t* data, int size, FieldSink& sink) {
        Msg m{};
        // The bus's checks: lengths that fit, terminated strings, no bytes over (never a huge allocation).
        if (!decode_message(data, size, m)) return false;
        Fields f{sink};
        list(f, m);
        return true;
      },
      [](FieldSink& sink) {
        Msg m{};
        Fields f{sink};
        list(f, m);
      }};
}

// ---- number and string formatting ----

void put_number(std::string& out, double v, const char* non_finite_as) {
  if (!std::isfinite(v)) {
    out += non_finite_as ? non_finite_as : (std::isnan(v) ? "nan" : (v > 0 ? "inf" : "-inf"));
    return;
  }
  char buf[32];
  auto r = std::to_chars(buf, buf + sizeof buf, v);  // shortest text that reads back exactly
  out.append(buf, r.ptr);
}
void put_number(std::string& out, int64_t v) {
  char buf[24];
  auto r = std::to_chars(buf, buf + sizeof buf, v);
  out.append(buf, r.ptr);
}

// Length of the valid UTF-8 sequence starting at s[i], or 0.
std::size_t utf8_length(std::string_view s, std::size_t i) {
  auto c = static_cast<unsigned char>(s[i]);
  std::size_t n = c < 0x80 ? 1 : (c >> 5) == 0x6 ? 2 : (c >> 4) == 0xE ? 3 : (c >> 3) == 0x1E ? 4 : 0;
  if (n == 0 || i + n > s.size() || (n == 2 && c < 0xC2)) return 0;
  for (std::size_t k = 1; k < n; ++k)
    if ((static_cast<unsigned char>(s[i + k]) >> 6) != 0x2) return 0;
  return n;
}

// ---- JSON and text: one writer, two layouts ----

class ValueWriter : public FieldSink {
 public:
  ValueWriter(std::string& out, bool json, const ConvertOptions& opt, std::string_view indent)
      : out_(out), json_(json), opt_(opt), indent_(indent) {}

  void integer(std::string_view n, int64_t v) override {
    if (key(n)) put_number(out_, v);
  }
  void real(std::string_view n, double v) override {
    if (key(n)) put_number(out_, v, json_ ? "null" : nullptr);
  }
  void boolean(std::string_view n, bool v) override {
    if (key(n)) out_ += v ? "true" : "false";
  }
  void text(std::string_view n, const std::string& v) override {
    if (key(n)) out_ += json_escape(v);
  }
  void bytes(std::string_view n, const std::vector<uint8_t>& v) override {
    if (opt_.full_bytes) {
      begin_array(n, v.size(), false);
      for (uint8_t b : v) integer("", b);
      end_array();
    } else if (key(n)) {
      out_ += json_ ? "{\"length\":" : "<";
      put_number(out_, static_cast<int64_t>(v.size()));
      out_ += json_ ? "}" : " bytes>";
    }
  }
  void samples(std::string_view n, const std::vector<float>& v) override {
    if (!opt_.full_bytes) return;
    begin_array(n, v.size(), false);
    char buf[32];
    for (float x : v) {
      if (!key("")) continue;
      if (!std::isfinite(x)) {
        out_ += json_ ? "null" : std::isnan(x) ? "nan" : (x > 0 ? "inf" : "-inf");
        continue;
      }
      auto r = std::to_chars(buf, buf + sizeof buf, x);  // the float's shortest form: 1.234, not 1.2339999675750732
      out_.append(buf, r.ptr);
    }
    end_array();
  }
  void begin_array(std::string_view n, std::size_t size, bool) override {
    if (key(n)) out_ += '[';
    stack_.push_back({size, 0});
  }
  void end_array() override {
    Frame f = stack_.back();
    stack_.pop_back();
    if (!shown()) return;
    if (f.size > limit()) out_ += ", …";  // text form only: JSON has no limit
    out_ += ']';
    if (!json_ && stack_.empty() && f.size > limit()) {
      out_ += " (";
      put_number(out_, static_cast<int64_t>(f.size));
      out_ += ')';
    }
  }
  void finish() {
    if (json_) out_ += any_ ? "}" : "{}";
  }

 private:
  struct Frame {
    std::size_t size, next;
  };
  std::size_t limit() const { return json_ || opt_.text_max == 0 ? SIZE_MAX : opt_.text_max; }
  bool shown() const {
    for (const Frame& f : stack_)
      if (f.next > limit()) return false;
    return true;
  }
  // Writes what goes before a value; false when the value is cut off (text form, long arrays).
  bool key(std::string_view n) {
    if (!stack_.empty()) {
      std::size_t i = stack_.back().next++;
      if (!shown()) return false;
      if (i > 0) out_ += json_ ? "," : ", ";
      return true;
    }
    if (json_) {
      out_ += any_ ? "," : "{";
      out_ += json_escape(n);
      out_ += ':';
    } else {
      if (any_) out_ += '\n';
      out_ += indent_;
      out_ += n;
      out_ += ": ";
    }
    any_ = true;
    return true;
  }

  std::string& out_;
  bool json_;
  const ConvertOptions& opt_;
  std::string_view indent_;
  std::vector<Frame> stack_;
  bool any_ = false;
};

// ---- CSV: names or values of the flattened scalar columns ----

class CsvWriter : public FieldSink {
 public:
  CsvWriter(std::string& out, bool header) : out_(out), header_(header) {}
  void integer(std::string_view n, int64_t v) override {
    if (cell(n)) put_number(out_, v);
  }
  void real(std::string_view n, double v) override {
    if (cell(n)) put_number(out_, v, nullptr);
  }
  void boolean(std::string_view n, bool v) override {
    if (cell(n)) out_ += v ? '1' : '0';
  }
  void text(std::string_view n, const std::string& v) override {
    if (!cell(n)) return;
    if (v.find_first_of(",\"\r\n") == std::string::npos) {
      out_ += v;
      return;
    }
    out_ += '"';
    for (char c : v) out_.append(c == '"' ? 2 : 1, c);
    out_ += '"';
  }
  void bytes(std::string_view, const std::vector<uint8_t>&) override {}
  void begin_array(std::string_view n, std::size_t, bool fixed) override {
    std::string name = column(n);
    stack_.push_back({std::move(name), 0, !fixed || (!stack_.empty() && stack_.back().skip)});
  }
  void end_array() override { stack_.pop_back(); }

 private:
  struct Frame {
    std::string prefix;
    std::size_t next;
    bool skip;  // a variable array (or inside one): summarised by its length column only
  };
  // The column name of the next value: the field name, or prefix_index inside fixed arrays.
  std::string column(std::string_view n) {
    if (stack_.empty()) return std::string(n);
    Frame& f = stack_.back();
    return f.prefix + "_" + std::to_string(f.next++);
  }
  bool cell(std::string_view n) {
    if (!stack_.empty() && stack_.back().skip) return false;
    std::string name = column(n);
    if (columns_++ > 0) out_ += ',';
    if (header_) out_ += name;
    return !header_;
  }

  std::string& out_;
  bool header_;
  std::vector<Frame> stack_;
  int columns_ = 0;
};

struct NullSink : FieldSink {
  bool wants_values() const override { return false; }
  void integer(std::string_view, int64_t) override {}
  void real(std::string_view, double) override {}
  void boolean(std::string_view, bool) override {}
  void text(std::string_view, const std::string&) override {}
  void bytes(std::string_view, const std::vector<uint8_t>&) override {}
  void begin_array(std::string_view, std::size_t, bool) override {}
  void end_array() override {}
};

std::string fixed(double v, int decimals) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(decimals);
  s << v;
  return s.str();
}

std::string human_bytes(int64_t b) {
  const char* units[] = {"B", "KB", "MB", "GB"};
  double v = static_cast<double>(b);
  int u = 0;
  while (v >= 1024 && u < 3) v /= 1024, ++u;
  return u == 0 ? std::to_string(b) + " B" : fixed(v, 1) + " " + units[u];
}

std::string channel_list(const std::map<std::string, int64_t>& seen) {
  std::string s;
  for (const auto& [name, n] : seen) s += (s.empty() ? "" : ", ") + name;
  return s.empty() ? "none" : s;
}

}  // namespace

// ---- types ----

const std::vector<TypeInfo>& known_types() {
  static const std::vector<TypeInfo> types = [] {
    std::vector<TypeInfo> t;
    registry::for_each_type([&](const auto* tag) { t.push_back(entry<std::remove_cvref_t<decltype(*tag)>>()); });
    return t;
  }();
  return types;
}

const TypeInfo* find_type(int64_t fp) {
  for (const TypeInfo& t : known_types())
    if (t.hash == fp) return &t;
  return nullptr;
}

std::optional<int64_t> fingerprint(const uint8_t* data, std::size_t size) {
  if (size < 8) return std::nullopt;
  return be64(data);
}

const TypeInfo* decodable_type(const uint8_t* data, std::size_t size) {
  auto fp = fingerprint(data, size);
  const TypeInfo* t = fp ? find_type(*fp) : nullptr;
  NullSink sink;
  return t && t->visit(data, static_cast<int>(size), sink) ? t : nullptr;
}

// ---- conversions ----

std::string json_escape(std::string_view s) {
  std::string out = "\"";
  for (std::size_t i = 0; i < s.size();) {
    auto c = static_cast<unsigned char>(s[i]);
    std::size_t n = utf8_length(s, i);
    if (n == 0) {
      out += "\\ufffd";
      ++i;
      continue;
    }
    if (c == '"' || c == '\\') {
      out += '\\';
      out += static_cast<char>(c);
    } else if (c == '\n') {
      out += "\\n";
    } else if (c == '\t') {
      out += "\\t";
    } else if (c == '\r') {
      out += "\\r";
    } else if (c < 0x20 || c == 0x7F) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", c);
      out += buf;
    } else {
      out.append(s.substr(i, n));
    }
    i += n;
  }
  return out + "\"";
}

bool to_json(const TypeInfo& type, const uint8_t* data, int size, std::string& out,
             const ConvertOptions& opt) {
  std::string s;
  ValueWriter w(s, true, opt, "");
  if (!type.visit(data, size, w)) return false;
  w.finish();
  out += s;
  return true;
}

bool to_text(const TypeInfo& type, const uint8_t* data, int size, std::string& out,
             const ConvertOptions& opt, std::string_view indent) {
  std::string s;
  ValueWriter w(s, false, opt, indent);
  if (!type.visit(data, size, w)) return false;
  out += s;
  return true;
}

std::string csv_header(const TypeInfo& type) {
  std::string s;
  CsvWriter w(s, true);
  type.visit_zero(w);
  return s;
}

bool csv_row(const TypeInfo& type, const uint8_t* data, int size, std::string& out) {
  std::string s;
  CsvWriter w(s, false);
  if (!type.visit(data, size, w)) return false;
  out += s;
  return true;
}

// ---- statistics ----

void Traffic::add(const std::string& channel, int64_t receive_utime, const uint8_t* data, int size) {
  Tally& t = channels_[channel];
  ++t.count;
  t.bytes += size;
  ++messages_;
  bytes_ += size;
  auto fp = fingerprint(data, static_cast<std::size_t>(std::max(size, 0)));
  const TypeInfo* known = fp ? find_type(*fp) : nullptr;
  std::string name = known ? std::string(known->name) : "?";
  if (std::find(t.types.begin(), t.types.end(), name) == t.types.end()) t.types.push_back(name);
  bool ok = known && decodable_type(data, static_cast<std::size_t>(size)) == known;
  if (!ok) ++t.undecodable;
  if (base_ == TimeBase::kSim && !ok) return;  // no trustworthy utime
  int64_t when = base_ == TimeBase::kSim ? be64(data + 8) : receive_utime;  // utime is every type's first field
  if (t.timed > 0) {
    // In double: a corrupt utime (any int64) must not overflow the subtraction.
    double gap = static_cast<double>(when) - static_cast<double>(t.last_us);
    double k = static_cast<double>(t.timed);  // gaps so far + 1
    double d = gap - t.gap_mean;
    t.gap_mean += d / k;
    t.gap_m2 += d * (gap - t.gap_mean);
  } else {
    t.first_us = when;
  }
  t.last_us = when;
  ++t.timed;
  min_time_ = any_time_ ? std::min(min_time_, when) : when;
  max_time_ = any_time_ ? std::max(max_time_, when) : when;
  any_time_ = true;
}

std::vector<ChannelRow> Traffic::rows() const {
  std::vector<ChannelRow> rows;
  for (const auto& [name, t] : channels_) {
    ChannelRow r;
    static_cast<ChannelCounts&>(r) = t;
    r.channel = name;
    bool unknown = false;
    for (const std::string& ty : t.types) {
      if (ty == "?") unknown = true;
      else r.type += (r.type.empty() ? "" : "|") + ty;
    }
    if (unknown) r.type += r.type.empty() ? "?" : "|?";  // unknown fingerprints last
    if (t.timed >= 2 && t.gap_mean > 0) {
      r.hz = 1e6 / t.gap_mean;
      r.jitter_ms = std::sqrt(t.gap_m2 / static_cast<double>(t.timed - 1)) / 1e3;
      r.kib_per_s = r.hz * static_cast<double>(t.bytes) / static_cast<double>(t.count) / 1024.0;
    }
    rows.push_back(std::move(r));
  }
  return rows;
}

double Traffic::duration_s() const {
  return any_time_ ? (static_cast<double>(max_time_) - static_cast<double>(min_time_)) * 1e-6 : 0;
}

std::string format_table(const std::vector<ChannelRow>& rows) {
  const std::vector<std::string> head = {"channel", "type", "count", "Hz", "jitter ms", "KB/s", "undecodable"};
  std::vector<std::vector<std::string>> cells;
  for (const ChannelRow& r : rows) {
    bool rated = r.hz > 0;
    cells.push_back({r.channel, r.type, std::to_string(r.count), rated ? fixed(r.hz, 2) : "-",
                     rated ? fixed(r.jitter_ms, 3) : "-", rated ? fixed(r.kib_per_s, 2) : "-",
                     std::to_string(r.undecodable)});
  }
  std::vector<std::size_t> width(head.size());
  for (std::size_t c = 0; c < head.size(); ++c) {
    width[c] = std::max<std::size_t>(head[c].size(), 3);
    for (const auto& row : cells) width[c] = std::max(width[c], row[c].size());
  }
  auto line = [&](const std::vector<std::string>& v) {
    std::string s = "|";
    for (std::size_t c = 0; c < v.size(); ++c) {
      std::string pad(width[c] - v[c].size(), ' ');
      s += " " + (c < 2 ? v[c] + pad : pad + v[c]) + " |";  // text left, numbers right
    }
    return s + "\n";
  };
  std::string out = line(head) + "|";
  for (std::size_t c = 0; c < head.size(); ++c)
    out += c < 2 ? ":" + std::string(width[c] + 1, '-') + "|" : std::string(width[c] + 1, '-') + ":|";
  out += "\n";
  for (const auto& row : cells) out += line(row);
  return out;
}

std::string format_summary(const std::string& source, const Traffic& traffic) {
  std::size_t channels = traffic.rows().size();
  std::string s = source + ": " + std::to_string(traffic.messages()) + " messages on " +
                  std::to_string(channels) + (channels == 1 ? " channel" : " channels") + " over " +
                  fixed(traffic.duration_s(), 3) + " s (" +
                  (traffic.base() == TimeBase::kSim ? "sim time" : "receive time") + "), " +
                  human_bytes(traffic.bytes());
  return s;
}

Traffic log_traffic(const std::string& path, TimeBase base, LogSummary* summary) {
  Traffic traffic(base);
  LogSummary s = read_log(path, [&](const LogEvent& ev) {
    traffic.add(ev.channel, ev.timestamp, ev.data, ev.size);
    return true;
  });
  if (summary) *summary = s;
  return traffic;
}

Traffic listen(Bus& bus, double seconds, TimeBase base, const std::atomic<bool>* stop,
               const std::function<void()>& on_listening) {
  Traffic traffic(base);
  bus.subscribe_raw(".*", [&](const RawMessage* rb, const std::string& ch) {
    traffic.add(ch, rb->recv_utime, static_cast<const uint8_t*>(rb->data), static_cast<int>(rb->data_size));
  });
  if (on_listening) on_listening();
  auto end = std::chrono::steady_clock::now() + std::chrono::duration<double>(seconds);
  while (!(stop && stop->load())) {
    auto left = std::chrono::duration_cast<std::chrono::milliseconds>(end - std::chrono::steady_clock::now());
    if (left.count() <= 0) break;
    bus.handle(static_cast<int>(std::min<int64_t>(left.count(), 100)));
  }
  return traffic;
}

// ---- dump / csv ----

ExtractResult dump(const std::string& path, const DumpOptions& opt, std::ostream& out) {
  ExtractResult res;
  std::map<std::string, int64_t> seen;
  int64_t t0 = -1;
  std::string s;
  res.log = read_log(path, [&](const LogEvent& ev) {
    if (t0 < 0) t0 = ev.timestamp;
    ++seen[ev.channel];
    if (!opt.channel.empty() && ev.channel != opt.channel) return true;
    if (opt.limit >= 0 && res.written >= opt.limit) return false;
    auto fp = fingerprint(ev.data, static_cast<std::size_t>(ev.size));
    const TypeInfo* type = fp ? find_type(*fp) : nullptr;
    s.clear();
    bool ok = false;
    if (opt.json) {
      s = "{\"channel\":" + json_escape(ev.channel) + ",\"timestamp\":" + std::to_string(ev.timestamp) +
          ",\"type\":" + (type ? json_escape(type->name) : "null") + ",\"size\":" + std::to_string(ev.size) +
          ",\"msg\":";
      ok = type && to_json(*type, ev.data, ev.size, s, opt.convert);
      if (!ok) s += "null,\"error\":" + json_escape(type ? "decode failed" : "unknown fingerprint");
      s += "}\n";
    } else {
      s = "#" + std::to_string(ev.index) + " " + ev.channel + "  +" +
          fixed((static_cast<double>(ev.timestamp) - static_cast<double>(t0)) * 1e-6, 6) + " s  " +
          (type ? std::string(type->name) : "?") + "  " + std::to_string(ev.size) + " B\n";
      ok = type && to_text(*type, ev.data, ev.size, s, opt.convert);
      if (!ok) {
        char fpbuf[24] = "-";
        if (fp) std::snprintf(fpbuf, sizeof fpbuf, "0x%016llx", static_cast<unsigned long long>(*fp));
        s += std::string("  (undecodable: ") + (type ? "decode failed" : "unknown fingerprint ") +
             (type ? "" : fpbuf) + ")";
      }
      s += "\n\n";  // a blank line between messages
    }
    if (!ok) ++res.skipped;
    ++res.written;
    out << s;
    return true;
  });
  if (!opt.channel.empty() && seen.count(opt.channel) == 0)
    throw InputError(path + ": no channel '" + opt.channel + "' (channels: " + channel_list(seen) + ")");
  return res;
}

ExtractResult write_csv(const std::string& path, const std::string& channel,
                        const std::function<std::ostream&()>& open_out) {
  ExtractResult res;
  std::map<std::string, int64_t> seen;
  const TypeInfo* type = nullptr;
  std::ostream* out = nullptr;
  std::string row;
  res.log = read_log(path, [&](const LogEvent& ev) {
    ++seen[ev.channel];
    if (ev.channel != channel) return true;
    const TypeInfo* t = decodable_type(ev.data, static_cast<std::size_t>(ev.size));
    if (!type && t) {  // the first decodable message fixes the columns
      type = t;
      out = &open_out();
      *out << csv_header(*type) << '\n';
    }
    row.clear();
    if (!type || t != type || !csv_row(*type, ev.data, ev.size, row)) {
      ++res.skipped;
      return true;
    }
    *out << row << '\n';
    ++res.written;
    return true;
  });
  if (seen.count(channel) == 0)
    throw InputError(path + ": no channel '" + channel + "' (channels: " + channel_list(seen) + ")");
  if (!type)
    throw InputError(path + ": channel '" + channel + "' has " + std::to_string(seen[channel]) +
                     (seen[channel] == 1 ? " message" : " messages") + " but none of a known type");
  return res;
}

}  // namespace detour::inspect
