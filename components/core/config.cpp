// Strict YAML configuration (see config.hpp).
#include "config.hpp"

#include <algorithm>
#include <filesystem>
#include <map>

namespace detour::config {
namespace fs = std::filesystem;

namespace {

using SourceMap = std::map<std::string, Source>;

std::string join_path(const std::string& prefix, const std::string& key) {
  return prefix.empty() ? key : prefix + "." + key;
}

// Records the file and line of every key and list element below `node`.
void record_sources(const YAML::Node& node, const std::string& prefix, const std::string& file, SourceMap* out) {
  if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) {
      std::string path = join_path(prefix, it->first.as<std::string>());
      (*out)[path] = Source{file, it->first.Mark().line + 1};
      record_sources(it->second, path, file, out);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) {
      std::string path = prefix + "[" + std::to_string(i) + "]";
      (*out)[path] = Source{file, node[i].Mark().line + 1};
      record_sources(node[i], path, file, out);
    }
  }
}

void drop_sources_below(const std::string& path, SourceMap* m) {
  for (auto it = m->begin(); it != m->end();) {
    const std::string& k = it->first;
    bool below = k.size() > path.size() && k.compare(0, path.size(), path) == 0 &&
                 (k[path.size()] == '.' || k[path.size()] == '[');
    it = below ? m->erase(it) : std::next(it);
  }
}

// Deep-merges `over` into `base` in place: maps recursively, everything else replaces.
void merge_into(YAML::Node base, const YAML::Node& over, const std::string& prefix, SourceMap* sources) {
  for (auto it = over.begin(); it != over.end(); ++it) {
    std::string key = it->first.as<std::string>();
    std::string path = join_path(prefix, key);
    YAML::Node existing = base[key];
    if (existing.IsDefined() && existing.IsMap() && it->second.IsMap()) {
      merge_into(existing, it->second, path, sources);
    } else {
      drop_sources_below(path, sources);
      base[key] = YAML::Clone(it->second);
    }
  }
}

std::string line_of(const YAML::Node& n) { return std::to_string(std::max(0, n.Mark().line + 1)); }

// What the rest of this file relies on: every map key is a plain scalar (dotted paths name keys; a
// list or map as key would make as<std::string>() throw), nesting stays shallow and aliases do not
// expand without bound (an alias cycle or a "billion laughs" document would recurse or walk forever).
constexpr int kMaxDepth = 64;
constexpr int kMaxNodes = 200000;
void check_structure(const YAML::Node& node, const std::string& name, int depth, int* nodes) {
  if (depth > kMaxDepth) throw Error(name + ":" + line_of(node) + ": nested deeper than " + std::to_string(kMaxDepth) + " levels");
  if (++*nodes > kMaxNodes)
    throw Error(name + ": more than " + std::to_string(kMaxNodes) + " values (aliases expanded); not a configuration");
  if (node.IsMap()) {
    // yaml-cpp keeps both entries of a repeated key and reads the first: a later edit of the second
    // would silently do nothing.
    std::map<std::string, std::string> seen;  // key -> line
    for (auto it = node.begin(); it != node.end(); ++it) {
      if (!it->first.IsScalar() && !it->first.IsNull())
        throw Error(name + ":" + line_of(it->first) + ": keys must be plain names, not lists or maps");
      const std::string key = it->first.IsNull() ? std::string("~") : it->first.Scalar();
      if (auto [at, fresh] = seen.emplace(key, line_of(it->first)); !fresh)
        throw Error(name + ":" + line_of(it->first) + ": key '" + key + "' given twice (first at line " + at->second + ")");
      check_structure(it->second, name, depth + 1, nodes);
    }
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) check_structure(node[i], name, depth + 1, nodes);
  }
}
void check_structure(const YAML::Node& node, const std::string& name) {
  int nodes = 0;
  check_structure(node, name, 0, &nodes);
}

YAML::Node parse_text(const std::string& text, const std::string& name) {
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::ParserException& e) {
    throw Error(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw Error(name + ": cannot parse: " + e.what());
  }
  check_structure(node, name);
  return node;
}

}  // namespace

Document::Document() : root_(YAML::NodeType::Map), sources_(std::make_shared<SourceMap>()), name_("<empty>") {}

static Document document_from_node(YAML::Node node, const std::string& name) {
  if (node.IsNull() || !node.IsDefined()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) throw Error(name + ":1: the document must be a map of sections");
  SourceMap sources;
  record_sources(node, "", name, &sources);
  return Document().merged_with(node, sources);
}

Document Document::merged_with(const YAML::Node& node, const std::map<std::string, Source>& sources) const {
  Document out = *this;  // the copy clones the tree
  out.sources_ = std::make_shared<SourceMap>(*sources_);
  merge_into(out.root_, node, "", out.sources_.get());
  for (const auto& [k, v] : sources) (*out.sources_)[k] = v;
  return out;
}

Document Document::from_string(const std::string& yaml, const std::string& name) {
  Document d = document_from_node(parse_text(yaml, name), name);
  d.name_ = name;
  return d;
}

static Document load_recursive(const fs::path& path, int depth) {
  const std::string name = path.lexically_normal().string();
  if (depth > 16) throw Error(name + ": includes nested deeper than 16 (a cycle?)");
  if (!fs::exists(path)) throw Error(name + ": file not found");
  YAML::Node node;
  try {
    node = YAML::LoadFile(path.string());
  } catch (const YAML::ParserException& e) {
    throw Error(name + ":" + std::to_string(e.mark.line + 1) + ": YAML syntax error: " + e.msg);
  } catch (const YAML::Exception& e) {
    throw Error(name + ": cannot read: " + e.what());
  }
  check_structure(node, name);
  if (node.IsNull()) node = YAML::Node(YAML::NodeType::Map);
  if (!node.IsMap()) throw Error(name + ":1: the document must be a map of sections");
  Document result;
  if (YAML::Node inc = node["include"]) {
    std::vector<std::string> files;
    try {
      if (inc.IsScalar()) files.push_back(inc.as<std::string>());
      else if (inc.IsSequence())
        for (const auto& f : inc) files.push_back(f.as<std::string>());
      else
        throw YAML::Exception(inc.Mark(), "");
    } catch (const YAML::Exception&) {
      throw Error(name + ":" + std::to_string(inc.Mark().line + 1) + ": include must be a file name or a list of them");
    }
    for (const auto& f : files) {
      fs::path p = fs::path(f).is_absolute() ? fs::path(f) : path.parent_path() / f;
      result.merge(load_recursive(p, depth + 1));
    }
    node.remove("include");
  }
  result.merge(document_from_node(node, name));
  result.set_name(name);
  return result;
}

Document Document::load_file(const std::string& path) { return load_recursive(fs::path(path), 0); }

void Document::merge(const Document& other) {
  *this = merged_with(other.root_, *other.sources_);
}

void Document::apply_set(const std::string& assignment) {
  auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw Error("--set " + assignment + ": expected key.path=value");
  std::string key = assignment.substr(0, eq);
  std::string text = assignment.substr(eq + 1);
  YAML::Node value = parse_text(text.empty() ? "''" : text, "--set " + assignment);
  // Build {a: {b: {c: value}}} and merge it.
  std::vector<std::string> parts;
  std::size_t start = 0;
  while (true) {
    auto dot = key.find('.', start);
    parts.push_back(key.substr(start, dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const auto& p : parts)
    if (p.empty()) throw Error("--set " + assignment + ": empty key part in '" + key + "'");
  YAML::Node tree = value;
  for (auto it = parts.rbegin(); it != parts.rend(); ++it) {
    YAML::Node m(YAML::NodeType::Map);
    m[*it] = tree;
    tree = m;
  }
  SourceMap sources;
  std::string path;
  for (const auto& p : parts) {
    path = join_path(path, p);
    sources[path] = Source{"--set " + assignment, 0};
  }
  record_sources(value, key, "--set " + assignment, &sources);
  for (auto& [k, v] : sources) v.line = 0;
  *this = merged_with(tree, sources);
}

Section Document::root() const { return Section(root_, "", this); }

static Section descend(const Section& s, const std::string& rest) {
  if (rest.empty()) return s;
  auto dot = rest.find('.');
  if (dot == std::string::npos) return s.child(rest);
  return descend(s.child(rest.substr(0, dot)), rest.substr(dot + 1));
}

Section Document::section(const std::string& dotted_path) const { return descend(root(), dotted_path); }

Source Document::source_of(const std::string& dotted_path) const {
  std::string p = dotted_path;
  while (!p.empty()) {
    auto it = sources_->find(p);
    if (it != sources_->end()) return it->second;
    auto cut = p.find_last_of(".[");
    if (cut == std::string::npos) break;
    p = p.substr(0, cut);
  }
  return Source{name_, 0};
}

std::string Document::to_string() const {
  YAML::Emitter e;
  e << root_;
  return e.c_str();
}

bool Section::has(const std::string& key) const {
  return node_.IsDefined() && node_.IsMap() && node_[key].IsDefined();
}

Section Section::child(const std::string& key) const {
  YAML::Node n = (node_.IsDefined() && node_.IsMap()) ? node_[key] : YAML::Node();
  return Section(n, key_path(key), doc_);
}

Section Section::element(std::size_t i) const {
  return Section(node_[i], path_ + "[" + std::to_string(i) + "]", doc_);
}

Source Section::source(const std::string& key) const {
  std::string p = key.empty() ? path_ : key_path(key);
  return doc_ ? doc_->source_of(p) : Source{"<config>", 0};
}

void Section::fail(const std::string& key, const std::string& what) const {
  std::string p = key.empty() ? path_ : key_path(key);
  throw Error(source(key).str() + ": " + (p.empty() ? std::string("document") : p) + ": " + what);
}

std::vector<std::string> Section::keys() const {
  std::vector<std::string> out;
  if (node_.IsDefined() && node_.IsMap())
    for (auto it = node_.begin(); it != node_.end(); ++it) out.push_back(it->first.as<std::string>());
  return out;
}

namespace detail {

std::string yaml_str(const YAML::Node& n) {
  YAML::Emitter e;
  e << YAML::Flow << n;
  return e.c_str();
}

void Loader::param(const char* key, bool& value, const char*) {
  seen_.push_back(key);
  if (!s_.has(key)) return;
  const YAML::Node& n = s_.node()[key];
  try {
    if (!n.IsScalar()) throw YAML::Exception(n.Mark(), "");
    value = n.as<bool>();
  } catch (const YAML::Exception&) {
    s_.fail(key, "must be true or false");
  }
}

void Loader::param(const char* key, std::string& value, const char*) {
  seen_.push_back(key);
  if (!s_.has(key)) return;
  const YAML::Node& n = s_.node()[key];
  if (!n.IsScalar()) s_.fail(key, "must be a string");
  value = n.Scalar();
}

void Loader::choice(const char* key, std::string& value, std::vector<std::string> allowed, const char* doc) {
  std::string v = value;
  param(key, v, doc);
  if (std::find(allowed.begin(), allowed.end(), v) == allowed.end()) {
    std::string list;
    for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
    s_.fail(key, "'" + v + "' is not one of {" + list + "}");
  }
  value = v;
}

void Loader::vec(const char* key, std::vector<double>& value, std::size_t min_size, std::size_t max_size,
                 double lo, double hi, const char* unit, const char*) {
  seen_.push_back(key);
  if (!s_.has(key)) return;
  const YAML::Node& n = s_.node()[key];
  auto sizes = [&] {
    return min_size == max_size ? std::to_string(min_size)
                                : std::to_string(min_size) + " to " + std::to_string(max_size);
  };
  if (!n.IsSequence() || n.size() < min_size || n.size() > max_size)
    s_.fail(key, "must be a list of " + sizes() + " numbers");
  std::vector<double> out;
  for (std::size_t i = 0; i < n.size(); ++i) {
    double d = 0;
    try {
      d = n[i].as<double>();
    } catch (const YAML::Exception&) {
      s_.fail(key, "element " + std::to_string(i) + " is not a number");
    }
    if (!(d >= lo && d <= hi)) {
      std::ostringstream o;
      o << "element " << i << " = " << d << " is out of range " << range_str(lo, hi)
        << (unit && *unit ? std::string(" ") + unit : "");
      s_.fail(key, o.str());
    }
    out.push_back(d);
  }
  value = out;
}

void Loader::strings(const char* key, std::vector<std::string>& value, const char*) {
  seen_.push_back(key);
  if (!s_.has(key)) return;
  const YAML::Node& n = s_.node()[key];
  if (!n.IsSequence()) s_.fail(key, "must be a list of strings");
  value.clear();
  for (const auto& e : n) {
    if (!e.IsScalar()) s_.fail(key, "must be a list of strings");
    value.push_back(e.Scalar());
  }
}

void Loader::finish() {
  for (const auto& k : s_.keys()) {
    if (std::find(seen_.begin(), seen_.end(), k) != seen_.end()) continue;
    std::string known;
    for (const auto& s : seen_) known += (known.empty() ? "" : ", ") + s;
    s_.fail(k, "unknown key (known keys: " + known + ")");
  }
}

void Validator::choice(const char* key, std::string& value, std::vector<std::string> allowed, const char*) {
  if (std::find(allowed.begin(), allowed.end(), value) == allowed.end()) fail(key, "'" + value + "' not allowed");
}

void Validator::vec(const char* key, std::vector<double>& value, std::size_t min_size, std::size_t max_size,
                    double lo, double hi, const char*, const char*) {
  if (value.size() < min_size || value.size() > max_size) fail(key, "wrong list size");
  for (double d : value)
    if (!(d >= lo && d <= hi)) fail(key, "element out of range " + range_str(lo, hi));
}

void Dumper::vec(const char* key, std::vector<double>& value, std::size_t, std::size_t, double, double, const char*,
                 const char*) {
  YAML::Node seq(YAML::NodeType::Sequence);
  for (double d : value) seq.push_back(d);
  seq.SetStyle(YAML::EmitterStyle::Flow);
  node_[key] = seq;
}

void Dumper::strings(const char* key, std::vector<std::string>& value, const char*) {
  YAML::Node seq(YAML::NodeType::Sequence);
  for (const auto& s : value) seq.push_back(s);
  seq.SetStyle(YAML::EmitterStyle::Flow);
  node_[key] = seq;
}

void Describer::param(const char* key, bool& value, const char* doc) {
  out_->push_back({join(key), "bool", value ? "true" : "false", "{true, false}", "", doc});
}
void Describer::param(const char* key, std::string& value, const char* doc) {
  out_->push_back({join(key), "string", value, "", "", doc});
}
void Describer::choice(const char* key, std::string& value, std::vector<std::string> allowed, const char* doc) {
  std::string list;
  for (const auto& a : allowed) list += (list.empty() ? "" : ", ") + a;
  out_->push_back({join(key), "choice", value, "{" + list + "}", "", doc});
}
void Describer::vec(const char* key, std::vector<double>& value, std::size_t, std::size_t, double lo, double hi,
                    const char* unit, const char* doc) {
  YAML::Node seq(YAML::NodeType::Sequence);
  for (double d : value) seq.push_back(d);
  out_->push_back({join(key), "list<double>", yaml_str(seq), range_str(lo, hi), unit, doc});
}
void Describer::strings(const char* key, std::vector<std::string>& value, const char* doc) {
  YAML::Node seq(YAML::NodeType::Sequence);
  for (const auto& s : value) seq.push_back(s);
  out_->push_back({join(key), "list<string>", yaml_str(seq), "", "", doc});
}

}  // namespace detail
}  // namespace detour::config
