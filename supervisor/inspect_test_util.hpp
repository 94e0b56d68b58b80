// Test helpers for detour-inspect: encoding messages, writing LCM logs (the record stream), running the executable, and
// a minimal JSON reader so that the tests parse what the tool writes instead of matching text.
#pragma once

#include <cstdio>
#include <cstring>
#include <map>
#include <memory>
#include <stdexcept>
#include <string>
#include <sys/wait.h>
#include <vector>

#include "lcmtypes/record_stream.hpp"

namespace detour::inspect::testing {

template <class Msg>
std::vector<uint8_t> encode(const Msg& m) {
  return encode_message(m);
}

inline void write_event(record::LogWriter& log, const std::string& channel, int64_t timestamp,
                        const std::vector<uint8_t>& data) {
  log.write(channel, timestamp, data);
}

struct RunResult {
  int code;
  std::string out;  // stdout and stderr together
};
// Runs a shell command line and collects its output and exit code.
inline RunResult run(const std::string& cmd) {
  RunResult r{-1, ""};
  FILE* p = ::popen((cmd + " 2>&1").c_str(), "r");
  if (!p) return r;
  char buf[4096];
  std::size_t n;
  while ((n = std::fread(buf, 1, sizeof buf, p)) > 0) r.out.append(buf, n);
  int status = ::pclose(p);
  r.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
  return r;
}

// Just enough JSON: objects, arrays, strings (with \u escapes), numbers, true/false/null.
struct Json {
  enum Kind { kNull, kBool, kNumber, kString, kArray, kObject } kind = kNull;
  bool b = false;
  double num = 0;
  std::string str;
  std::vector<Json> arr;
  std::map<std::string, Json> obj;
  const Json& operator[](const std::string& k) const {
    auto it = obj.find(k);
    if (kind != kObject || it == obj.end()) throw std::runtime_error("no key " + k);
    return it->second;
  }
  const Json& operator[](std::size_t i) const { return arr.at(i); }
  bool has(const std::string& k) const { return obj.count(k) > 0; }

  static Json parse(const std::string& s) {
    std::size_t i = 0;
    Json j = value(s, i);
    ws(s, i);
    if (i != s.size()) throw std::runtime_error("trailing text in JSON at " + std::to_string(i));
    return j;
  }

 private:
  static void ws(const std::string& s, std::size_t& i) {
    while (i < s.size() && (s[i] == ' ' || s[i] == '\n' || s[i] == '\t' || s[i] == '\r')) ++i;
  }
  static void expect(const std::string& s, std::size_t& i, char c) {
    ws(s, i);
    if (i >= s.size() || s[i] != c) throw std::runtime_error(std::string("expected ") + c + " at " + std::to_string(i));
    ++i;
  }
  static std::string string(const std::string& s, std::size_t& i) {
    expect(s, i, '"');
    std::string out;
    while (i < s.size() && s[i] != '"') {
      char c = s[i++];
      if (static_cast<unsigned char>(c) < 0x20) throw std::runtime_error("raw control character in string");
      if (c != '\\') {
        out += c;
        continue;
      }
      char e = s.at(i++);
      if (e == 'n') out += '\n';
      else if (e == 't') out += '\t';
      else if (e == 'r') out += '\r';
      else if (e == 'u') {
        unsigned cp = std::stoul(s.substr(i, 4), nullptr, 16);
        i += 4;
        if (cp < 0x80) out += static_cast<char>(cp);
        else if (cp < 0x800) out += static_cast<char>(0xC0 | (cp >> 6)), out += static_cast<char>(0x80 | (cp & 0x3F));
        else
          out += static_cast<char>(0xE0 | (cp >> 12)), out += static_cast<char>(0x80 | ((cp >> 6) & 0x3F)),
              out += static_cast<char>(0x80 | (cp & 0x3F));
      } else if (e == '"' || e == '\\' || e == '/') out += e;
      else throw std::runtime_error("bad escape");
    }
    expect(s, i, '"');
    return out;
  }
  static Json value(const std::string& s, std::size_t& i) {
    ws(s, i);
    Json j;
    if (i >= s.size()) throw std::runtime_error("unexpected end of JSON");
    char c = s[i];
    if (c == '{' || c == '[') {  // members or elements, comma-separated, up to the closing bracket
      j.kind = c == '{' ? kObject : kArray;
      const char close = c == '{' ? '}' : ']';
      ++i;
      ws(s, i);
      if (s.at(i) == close) return ++i, j;
      for (;;) {
        if (j.kind == kObject) {
          std::string k = string(s, i);
          expect(s, i, ':');
          j.obj[k] = value(s, i);
        } else {
          j.arr.push_back(value(s, i));
        }
        ws(s, i);
        if (s.at(i) == close) return ++i, j;
        expect(s, i, ',');
      }
    }
    if (c == '"') {
      j.kind = kString;
      j.str = string(s, i);
      return j;
    }
    for (const char* word : {"true", "false", "null"})
      if (s.compare(i, std::strlen(word), word) == 0) {
        i += std::strlen(word);
        j.kind = word[0] == 'n' ? kNull : kBool;
        j.b = word[0] == 't';
        return j;
      }
    std::size_t used = 0;
    j.kind = kNumber;
    j.num = std::stod(s.substr(i, 32), &used);
    i += used;
    return j;
  }
};

}  // namespace detour::inspect::testing
