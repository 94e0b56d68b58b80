// Strict YAML configuration: one scenario document (with includes and --set overrides) and
// options structs that declare every key once, with its default, unit and range.
#pragma once

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <cstdint>
#include <limits>
#include <map>
#include <memory>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <vector>

namespace detour::config {

// Every configuration problem: one line naming the file, the line, the key and what is allowed.
class Error : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct Source {
  std::string file;  // file name, or "--set" for a command-line override
  int line = 0;      // 1-based; 0 when unknown
  std::string str() const { return line > 0 ? file + ":" + std::to_string(line) : file; }
};

class Section;

// A merged YAML document that remembers where every key came from.
// (yaml-cpp's Node::operator= writes through to the referenced node, so Document and Section
// rebind with Node::reset() instead: copies never alias each other's trees.)
class Document {
 public:
  Document();
  Document(const Document& o) : root_(YAML::Clone(o.root_)), sources_(o.sources_), name_(o.name_) {}
  Document& operator=(const Document& o) {
    if (this != &o) {
      root_.reset(YAML::Clone(o.root_));
      sources_ = o.sources_;
      name_ = o.name_;
    }
    return *this;
  }
  // Loads a file; a top-level `include: [a.yaml, ...]` (paths relative to the file) is merged
  // first, in order, and the file's own keys override what the includes set.
  static Document load_file(const std::string& path);
  static Document from_string(const std::string& yaml, const std::string& name = "<string>");
  // Applies "a.b.c=value"; value is parsed as YAML ("3", "[1, 2]", "true", "text").
  void apply_set(const std::string& assignment);
  // Merges another document over this one (maps recursively; scalars and lists replace).
  void merge(const Document& other);

  Section section(const std::string& dotted_path) const;
  Section root() const;
  YAML::Node yaml() const { return root_; }
  Source source_of(const std::string& dotted_path) const;
  std::string to_string() const;
  // A copy with `node` merged over this document's content and `sources` recorded.
  Document merged_with(const YAML::Node& node, const std::map<std::string, Source>& sources) const;
  void set_name(const std::string& name) { name_ = name; }

 private:
  friend class Section;
  YAML::Node root_;
  std::shared_ptr<std::map<std::string, Source>> sources_;
  std::string name_;
};

// A view of one node of a Document by its dotted path (may not exist: then defaults apply).
class Section {
 public:
  Section(YAML::Node node, std::string path, const Document* doc)
      : node_(std::move(node)), path_(std::move(path)), doc_(doc) {}
  Section(const Section& o) : node_(o.node_), path_(o.path_), doc_(o.doc_) {}
  Section& operator=(const Section&) = delete;
  bool exists() const { return node_.IsDefined() && !node_.IsNull(); }
  bool has(const std::string& key) const;
  Section child(const std::string& key) const;
  Section element(std::size_t i) const;
  std::size_t size() const { return node_.IsSequence() ? node_.size() : 0; }
  const YAML::Node& node() const { return node_; }
  const std::string& path() const { return path_; }
  std::string key_path(const std::string& key) const { return path_.empty() ? key : path_ + "." + key; }
  Source source(const std::string& key = "") const;
  // Throws Error "file:line: key: what".
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  std::vector<std::string> keys() const;

 private:
  YAML::Node node_;
  std::string path_;
  const Document* doc_;
};

// ---- Parameter declaration -------------------------------------------------------------
// An options struct declares its keys in one function:
//   template <class V> void visit(V& v) {
//     v.param("step_m", step_m, 0.01, 100.0, "m", "max extension per iteration");
//     v.choice("mode", mode, {"fixed", "shrinking"}, "near radius rule");
//     v.section("rim", rim);              // nested options struct
//     v.list("obstacles", obstacles);     // list of options structs
//   }
// and, when fields depend on each other, `std::string check() const` returning "" or the problem.
// load(), validate(), dump() and describe() all walk that one declaration.

struct ParamInfo {
  std::string key;   // dotted path
  std::string type;  // "double", "int", "bool", "string", "list<double>", ...
  std::string value; // current (default) value as YAML
  std::string range; // "[min, max]" or "{a, b}"
  std::string unit;
  std::string doc;
};

namespace detail {

template <class T>
std::string type_name();
template <class T>
std::string range_str(const T& lo, const T& hi);
std::string yaml_str(const YAML::Node& n);

template <class T>
concept HasCheck = requires(const T& t) {
  { t.check() } -> std::convertible_to<std::string>;
};

template <class T>
void run_check(const T& opts, const Section& s) {
  if constexpr (HasCheck<T>) {
    std::string problem = opts.check();
    if (!problem.empty()) s.fail("", problem);
  }
}

// Reads a Section into an options struct; every key not declared is an error.
class Loader {
 public:
  explicit Loader(const Section& s) : s_(s) {
    if (s_.exists() && !s_.node().IsMap()) s_.fail("", "must be a map of keys");
  }
  ~Loader() = default;

  template <class T>
  void param(const char* key, T& value, T lo, T hi, const char* unit, const char* doc);
  void param(const char* key, bool& value, const char* doc);
  void param(const char* key, std::string& value, const char* doc);
  void choice(const char* key, std::string& value, std::vector<std::string> allowed, const char* doc);
  // A list of numbers, with its allowed sizes and the range of each element.
  void vec(const char* key, std::vector<double>& value, std::size_t min_size, std::size_t max_size,
           double lo, double hi, const char* unit, const char* doc);
  void strings(const char* key, std::vector<std::string>& value, const char* doc);
  template <class T>
  void section(const char* key, T& sub) {
    seen_.push_back(key);
    Section child = s_.child(key);
    Loader l(child);
    sub.visit(l);
    l.finish();
    run_check(sub, child);
  }
  template <class T>
  void list(const char* key, std::vector<T>& items) {
    seen_.push_back(key);
    if (!s_.has(key)) return;
    Section child = s_.child(key);
    if (!child.node().IsSequence()) s_.fail(key, "must be a list");
    items.clear();
    for (std::size_t i = 0; i < child.size(); ++i) {
      T item{};
      Section e = child.element(i);
      Loader l(e);
      item.visit(l);
      l.finish();
      run_check(item, e);
      items.push_back(std::move(item));
    }
  }
  void finish();

 private:
  template <class T>
  T read_scalar(const char* key) const;
  Section s_;
  std::vector<std::string> seen_;
};

// Checks that the values held (e.g. the defaults) are within their declared ranges.
class Validator {
 public:
  explicit Validator(std::string prefix) : prefix_(std::move(prefix)) {}
  template <class T>
  void param(const char* key, T& value, T lo, T hi, const char*, const char*) {
    if (!(value >= lo && value <= hi))
      fail(key, yaml_of(value) + " out of range " + range_str(lo, hi));
  }
  void param(const char*, bool&, const char*) {}
  void param(const char*, std::string&, const char*) {}
  void choice(const char* key, std::string& value, std::vector<std::string> allowed, const char*);
  void vec(const char* key, std::vector<double>& value, std::size_t min_size, std::size_t max_size,
           double lo, double hi, const char*, const char*);
  void strings(const char*, std::vector<std::string>&, const char*) {}
  template <class T>
  void section(const char* key, T& sub) {
    Validator v(join(key));
    sub.visit(v);
    if constexpr (HasCheck<T>) {
      std::string p = sub.check();
      if (!p.empty()) throw Error(join(key) + ": " + p);
    }
  }
  template <class T>
  void list(const char* key, std::vector<T>& items) {
    for (std::size_t i = 0; i < items.size(); ++i) {
      Validator v(join(key) + "[" + std::to_string(i) + "]");
      items[i].visit(v);
    }
  }

 private:
  template <class T>
  static std::string yaml_of(const T& v) {
    std::ostringstream o;
    o << v;
    return o.str();
  }
  std::string join(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  [[noreturn]] void fail(const char* key, const std::string& what) const {
    throw Error("default " + join(key) + " = " + what);
  }
  std::string prefix_;
};

// Writes the values held to YAML (the resolved configuration of a run).
class Dumper {
 public:
  Dumper() : node_(YAML::NodeType::Map) {}
  template <class T>
  void param(const char* key, T& value, T, T, const char*, const char*) { node_[key] = value; }
  void param(const char* key, bool& value, const char*) { node_[key] = value; }
  void param(const char* key, std::string& value, const char*) { node_[key] = value; }
  void choice(const char* key, std::string& value, std::vector<std::string>, const char*) { node_[key] = value; }
  void vec(const char* key, std::vector<double>& value, std::size_t, std::size_t, double, double, const char*,
           const char*);
  void strings(const char* key, std::vector<std::string>& value, const char*);
  template <class T>
  void section(const char* key, T& sub) {
    Dumper d;
    sub.visit(d);
    node_[key] = d.node_;
  }
  template <class T>
  void list(const char* key, std::vector<T>& items) {
    YAML::Node seq(YAML::NodeType::Sequence);
    for (auto& it : items) {
      Dumper d;
      it.visit(d);
      seq.push_back(d.node_);
    }
    node_[key] = seq;
  }
  YAML::Node node() const { return node_; }

 private:
  YAML::Node node_;
};

// Lists every parameter with type, default, range, unit and doc (for --help and sweeps).
class Describer {
 public:
  explicit Describer(std::string prefix, std::vector<ParamInfo>* out) : prefix_(std::move(prefix)), out_(out) {}
  template <class T>
  void param(const char* key, T& value, T lo, T hi, const char* unit, const char* doc) {
    YAML::Node n;
    n = value;
    out_->push_back({join(key), type_name<T>(), yaml_str(n), range_str(lo, hi), unit, doc});
  }
  void param(const char* key, bool& value, const char* doc);
  void param(const char* key, std::string& value, const char* doc);
  void choice(const char* key, std::string& value, std::vector<std::string> allowed, const char* doc);
  void vec(const char* key, std::vector<double>& value, std::size_t min_size, std::size_t max_size, double lo,
           double hi, const char* unit, const char* doc);
  void strings(const char* key, std::vector<std::string>& value, const char* doc);
  template <class T>
  void section(const char* key, T& sub) {
    Describer d(join(key), out_);
    sub.visit(d);
  }
  template <class T>
  void list(const char* key, std::vector<T>&) {
    out_->push_back({join(key), "list", "[]", "", "", "list of entries"});
  }

 private:
  std::string join(const char* key) const { return prefix_.empty() ? key : prefix_ + "." + key; }
  std::string prefix_;
  std::vector<ParamInfo>* out_;
};

}  // namespace detail

// Reads `section` into `opts` strictly (unknown key, wrong type or out-of-range value: Error).
// A missing section leaves the defaults.
template <class T>
void load(const Section& section, T& opts) {
  detail::Loader l(section);
  opts.visit(l);
  l.finish();
  detail::run_check(opts, section);
}

// Loads the named top-level section of a document.
template <class T>
T load(const Document& doc, const std::string& section_name) {
  T opts{};
  load(doc.section(section_name), opts);
  return opts;
}

// Throws Error when the values held (the defaults, usually) break their own declaration.
template <class T>
void validate(T& opts, const std::string& prefix = "") {
  detail::Validator v(prefix);
  opts.visit(v);
  if constexpr (detail::HasCheck<T>) {
    std::string p = opts.check();
    if (!p.empty()) throw Error((prefix.empty() ? std::string("options") : prefix) + ": " + p);
  }
}

template <class T>
YAML::Node dump(T& opts) {
  detail::Dumper d;
  opts.visit(d);
  return d.node();
}

template <class T>
std::vector<ParamInfo> describe(T& opts, const std::string& prefix = "") {
  std::vector<ParamInfo> out;
  detail::Describer d(prefix, &out);
  opts.visit(d);
  return out;
}

// ---- template definitions ----
namespace detail {

template <class T>
std::string type_name() {
  if constexpr (std::is_same_v<T, double>) return "double";
  else if constexpr (std::is_same_v<T, int>) return "int";
  else if constexpr (std::is_same_v<T, int64_t>) return "int64";
  else return "number";
}

template <class T>
std::string range_str(const T& lo, const T& hi) {
  std::ostringstream o;
  o << "[" << lo << ", " << hi << "]";
  return o.str();
}

template <class T>
T Loader::read_scalar(const char* key) const {
  const YAML::Node& n = s_.node()[key];
  if (!n.IsScalar()) s_.fail(key, "must be a " + type_name<T>());
  try {
    if constexpr (std::is_integral_v<T>) {
      // Reject 2.5 for an int rather than silently truncating, and 1e300 or 2^32 + 80 rather than
      // casting out of range (undefined) or wrapping around into the allowed range.
      const double d = n.as<double>();
      if (d != std::trunc(d)) throw YAML::Exception(YAML::Mark(), "");
      if (!(d >= static_cast<double>(std::numeric_limits<T>::min()) &&
            d <= static_cast<double>(std::numeric_limits<T>::max())))
        s_.fail(key, "'" + n.Scalar() + "' is out of range for a " + type_name<T>());
      const int64_t i = n.as<int64_t>();
      if (i < static_cast<int64_t>(std::numeric_limits<T>::min()) || i > static_cast<int64_t>(std::numeric_limits<T>::max()))
        s_.fail(key, "'" + n.Scalar() + "' is out of range for a " + type_name<T>());
      return static_cast<T>(i);
    } else {
      return n.as<T>();
    }
  } catch (const YAML::Exception&) {
    s_.fail(key, "'" + n.Scalar() + "' is not a " + type_name<T>());
  }
}

template <class T>
void Loader::param(const char* key, T& value, T lo, T hi, const char* unit, const char*) {
  seen_.push_back(key);
  if (!s_.has(key)) return;
  T v = read_scalar<T>(key);
  if (!(v >= lo && v <= hi)) {
    std::ostringstream o;
    o << v << " is out of range " << range_str(lo, hi) << (unit && *unit ? std::string(" ") + unit : "");
    s_.fail(key, o.str());
  }
  value = v;
}

}  // namespace detail
}  // namespace detour::config
