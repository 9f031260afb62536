// SPDX-License-Identifier: MIT
// JSON text -> json with the input checks every case and sweep file gets (depth, duplicate keys,
// NUL bytes, size), the messages' clipping and quoting, and --set overrides.
#include "engine/setup/case_reader.h"

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <vector>

namespace bp2d {
namespace {

using json = nlohmann::json;

// a newline or terminal control in a message would break the one-line rule
std::string escape_controls(const std::string& s) {
  std::string out;
  for (unsigned char ch : s) {
    if (ch < 0x20 || ch == 0x7f) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\x%02x", ch);
      out += buf;
    } else {
      out += static_cast<char>(ch);
    }
    if (out.size() > kMaxMessageChars) break;  // cut below anyway
  }
  return out;
}


// "line L, column C" of a byte offset into text
std::string line_column(const std::string& text, size_t pos) {
  pos = std::min(pos, text.size());
  size_t line = 1, col = 1;
  for (size_t i = 0; i < pos; ++i) text[i] == '\n' ? (++line, col = 1) : ++col;
  return "line " + std::to_string(line) + ", column " + std::to_string(col);
}

// Builds the json as json::parse does, refusing what a case never needs and what would hurt
// later: nesting past kMaxJsonDepth (nlohmann's dump(), copy and == recurse, so a 1e5-deep array
// overflows the stack) and duplicate keys (nlohmann keeps the last one silently). Stops at the
// first problem and records where it is; never throws.
template <class Json>
class CheckedJsonBuilder {
 public:
  using number_integer_t = typename Json::number_integer_t;
  using number_unsigned_t = typename Json::number_unsigned_t;
  using number_float_t = typename Json::number_float_t;
  using string_t = typename Json::string_t;
  using binary_t = typename Json::binary_t;

  enum class Problem { none, syntax, overflow, depth, duplicate };
  Json root;
  Problem problem = Problem::none;
  std::string where;     // key path of the problem, e.g. specimen.width or x[0][1]
  std::string token;     // the offending text (overflow)
  std::string detail;    // nlohmann's description (syntax)
  size_t position = 0;   // byte offset of the problem (syntax, overflow)

  bool null() { return put(nullptr); }
  bool boolean(bool v) { return put(v); }
  bool number_integer(number_integer_t v) { return put(v); }
  bool number_unsigned(number_unsigned_t v) { return put(v); }
  bool number_float(number_float_t v, const string_t&) { return put(v); }
  bool string(string_t& v) { return put(std::move(v)); }
  bool binary(binary_t& v) { return put(Json::binary(std::move(v))); }
  bool start_object(size_t) { return open(Json::object()); }
  bool start_array(size_t) { return open(Json::array()); }
  bool end_object() { return close(); }
  bool end_array() { return close(); }
  bool key(string_t& k) {
    Frame& f = open_.back();
    const std::string at = (open_.size() > 1 ? "." : "") + k;
    if (!f.keys.insert(k).second) {
      f.at = at;
      return refuse(Problem::duplicate);
    }
    f.at = at;
    f.key = std::move(k);
    return true;
  }
  bool parse_error(size_t pos, const std::string& last_token, const typename Json::exception& e) {
    position = pos;
    token = last_token;
    if (e.id == 406) return refuse(Problem::overflow);  // out_of_range.406: number overflow
    // "[json.exception.parse_error.101] parse error at line 1, column 9: ...; last read: '...'":
    // keep from "parse error", and cut what it quotes
    std::string what = e.what();
    what = what.substr(std::min(what.size(), what.find("] ") + 2));
    const size_t quoted = what.find("; last read: '");
    if (quoted != std::string::npos) what = what.substr(0, quoted) + "; last read: '" + clip(token) + "'";
    detail = clip(what, 300);
    return refuse(Problem::syntax);
  }

 private:
  struct Frame {
    Json* node;
    std::string key;              // object: the key whose value comes next
    std::string at;               // path component of the element being read: ".key" or "[i]"
    std::set<std::string> keys;   // object: the keys seen
  };
  std::vector<Frame> open_;

  bool refuse(Problem p) {
    problem = p;
    where.clear();
    for (const Frame& f : open_) where += f.at;
    return false;
  }
  Json* slot() {
    if (open_.empty()) return &root;
    Frame& f = open_.back();
    if (f.node->is_object()) return &(*f.node)[f.key];
    f.node->push_back(nullptr);
    return &f.node->back();
  }
  void next_element() {
    if (open_.empty() || !open_.back().node->is_array()) return;
    std::string& at = open_.back().at;  // "[i]", built in place (operator+ here trips GCC 12's -Wrestrict)
    at = "[";
    at += std::to_string(open_.back().node->size());
    at += ']';
  }
  bool put(Json&& v) {
    *slot() = std::move(v);
    next_element();
    return true;
  }
  bool open(Json&& container) {
    if (open_.size() >= static_cast<size_t>(kMaxJsonDepth)) return refuse(Problem::depth);
    Json* s = slot();
    *s = std::move(container);
    open_.push_back({s, "", s->is_array() ? "[0]" : "", {}});
    return true;
  }
  bool close() {
    open_.pop_back();
    next_element();
    return true;
  }
};


// sax_parse with the builder; any problem a CaseError naming `source` and where
template <class Json>
Json checked_parse(const std::string& text, const std::string& source) {
  // the parser would stop at a NUL and take the text before it for the whole file
  if (const size_t nul = text.find('\0'); nul != std::string::npos)
    throw CaseError(source + ": a NUL byte at " + line_column(text, nul) + "; a case file is text: remove it");
  CheckedJsonBuilder<Json> b;
  try {
    if (Json::sax_parse(text, &b, Json::input_format_t::json, /*strict=*/true, /*ignore_comments=*/true)) return std::move(b.root);
  } catch (const typename Json::exception& e) {  // not expected from sax_parse with this builder; never exit 1 for it
    throw CaseError(source + ": not valid JSON (" + clip(e.what(), 200) + ")");
  }
  const std::string at = b.where.empty() ? "" : clip(b.where, kKeyChars) + ": ";
  using Problem = typename CheckedJsonBuilder<Json>::Problem;
  switch (b.problem) {
    case Problem::overflow:
      throw CaseError(source + ": " + at + "number " + clip(b.token) + " at " + line_column(text, b.position) +
                      " is out of the range of a double (about 1.8e308); write a finite number");
    case Problem::depth:
      throw CaseError(source + ": nested deeper than " + std::to_string(kMaxJsonDepth) + " levels at " +
                      clip(b.where, kKeyChars) + "; a case file needs three");
    case Problem::duplicate:
      throw CaseError(source + ": " + clip(b.where, kKeyChars) +
                      " appears twice in one object; keep one (JSON readers silently take the last)");
    default:
      throw CaseError(source + ": not valid JSON (" + b.detail + ")");
  }
}

}  // namespace

void fail_key(const std::string& key, const std::string& what) { throw CaseError(clip(key, kKeyChars) + ": " + what); }

// nlohmann's own check, so that what passes here never makes a later dump() throw
bool valid_utf8(const std::string& s) {
  try {
    (void)json(s).dump();
    return true;
  } catch (const json::type_error&) {
    return false;
  }
}

CaseError::CaseError(const std::string& what) : std::runtime_error(clip(escape_controls(what), kMaxMessageChars)) {}

std::string clip(const std::string& text, size_t n) {
  if (text.size() <= n) return text;
  size_t cut = n >= 3 ? n - 3 : 0;
  while (cut > 0 && (static_cast<unsigned char>(text[cut]) & 0xc0) == 0x80) --cut;  // not inside a UTF-8 sequence
  return text.substr(0, cut) + "...";
}

std::string quote_value(const json& v) {
  if (v.is_object()) return "an object of " + std::to_string(v.size()) + " keys";
  if (v.is_array()) return "an array of " + std::to_string(v.size()) + " values";
  // a string is cut before dump(), so that a 50 MB one is never copied whole
  if (v.is_string()) return json(clip(v.get_ref<const std::string&>())).dump(-1, ' ', false, json::error_handler_t::replace);
  return clip(v.dump(-1, ' ', false, json::error_handler_t::replace));
}

json parse_json_text(const std::string& text, const std::string& source) { return checked_parse<json>(text, source); }

nlohmann::ordered_json parse_ordered_json_text(const std::string& text, const std::string& source) {
  return checked_parse<nlohmann::ordered_json>(text, source);
}

json read_json_file(const std::string& path) {
  namespace fs = std::filesystem;
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw CaseError(path + ": is a folder, not a case file; give the .json file");
  // a FIFO would block the open below for good, a device never end
  if (const fs::file_status st = fs::status(path, ec); fs::exists(st) && !fs::is_regular_file(st))
    throw CaseError(path + ": is not a regular file (a FIFO, a device or a socket); give the .json file");
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CaseError(path + ": cannot open the case file; check the path");
  // a case file is a few KB: refuse a huge one before reading it into memory
  in.seekg(0, std::ios::end);
  const std::streamoff size = in.tellg();
  in.seekg(0, std::ios::beg);
  if (size < 0 || static_cast<uint64_t>(size) > kMaxCaseFileBytes)
    throw CaseError(path + ": " + (size < 0 ? std::string("cannot tell its size") : std::to_string(size) + " bytes") +
                    ", over the " + std::to_string(kMaxCaseFileBytes >> 20) + " MiB a case file may have; give a case file");
  std::string text(static_cast<size_t>(size), '\0');
  in.read(text.data(), size);
  if (in.gcount() != size) throw CaseError(path + ": cannot read the case file; check the path");
  return parse_json_text(text, path);
}

void apply_override(json& j, const std::string& assignment) {
  const auto eq = assignment.find('=');
  if (eq == std::string::npos || eq == 0)
    throw CaseError("--set " + clip(assignment) + ": expected key.path=value, e.g. --set specimen.width=0.1");
  const std::string path = assignment.substr(0, eq);
  const std::string text = assignment.substr(eq + 1);
  std::vector<std::string> keys;
  for (size_t start = 0;;) {
    const size_t dot = path.find('.', start);
    keys.push_back(path.substr(start, dot == std::string::npos ? std::string::npos : dot - start));
    if (dot == std::string::npos) break;
    start = dot + 1;
  }
  for (const std::string& k : keys)
    if (k.empty())
      throw CaseError("--set " + clip(assignment) + ": empty key in the path (a leading, trailing or doubled dot); "
                      "write it as e.g. specimen.width=0.1");
  if (keys.size() > 8)
    throw CaseError("--set " + clip(assignment) + ": the path has " + std::to_string(keys.size()) +
                    " keys; a case is three levels deep, e.g. defects.voids.count=3");
  // the value: JSON if it reads as JSON (comments not taken), else the text as a string
  CheckedJsonBuilder<json> b;
  bool parsed = false;
  try {
    parsed = json::sax_parse(text, &b, json::input_format_t::json, /*strict=*/true, /*ignore_comments=*/false);
  } catch (const json::exception&) {
  }
  const std::string key = clip(path, kKeyChars);
  using Problem = CheckedJsonBuilder<json>::Problem;
  if (b.problem == Problem::overflow)
    throw CaseError(key + ": --set value " + clip(text) + " is out of the range of a double (about 1.8e308); write a finite number");
  // too deep or with a duplicate key, it is an object or array: refused below like any
  const bool structured = parsed ? b.root.is_structured() : b.problem == Problem::depth || b.problem == Problem::duplicate;
  if (structured)
    throw CaseError(key + ": --set sets one value (a number, true/false or a string), got " +
                    (parsed ? quote_value(b.root) : clip(text)) +
                    "; set the keys inside one at a time, e.g. --set specimen.width=0.1");
  json value = parsed ? std::move(b.root) : json(text);  // a bare word is a string
  json* node = &j;
  std::string done;
  for (size_t k = 0; k < keys.size(); ++k) {
    done += (done.empty() ? "" : ".") + keys[k];
    if (node->is_null()) *node = json::object();  // a section the file left out
    if (!node->is_object()) throw CaseError(clip(done, kKeyChars) + ": --set goes through a value that is not an object");
    if (k + 1 == keys.size()) (*node)[keys[k]] = std::move(value);
    else node = &(*node)[keys[k]];
  }
}

}  // namespace bp2d
