// The one strict JSON reader of PSOS, for configs and study specs: every key known, every value of
// its type and range, every message naming file, JSON pointer and what was expected. Defaults come
// from the caller's struct; with a resolved document each default used is written there.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>

#include <limits>
#include <optional>
#include <set>
#include <string>
#include <vector>

namespace psos {

/// Escapes one key for use in a JSON pointer (RFC 6901: "~" -> "~0", "/" -> "~1").
std::string escape_pointer_token(const std::string& key);

/// Parses a JSON pointer, throwing InputError "<where>: ..." for a malformed one.
nlohmann::json::json_pointer parse_pointer(const std::string& text, const std::string& where);

/// An interval a number must lie in (finite numbers only).
struct Range {
  double lo = -std::numeric_limits<double>::infinity();
  double hi = std::numeric_limits<double>::infinity();
  bool lo_open = false;
  std::string describe() const;
  bool contains(double v) const;
};
inline const Range kAnyNumber{};
inline const Range kPositive{0, std::numeric_limits<double>::infinity(), true};
inline const Range kNonNegative{0, std::numeric_limits<double>::infinity(), false};

/// Reads one JSON object. Each accessor marks its key as known; finish() rejects every other key.
class ObjectReader {
 public:
  /// `value` must be an object (InputError otherwise); `pointer` is its location ("" for the
  /// root). `resolved`, if given, is the same object in the document that receives defaults.
  ObjectReader(const nlohmann::json& value, std::string pointer, std::string file,
               nlohmann::json* resolved = nullptr);

  /// Pointer of a key of this object.
  std::string at(const std::string& key) const;
  /// Throws InputError "<file>: <pointer of key>: <what>".
  [[noreturn]] void fail(const std::string& key, const std::string& what) const;
  /// Throws "<file>: <pointer of key>: expected <expected>[, got <value>]".
  [[noreturn]] void fail_expected(const std::string& key, const std::string& expected,
                                  const nlohmann::json* got = nullptr) const;
  /// Throws InputError "<file>: <pointer>: <what>" for any pointer.
  [[noreturn]] void fail_at(const std::string& pointer, const std::string& what) const;

  bool has(const std::string& key) const { return value_.contains(key); }
  std::vector<std::string> keys() const;
  /// Marks a key as known without reading it.
  void mark(const std::string& key) { known_.insert(key); }
  /// The value of an optional key (marked known), nullptr if absent.
  const nlohmann::json* get(const std::string& key);
  /// The value of a required key.
  const nlohmann::json& require(const std::string& key);
  /// Writes `value` for an absent key into the resolved document (if any).
  void set_default(const std::string& key, const nlohmann::json& value);
  /// The resolved document's value of a key (this reader must have one).
  nlohmann::json& resolved(const std::string& key);

  /// A finite number: required, or with a default.
  double number(const std::string& key, std::optional<double> fallback = std::nullopt);
  /// A number in a range: required, or with a default (written into the resolved document).
  double number(const std::string& key, const Range& range);
  double number_or(const std::string& key, double fallback, const Range& range = kAnyNumber);
  std::optional<double> optional_number(const std::string& key);
  /// An integer (a float with an integral value is accepted), required or with a default.
  long long integer(const std::string& key, std::optional<long long> fallback = std::nullopt);
  int integer_or(const std::string& key, int fallback, int lo, int hi);
  bool boolean_or(const std::string& key, bool fallback);
  std::string string(const std::string& key, std::optional<std::string> fallback = std::nullopt);
  /// Whether the key holds the string `word`, which is also its default (written when absent);
  /// for any other value the caller reads it itself ("by_occupant" or a number, and the like).
  bool is_keyword(const std::string& key, const std::string& word);
  /// One of `names`: its index.
  int choice(const std::string& key, const std::vector<std::string>& names);
  int choice_or(const std::string& key, const std::string& fallback,
                const std::vector<std::string>& names);
  /// [x, z] (or [u, w] in a segment frame).
  Eigen::Vector2d vec2(const std::string& key);
  /// An array of numbers in `range`, at least `min_size`, optionally strictly increasing.
  std::vector<double> numbers(const std::string& key, const Range& range, std::size_t min_size,
                              bool increasing);
  /// An array of min_size to max_size entries.
  const nlohmann::json& array(const std::string& key, std::size_t min_size, std::size_t max_size);

  /// Readers of a child object: required, or an empty object by default; an array's entry.
  ObjectReader object(const std::string& key);
  ObjectReader object_or_empty(const std::string& key);
  ObjectReader element(const std::string& key, std::size_t index);

  /// Rejects keys that no accessor asked for, naming the first of them and the known ones.
  void finish() const;

  const std::string& pointer() const { return pointer_; }
  const std::string& file() const { return file_; }

 private:
  nlohmann::json* resolved_child(const std::string& key) const;

  const nlohmann::json& value_;
  std::string pointer_;
  std::string file_;
  nlohmann::json* resolved_;
  std::set<std::string> known_;
};

}  // namespace psos
