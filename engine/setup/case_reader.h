// SPDX-License-Identifier: MIT
// The one reader of JSON input files (case files, engine/setup/case.cpp; sweep files,
// app/sweep.cpp): it walks one object, reads the keys asked for with their type and range, and
// refuses on leaving any key it was not asked about. Every refusal is a CaseError of one line,
// "path.key: what is wrong and the fix, got <value>".
#pragma once

#include <cmath>
#include <cstdint>
#include <exception>
#include <set>
#include <sstream>
#include <string>

#include <nlohmann/json.hpp>

#include "engine/setup/case.h"
#include "engine/setup/case_keys.h"

namespace bp2d {

// a key path as written by the user: it can be any length and hold anything
inline constexpr size_t kKeyChars = 100;

[[noreturn]] void fail_key(const std::string& key, const std::string& what);
// the text passes nlohmann's UTF-8 check, so that no later dump() throws on it
bool valid_utf8(const std::string& s);
// JSON text as parse_json_text reads it (same checks, same messages), into an ordered_json:
// a sweep's keys keep the file's order
nlohmann::ordered_json parse_ordered_json_text(const std::string& text, const std::string& source);

// Reads one object of a Json (nlohmann::json or ordered_json). With `table`, the object is part
// of a case file: every key asked about must have a row in the case table (case_keys.h), and
// read() takes the key's type, range and unit from its row.
template <class Json>
class BasicReader {
 public:
  BasicReader(const Json& obj, std::string path, bool table = false) : obj_(obj), path_(std::move(path)), table_(table) {
    if (!obj_.is_object()) fail_key(path_.empty() ? (table_ ? "case" : "file") : path_, "must be a JSON object");
  }
  ~BasicReader() noexcept(false) {
    if (!std::uncaught_exceptions()) finish();
  }
  // refuses a key not asked about (the destructor does it at the latest)
  void finish() {
    if (finished_) return;
    finished_ = true;
    for (auto it = obj_.begin(); it != obj_.end(); ++it) {
      if (!known_.count(it.key())) {
        std::string list;
        for (const auto& k : known_) list += (list.empty() ? "" : ", ") + k;
        fail_key(key(it.key()), "unknown key; known keys here are: " + list);
      }
    }
  }
  // the keys an object may hold, asked about at once, and any other refused
  void only(std::initializer_list<const char*> keys) {
    for (const char* k : keys) (void)has(k);
    finish();
  }
  BasicReader(const BasicReader&) = delete;
  BasicReader& operator=(const BasicReader&) = delete;

  const std::string& path() const { return path_; }
  std::string key(const std::string& k) const { return path_.empty() ? k : path_ + "." + k; }
  // registers k as a key of this object (asked about: not unknown) and says whether it is given
  bool has(const std::string& k) {
    if (table_) row(k);
    known_.insert(k);
    return obj_.contains(k);
  }
  const Json& at(const std::string& k) const { return obj_.at(k); }
  // the value at k, an empty object when not given
  const Json& sub(const std::string& k) {
    static const Json empty = Json::object();
    return has(k) ? obj_.at(k) : empty;
  }

  // ---- typed reads: nothing happens when k is not given ----
  // `what`: the refusal's own words for a value that is not a number ("" the usual)
  void number(const std::string& k, double& out, double lo, double hi, bool lo_open, const std::string& unit,
              const std::string& what = "") {
    if (!has(k)) return;
    const Json& v = obj_.at(k);
    if (!v.is_number()) fail_key(key(k), (what.empty() ? "must be a number" + unit_hint(unit) : what) + ", got " + quote(v));
    const double x = v.template get<double>();
    if (!std::isfinite(x) || x < lo || (lo_open && x == lo) || x > hi) {
      std::ostringstream s;
      s << "must be " << (lo_open ? "> " : ">= ") << lo;
      if (std::isfinite(hi)) s << " and <= " << hi;
      s << unit_hint(unit) << ", got " << quote(v);
      fail_key(key(k), s.str());
    }
    out = x;
  }
  // `what`: the refusal's own words for a value out of range or not an integer ("" the usual)
  template <class Int>
  void integer(const std::string& k, Int& out, int64_t lo, int64_t hi, const std::string& what = "") {
    if (!has(k)) return;
    const Json& v = obj_.at(k);
    const std::string range = what.empty() ? "must be between " + std::to_string(lo) + " and " + std::to_string(hi) : what;
    const std::string not_int = what.empty() ? "must be an integer" : what;
    int64_t x = 0;
    if (v.is_number_unsigned()) {
      // above INT64_MAX a cast would wrap to a negative number
      if (v.template get<uint64_t>() > static_cast<uint64_t>(INT64_MAX)) fail_key(key(k), range + ", got " + quote(v));
      x = static_cast<int64_t>(v.template get<uint64_t>());
    } else if (v.is_number_integer()) {
      x = v.template get<int64_t>();
    } else if (v.is_number_float()) {
      // 2e6 is a fine way to write an integer; past +-2^63 the cast would be undefined
      const double f = v.template get<double>();
      if (!(std::floor(f) == f)) fail_key(key(k), not_int + ", got " + quote(v));
      if (!(f >= -0x1p63 && f < 0x1p63)) fail_key(key(k), range + ", got " + quote(v));
      x = static_cast<int64_t>(f);
    } else {
      fail_key(key(k), not_int + ", got " + quote(v));
    }
    if (x < lo || x > hi) fail_key(key(k), range + ", got " + quote(v));
    out = static_cast<Int>(x);
  }
  void boolean(const std::string& k, bool& out) {
    if (!has(k)) return;
    const Json& v = obj_.at(k);
    if (!v.is_boolean()) fail_key(key(k), "must be true or false, got " + quote(v));
    out = v.template get<bool>();
  }
  // `what`: the refusal's own words for a value that is not a string ("" the usual)
  void text(const std::string& k, std::string& out, const std::string& what = "") {
    if (!has(k)) return;
    const Json& v = obj_.at(k);
    if (!v.is_string()) fail_key(key(k), (what.empty() ? "must be a string" : what) + ", got " + quote(v));
    // it reaches file names and case.json, whose dump() throws on broken UTF-8
    if (!valid_utf8(v.template get_ref<const std::string&>())) fail_key(key(k), "is not valid UTF-8 text, got " + quote(v));
    out = v.template get<std::string>();
  }
  template <class Enum>
  void choice(const std::string& k, Enum& out, EnumTable names) {
    if (!has(k)) return;
    const Json& v = obj_.at(k);
    std::string list;
    for (const EnumName& n : names) list += (list.empty() ? "" : ", ") + std::string("\"") + n.name + "\"";
    if (v.is_string())
      for (const EnumName& n : names)
        if (v.template get_ref<const std::string&>() == n.name) {
          out = static_cast<Enum>(n.value);
          return;
        }
    fail_key(key(k), "must be one of " + list + ", got " + quote(v));
  }

  // ---- a case file's keys: type, range and unit from the key's row ----
  const CaseKey& row_of(const std::string& k) { return row(k); }
  void read(const std::string& k, double& out) {
    const CaseKey& r = row(k, KeyType::number);
    number(k, out, r.lo, r.hi, r.lo_open, r.unit);
  }
  template <class Int>
    requires std::is_integral_v<Int> && (!std::is_same_v<Int, bool>)
  void read(const std::string& k, Int& out) {
    const CaseKey& r = row(k, KeyType::integer);
    integer(k, out, r.ilo, r.ihi);
  }
  void read(const std::string& k, bool& out) {
    row(k, KeyType::boolean);
    boolean(k, out);
  }
  void read(const std::string& k, std::string& out) {
    row(k, KeyType::text);
    text(k, out);
  }
  template <class Enum>
    requires std::is_enum_v<Enum>
  void read(const std::string& k, Enum& out) {
    choice(k, out, row(k, KeyType::choice).choices);
  }

 private:
  static std::string unit_hint(const std::string& unit) { return unit.empty() ? "" : " [" + unit + "]"; }
public:
  static std::string quote(const Json& v) {
    if constexpr (std::is_same_v<Json, nlohmann::json>) return quote_value(v);
    else return quote_value(nlohmann::json(v));
  }
  // the key's row; a key without one (or of another type) is the program's error, not the user's
  const CaseKey& row(const std::string& k, KeyType want) {
    const CaseKey& r = row(k);
    if (r.type != want)
      throw std::logic_error("case key " + key(k) + " is read as " + to_string(want) + " but its row says " + to_string(r.type));
    return r;
  }
  const CaseKey& row(const std::string& k) {
    const std::string pattern = key_pattern(key(k));
    const CaseKey* r = find_case_key(pattern);
    if (!r) throw std::logic_error("case key " + pattern + " has no row in the case table (engine/setup/case_keys.cpp)");
    note_accepted_key(pattern);
    return *r;
  }

  const Json& obj_;
  std::string path_;
  bool table_;
  bool finished_ = false;
  std::set<std::string> known_;
};

// a case file's objects
class Reader : public BasicReader<nlohmann::json> {
 public:
  Reader(const nlohmann::json& obj, std::string path) : BasicReader(obj, std::move(path), /*table=*/true) {}
};

// A list of objects at k, each read by each(reader, path); at most `most` items.
template <class Json, class F>
void read_list(BasicReader<Json>& parent, const std::string& k, size_t most, F each) {
  if (!parent.has(k)) return;
  const Json& list = parent.at(k);
  if (!list.is_array()) fail_key(parent.key(k), "must be a list of objects, got " + BasicReader<Json>::quote(list));
  if (list.size() > most)
    fail_key(parent.key(k), "has " + std::to_string(list.size()) + " entries, at most " + std::to_string(most) + " are taken");
  for (size_t n = 0; n < list.size(); ++n) {
    const std::string path = parent.key(k) + "[" + std::to_string(n) + "]";
    if constexpr (std::is_same_v<Json, nlohmann::json>) {
      Reader r(list[n], path);
      each(r, path);
    } else {
      BasicReader<Json> r(list[n], path);
      each(r, path);
    }
  }
}

}  // namespace bp2d
