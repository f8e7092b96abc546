#include "io/json_reader.hpp"

#include <fmt/format.h>

#include <cmath>

#include "base/error.hpp"

namespace psos {

using nlohmann::json;

namespace {

std::string short_dump(const json& v) {
  std::string s = v.dump();
  return s.size() > 60 ? s.substr(0, 57) + "..." : s;
}

}  // namespace

std::string escape_pointer_token(const std::string& key) {
  std::string out;
  for (char c : key) {
    if (c == '~')
      out += "~0";
    else if (c == '/')
      out += "~1";
    else
      out += c;
  }
  return out;
}

json::json_pointer parse_pointer(const std::string& text, const std::string& where) {
  if (text.empty() || text[0] != '/')
    throw InputError(fmt::format("{}: '{}' is not a JSON pointer (expected /key/key...)", where,
                                 text));
  try {
    return json::json_pointer(text);
  } catch (const json::exception&) {
    throw InputError(fmt::format("{}: '{}' is not a valid JSON pointer", where, text));
  }
}

std::string Range::describe() const {
  constexpr double inf = std::numeric_limits<double>::infinity();
  if (lo == -inf && hi == inf) return "a number";
  if (lo == 0 && lo_open && hi == inf) return "a positive number";
  if (lo == 0 && hi == inf) return "a non-negative number";
  return fmt::format("a number in {}{}, {}]", lo_open ? "(" : "[", lo, hi);
}

bool Range::contains(double v) const {
  return std::isfinite(v) && (lo_open ? v > lo : v >= lo) && v <= hi;
}

ObjectReader::ObjectReader(const json& value, std::string pointer, std::string file,
                           json* resolved)
    : value_(value), pointer_(std::move(pointer)), file_(std::move(file)), resolved_(resolved) {
  if (!value_.is_object())
    fail_at(pointer_, fmt::format("expected an object, got {}", short_dump(value_)));
}

std::string ObjectReader::at(const std::string& key) const {
  return pointer_ + "/" + escape_pointer_token(key);
}

void ObjectReader::fail(const std::string& key, const std::string& what) const {
  fail_at(at(key), what);
}

void ObjectReader::fail_expected(const std::string& key, const std::string& expected,
                                 const json* got) const {
  fail(key, fmt::format("expected {}{}", expected, got ? ", got " + short_dump(*got) : ""));
}

void ObjectReader::fail_at(const std::string& pointer, const std::string& what) const {
  throw InputError(file_, pointer.empty() ? "/" : pointer, what);
}

std::vector<std::string> ObjectReader::keys() const {
  std::vector<std::string> k;
  for (auto it = value_.begin(); it != value_.end(); ++it) k.push_back(it.key());
  return k;
}

const json* ObjectReader::get(const std::string& key) {
  known_.insert(key);
  const auto it = value_.find(key);
  return it == value_.end() ? nullptr : &*it;
}

const json& ObjectReader::require(const std::string& key) {
  const json* v = get(key);
  if (!v) fail(key, "required key is missing");
  return *v;
}

void ObjectReader::set_default(const std::string& key, const json& value) {
  if (resolved_ && !value_.contains(key)) (*resolved_)[key] = value;
}

json& ObjectReader::resolved(const std::string& key) {
  PSOS_CHECK(resolved_ != nullptr, "{}: no resolved document", at(key));
  known_.insert(key);
  return (*resolved_)[key];
}

json* ObjectReader::resolved_child(const std::string& key) const {
  return resolved_ && resolved_->contains(key) ? &(*resolved_)[key] : nullptr;
}

bool ObjectReader::is_keyword(const std::string& key, const std::string& word) {
  const json* v = get(key);
  if (v) return v->is_string() && v->get<std::string>() == word;
  set_default(key, word);
  known_.insert(key);
  return true;
}

double ObjectReader::number(const std::string& key, std::optional<double> fallback) {
  const json* v = get(key);
  if (!v) {
    if (!fallback) fail(key, "required key is missing (expected a number)");
    set_default(key, *fallback);
    return *fallback;
  }
  if (!v->is_number() || !std::isfinite(v->get<double>())) fail_expected(key, "a number", v);
  return v->get<double>();
}

double ObjectReader::number(const std::string& key, const Range& range) {
  const json* v = get(key);
  if (!v) fail(key, fmt::format("required key is missing (expected {})", range.describe()));
  if (!v->is_number() || !range.contains(v->get<double>()))
    fail_expected(key, range.describe(), v);
  return v->get<double>();
}

double ObjectReader::number_or(const std::string& key, double fallback, const Range& range) {
  if (!has(key)) {
    set_default(key, fallback);
    known_.insert(key);
    return fallback;
  }
  return number(key, range);
}

std::optional<double> ObjectReader::optional_number(const std::string& key) {
  if (!has(key)) {
    known_.insert(key);
    return std::nullopt;
  }
  return number(key);
}

long long ObjectReader::integer(const std::string& key, std::optional<long long> fallback) {
  const json* v = get(key);
  if (!v) {
    if (!fallback) fail(key, "required key is missing (expected an integer)");
    set_default(key, *fallback);
    return *fallback;
  }
  if (v->is_number_integer()) return v->get<long long>();
  if (v->is_number_float()) {
    const double d = v->get<double>();
    if (std::isfinite(d) && d == std::floor(d) && std::fabs(d) < 9.0e15)
      return static_cast<long long>(d);
  }
  fail_expected(key, "an integer", v);
}

int ObjectReader::integer_or(const std::string& key, int fallback, int lo, int hi) {
  const long long v = integer(key, fallback);
  if (v < lo || v > hi) fail_expected(key, fmt::format("an integer in [{}, {}]", lo, hi), get(key));
  return static_cast<int>(v);
}

bool ObjectReader::boolean_or(const std::string& key, bool fallback) {
  const json* v = get(key);
  if (!v) {
    set_default(key, fallback);
    return fallback;
  }
  if (!v->is_boolean()) fail_expected(key, "true or false", v);
  return v->get<bool>();
}

std::string ObjectReader::string(const std::string& key, std::optional<std::string> fallback) {
  const json* v = get(key);
  if (!v) {
    if (!fallback) fail(key, "required key is missing (expected a string)");
    set_default(key, *fallback);
    return *fallback;
  }
  if (!v->is_string()) fail_expected(key, "a string", v);
  return v->get<std::string>();
}

int ObjectReader::choice(const std::string& key, const std::vector<std::string>& names) {
  const json* v = get(key);
  if (v && v->is_string())
    for (std::size_t i = 0; i < names.size(); ++i)
      if (v->get<std::string>() == names[i]) return static_cast<int>(i);
  std::string list;
  for (const auto& n : names) list += (list.empty() ? "" : ", ") + ("\"" + n + "\"");
  if (!v) fail(key, "required key is missing (expected one of " + list + ")");
  fail_expected(key, "one of " + list, v);
}

int ObjectReader::choice_or(const std::string& key, const std::string& fallback,
                            const std::vector<std::string>& names) {
  if (!has(key)) {
    set_default(key, fallback);
    known_.insert(key);
    for (std::size_t i = 0; i < names.size(); ++i)
      if (names[i] == fallback) return static_cast<int>(i);
    PSOS_CHECK(false, "default '{}' of {} is not a choice", fallback, at(key));
  }
  return choice(key, names);
}

Eigen::Vector2d ObjectReader::vec2(const std::string& key) {
  const json& v = require(key);
  if (!v.is_array() || v.size() != 2 || !v[0].is_number() || !v[1].is_number() ||
      !std::isfinite(v[0].get<double>()) || !std::isfinite(v[1].get<double>()))
    fail_expected(key, "an array of two numbers [x, z] (or [u, w] in a segment frame)", &v);
  return {v[0].get<double>(), v[1].get<double>()};
}

std::vector<double> ObjectReader::numbers(const std::string& key, const Range& range,
                                          std::size_t min_size, bool increasing) {
  const json& v = require(key);
  if (!v.is_array() || v.size() < min_size)
    fail_expected(key, fmt::format("an array of at least {} numbers", min_size), &v);
  std::vector<double> out;
  for (std::size_t i = 0; i < v.size(); ++i) {
    const std::string item = at(key) + "/" + std::to_string(i);
    if (!v[i].is_number() || !range.contains(v[i].get<double>()))
      fail_at(item, fmt::format("expected {}, got {}", range.describe(), short_dump(v[i])));
    out.push_back(v[i].get<double>());
    if (increasing && i > 0 && !(out[i] > out[i - 1]))
      fail_at(item, fmt::format("expected a value greater than the previous one ({}): the "
                                    "table must be strictly increasing, got {}",
                                    out[i - 1], short_dump(v[i])));
  }
  return out;
}

const json& ObjectReader::array(const std::string& key, std::size_t min_size,
                                std::size_t max_size) {
  const json& v = require(key);
  if (!v.is_array() || v.size() < min_size || v.size() > max_size)
    fail_expected(key, fmt::format("an array of {} to {} entries", min_size, max_size), &v);
  return v;
}

ObjectReader ObjectReader::object(const std::string& key) {
  const json& v = require(key);
  return ObjectReader(v, at(key), file_, resolved_child(key));
}

ObjectReader ObjectReader::object_or_empty(const std::string& key) {
  if (!has(key)) {
    set_default(key, json::object());
    known_.insert(key);
    static const json empty = json::object();
    return ObjectReader(resolved_child(key) ? *resolved_child(key) : empty, at(key), file_,
                        resolved_child(key));
  }
  return object(key);
}

ObjectReader ObjectReader::element(const std::string& key, std::size_t index) {
  const json& v = require(key).at(index);
  json* r = resolved_child(key);
  return ObjectReader(v, at(key) + "/" + std::to_string(index), file_,
                      r && r->is_array() && index < r->size() ? &(*r)[index] : nullptr);
}

void ObjectReader::finish() const {
  for (const auto& item : value_.items()) {
    const std::string& key = item.key();
    if (known_.count(key)) continue;
    std::string expected;
    for (const auto& k : known_) expected += (expected.empty() ? "" : ", ") + k;
    fail(key, fmt::format("unknown key (expected one of: {})", expected));
  }
}

}  // namespace psos
