#include "io/signal_io.hpp"

#include <fmt/format.h>

#include <algorithm>
#include <array>
#include <cctype>
#include <charconv>
#include <cmath>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>

#include "base/error.hpp"
#include "criteria/hic.hpp"
#include "io/json_io.hpp"

namespace psos::criteria {

namespace {

namespace fs = std::filesystem;

// ---------------------------------------------------------------------------------------------
// Text helpers shared by the readers.

std::string_view trim(std::string_view s) {
  const auto is_space = [](char c) { return std::isspace(static_cast<unsigned char>(c)) != 0; };
  while (!s.empty() && is_space(s.front())) s.remove_prefix(1);
  while (!s.empty() && is_space(s.back())) s.remove_suffix(1);
  return s;
}

std::string lower(std::string_view s) {
  std::string out(s);
  std::transform(out.begin(), out.end(), out.begin(),
                 [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return out;
}

// All lines of a text file without their line terminators (LF or CRLF).
std::vector<std::string> read_lines(const fs::path& file) {
  std::ifstream in(file, std::ios::binary);
  if (!in) throw InputError(fmt::format("{}: cannot open file for reading", file.string()));
  std::vector<std::string> lines;
  std::string line;
  while (std::getline(in, line)) {
    if (!line.empty() && line.back() == '\r') line.pop_back();
    lines.push_back(std::move(line));
  }
  if (in.bad()) throw InputError(fmt::format("{}: read error", file.string()));
  return lines;
}

enum class NumberStatus { kOk, kMalformed, kNan, kInfinite };

// Parses a whole field as a double (leading '+' allowed); NaN and infinity are reported apart so
// that the message can say what is wrong.
NumberStatus parse_number(std::string_view field, double& out) {
  field = trim(field);
  if (!field.empty() && field.front() == '+') field.remove_prefix(1);
  if (field.empty()) return NumberStatus::kMalformed;
  const char* first = field.data();
  const char* last = field.data() + field.size();
  const auto [ptr, ec] = std::from_chars(first, last, out);
  if (ec != std::errc() || ptr != last) return NumberStatus::kMalformed;
  if (std::isnan(out)) return NumberStatus::kNan;
  if (std::isinf(out)) return NumberStatus::kInfinite;
  return NumberStatus::kOk;
}

bool is_number(std::string_view field) {
  double ignored = 0.0;
  return parse_number(field, ignored) != NumberStatus::kMalformed;
}

// Parses a field that must be a finite number; throws InputError naming file, line and column.
double require_number(std::string_view field, const fs::path& file, std::size_t line,
                      std::string_view what) {
  double value = 0.0;
  switch (parse_number(field, value)) {
    case NumberStatus::kOk:
      return value;
    case NumberStatus::kNan:
      throw InputError(fmt::format("{}:{}: {}: NaN is not allowed", file.string(), line, what));
    case NumberStatus::kInfinite:
      throw InputError(
          fmt::format("{}:{}: {}: infinite value is not allowed", file.string(), line, what));
    case NumberStatus::kMalformed:
      break;
  }
  throw InputError(
      fmt::format("{}:{}: {}: '{}' is not a number", file.string(), line, what, trim(field)));
}

// Appends one sample, checking that time increases strictly.
void append_sample(Signal& signal, double t, double v, std::size_t line, const fs::path& file,
                   std::string_view time_label) {
  if (!signal.t_s.empty() && !(t > signal.t_s.back()))
    throw InputError(fmt::format("{}:{}: {}: time {} does not increase (previous {} at line {})",
                                 file.string(), line, time_label, format_double(t),
                                 format_double(signal.t_s.back()), signal.source_lines.back()));
  signal.t_s.push_back(t);
  signal.values.push_back(v);
  signal.source_lines.push_back(line);
}

bool is_skipped_line(std::string_view line) {
  const auto t = trim(line);
  return t.empty() || t.front() == '#';
}

std::vector<std::string_view> split(std::string_view line, char delimiter) {
  std::vector<std::string_view> fields;
  std::size_t start = 0;
  while (true) {
    const auto pos = line.find(delimiter, start);
    fields.push_back(line.substr(start, pos == std::string_view::npos ? pos : pos - start));
    if (pos == std::string_view::npos) break;
    start = pos + 1;
  }
  return fields;
}

std::vector<std::string_view> split_whitespace(std::string_view line) {
  std::vector<std::string_view> fields;
  std::size_t k = 0;
  while (k < line.size()) {
    while (k < line.size() && std::isspace(static_cast<unsigned char>(line[k]))) ++k;
    const std::size_t start = k;
    while (k < line.size() && !std::isspace(static_cast<unsigned char>(line[k]))) ++k;
    if (k > start) fields.push_back(line.substr(start, k - start));
  }
  return fields;
}

// A CSV field without surrounding blanks and double quotes.
std::string_view unquote(std::string_view field) {
  field = trim(field);
  if (field.size() >= 2 && field.front() == '"' && field.back() == '"')
    field = trim(field.substr(1, field.size() - 2));
  return field;
}

// A unit-row field without surrounding brackets: "[s]" -> "s", "(g)" -> "g".
std::string_view strip_brackets(std::string_view field) {
  field = unquote(field);
  if (field.size() >= 2 && ((field.front() == '[' && field.back() == ']') ||
                            (field.front() == '(' && field.back() == ')')))
    field = trim(field.substr(1, field.size() - 2));
  return field;
}

}  // namespace

// -----------------------------------------------------------------------------------------------
// Units.

std::string canonical_unit(std::string_view unit) {
  const std::string u = lower(trim(unit));
  static const std::map<std::string, std::string, std::less<>> kUnits{
      {"s", "s"},          {"sec", "s"},      {"ms", "ms"},      {"g", "g"},
      {"g's", "g"},        {"m/s2", "m/s2"},  {"m/s^2", "m/s2"}, {"m/s**2", "m/s2"},
      {"m/(s*s)", "m/s2"}, {"m/s/s", "m/s2"}, {"mps2", "m/s2"},  {"ms-2", "m/s2"},
      {"m", "m"},          {"mm", "mm"},      {"n", "N"},        {"newtons", "N"},
      {"kn", "kN"},        {"nm", "Nm"},      {"n*m", "Nm"},     {"rad", "rad"},
      {"m/s", "m/s"},      {"mps", "m/s"},
  };
  if (const auto it = kUnits.find(u); it != kUnits.end()) return it->second;
  return std::string(trim(unit));
}

std::string unit_from_column_name(std::string_view column) {
  const auto pos = column.rfind('_');
  if (pos == std::string_view::npos || pos + 1 >= column.size()) return "";
  const std::string_view suffix = column.substr(pos + 1);
  const std::string unit = canonical_unit(suffix);
  // Only units the table knows; an arbitrary suffix ("res", "x") is not a unit.
  static constexpr std::array<std::string_view, 11> kKnown{"s", "ms", "g",  "m/s2", "m",  "mm",
                                                           "N", "kN", "Nm", "rad",  "m/s"};
  if (std::find(kKnown.begin(), kKnown.end(), unit) != kKnown.end()) return unit;
  return "";
}

// -----------------------------------------------------------------------------------------------
// CSV.

namespace {

// The header row of a CSV file: the first line that is neither blank nor a comment.
struct CsvHeader {
  std::vector<std::string> names;
  std::size_t index;  // of the header line in `lines`
  char delimiter;
};

CsvHeader parse_csv_header(const std::vector<std::string>& lines, const fs::path& file) {
  const std::string where = file.string();
  std::size_t k = 0;
  while (k < lines.size() && is_skipped_line(lines[k])) ++k;
  if (k == lines.size())
    throw InputError(fmt::format("{}: empty file; expected a header row of column names", where));
  const std::size_t header_line = k + 1;
  const std::string_view header = lines[k];
  const char delimiter = header.find(',') != std::string_view::npos   ? ','
                         : header.find(';') != std::string_view::npos ? ';'
                                                                      : '\t';
  std::vector<std::string> names;
  for (const auto field : split(header, delimiter)) names.emplace_back(unquote(field));
  for (std::size_t c = 0; c < names.size(); ++c) {
    if (names[c].empty())
      throw InputError(
          fmt::format("{}:{}: header: column {} has no name", where, header_line, c + 1));
    if (is_number(names[c]))
      throw InputError(fmt::format(
          "{}:{}: header: expected column names, found the number '{}' (the first row must name "
          "the columns)",
          where, header_line, names[c]));
    for (std::size_t d = 0; d < c; ++d)
      if (names[d] == names[c])
        throw InputError(
            fmt::format("{}:{}: header: duplicate column name '{}' (columns {} and {})", where,
                        header_line, names[c], d + 1, c + 1));
  }
  return {std::move(names), k, delimiter};
}

}  // namespace

std::vector<std::string> read_csv_column_names(const fs::path& file) {
  return parse_csv_header(read_lines(file), file).names;
}

Signal read_csv_signal(const fs::path& file, const std::string& time_column,
                       const std::string& value_column) {
  const std::vector<std::string> lines = read_lines(file);
  const std::string where = file.string();
  const CsvHeader parsed = parse_csv_header(lines, file);
  const std::vector<std::string>& names = parsed.names;
  const char delimiter = parsed.delimiter;
  const std::size_t header_line = parsed.index + 1;
  std::size_t k = parsed.index;
  auto column_index = [&](const std::string& name) {
    const auto it = std::find(names.begin(), names.end(), name);
    if (it == names.end())
      throw InputError(fmt::format("{}:{}: no column '{}'; the columns are: {}", where, header_line,
                                   name, fmt::join(names, ", ")));
    return static_cast<std::size_t>(it - names.begin());
  };
  const std::size_t time_index = column_index(time_column);
  const std::size_t value_index = column_index(value_column);
  ++k;

  // Optional unit row: the next non-skipped line if none of its fields is a number.
  std::string time_unit = unit_from_column_name(time_column);
  std::string value_unit = unit_from_column_name(value_column);
  std::size_t unit_line = header_line;  // where the time unit came from
  while (k < lines.size() && is_skipped_line(lines[k])) ++k;
  if (k < lines.size()) {
    const auto fields = split(lines[k], delimiter);
    const bool any_number = std::any_of(fields.begin(), fields.end(),
                                        [](std::string_view f) { return is_number(unquote(f)); });
    if (!any_number && fields.size() == names.size()) {
      if (const auto u = strip_brackets(fields[time_index]); !u.empty()) {
        time_unit = canonical_unit(u);
        unit_line = k + 1;
      }
      if (const auto u = strip_brackets(fields[value_index]); !u.empty())
        value_unit = canonical_unit(u);
      ++k;
    }
  }
  double time_scale = 1.0;
  if (time_unit == "ms") {
    time_scale = 1e-3;
  } else if (!time_unit.empty() && time_unit != "s") {
    throw InputError(fmt::format("{}:{}: time column '{}' has unit '{}'; expected s or ms", where,
                                 unit_line, time_column, time_unit));
  }

  // Data rows.
  Signal signal;
  signal.name = value_column;
  signal.unit = value_unit;
  const std::string time_label = fmt::format("column '{}'", time_column);
  const std::string value_label = fmt::format("column '{}'", value_column);
  for (; k < lines.size(); ++k) {
    if (is_skipped_line(lines[k])) continue;
    const std::size_t line = k + 1;
    const auto fields = split(lines[k], delimiter);
    if (fields.size() != names.size())
      throw InputError(fmt::format("{}:{}: expected {} fields as in the header, found {}", where,
                                   line, names.size(), fields.size()));
    const double t = require_number(unquote(fields[time_index]), file, line, time_label);
    const double v = require_number(unquote(fields[value_index]), file, line, value_label);
    append_sample(signal, t * time_scale, v, line, file, time_label);
  }
  if (signal.t_s.empty())
    throw InputError(
        fmt::format("{}: no data rows after the header (line {})", where, header_line));
  return signal;
}

// -----------------------------------------------------------------------------------------------
// NHTSA ASCII.

Signal read_nhtsa_ascii(const fs::path& file) {
  const std::vector<std::string> lines = read_lines(file);
  Signal signal;
  signal.name = file.filename().string();
  for (std::size_t k = 0; k < lines.size(); ++k) {
    if (trim(lines[k]).empty()) continue;
    const std::size_t line = k + 1;
    const auto fields = split_whitespace(lines[k]);
    if (fields.size() != 2)
      throw InputError(
          fmt::format("{}:{}: expected 2 whitespace-separated columns (time [s], value), found {}",
                      file.string(), line, fields.size()));
    const double t = require_number(fields[0], file, line, "time");
    const double v = require_number(fields[1], file, line, "value");
    append_sample(signal, t, v, line, file, "time");
  }
  if (signal.t_s.empty())
    throw InputError(fmt::format("{}: no samples (expected lines 'time value')", file.string()));
  return signal;
}

// -----------------------------------------------------------------------------------------------
// ISO-MME channel codes.

char isomme_filter_class(int cfc) {
  switch (cfc) {
    case 0:
      return '0';
    case 1000:
      return 'A';
    case 600:
      return 'B';
    case 180:
      return 'C';
    case 60:
      return 'D';
    default:
      throw InputError(fmt::format(
          "CFC {} has no ISO-MME filter class character (expected 0, 60, 180, 600 or 1000)", cfc));
  }
}

int cfc_from_isomme_filter_class(char c) {
  switch (std::toupper(static_cast<unsigned char>(c))) {
    case 'A':
    case 'E':
      return 1000;
    case 'B':
    case 'F':
      return 600;
    case 'C':
    case 'G':
      return 180;
    case 'D':
    case 'H':
      return 60;
    default:
      return 0;
  }
}

std::string isomme_channel_code(char test_object, char position, std::string_view main_location,
                                std::string_view fine_location1, std::string_view fine_location2,
                                std::string_view fine_location3, std::string_view dimension,
                                char direction, int cfc) {
  std::string code;
  code += test_object;
  code += position;
  code += main_location;
  code += fine_location1;
  code += fine_location2;
  code += fine_location3;
  code += dimension;
  code += direction;
  code += isomme_filter_class(cfc);
  const bool fields_ok = main_location.size() == 4 && fine_location1.size() == 2 &&
                         fine_location2.size() == 2 && fine_location3.size() == 2 &&
                         dimension.size() == 2;
  const bool chars_ok = std::all_of(code.begin(), code.end(), [](char c) {
    return (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9');
  });
  if (!fields_ok || !chars_ok || code.size() != 16)
    throw InputError(fmt::format(
        "invalid ISO-MME channel code '{}': expected 16 characters A-Z/0-9 (1+1+4+2+2+2+2+1+1)",
        code));
  return code;
}

std::string isomme_dummy_code(std::string_view dummy) {
  static constexpr std::array<std::pair<std::string_view, std::string_view>, 8> kDummies{{
      {"hybrid3_50m", "H3"},
      {"hybrid3_95m", "HM"},
      {"hybrid3_05f", "HF"},
      {"hybrid3_6yo", "Y7"},
      {"hybrid3_3yo", "Y6"},
      {"sid2s", "S2"},
      {"es2", "E2"},
      {"eurosid", "E2"},
  }};
  if (dummy.empty()) return "00";  // an occupant that is no dummy (scaled or inline)
  for (const auto& [name, code] : kDummies)
    if (name == dummy) return std::string(code);
  throw InputError(fmt::format(
      "unknown dummy '{}' for ISO-MME codes; expected hybrid3_50m, hybrid3_95m, hybrid3_05f, "
      "hybrid3_6yo, hybrid3_3yo, sid2s, es2 or \"\" (none)",
      dummy));
}

namespace {

// Description of one PSOS column in ISO-MME terms.
struct PsosChannelSpec {
  char test_object;
  char position;
  std::string_view main_location;
  std::string_view fine1;
  std::string_view fine2;
  std::string_view fine3;  // "" = the dummy code
  std::string_view dimension;
  char direction;
  std::string_view name;
};

std::optional<PsosChannelSpec> find_psos_channel(std::string_view column) {
  // Occupant: vehicle 1, front right seat (position 3). Belt fine location 3 is the ISO belt
  // position: B3 upper diagonal, B4 lower diagonal, B5 lap inside, B6 lap outside.
  // clang-format off
  static constexpr std::array<std::pair<std::string_view, PsosChannelSpec>, 21> kChannels{{
      {"head_acc_res_g",
          {'1', '3', "HEAD", "00", "00", "", "AC", 'R', "Head acceleration resultant"}},
      {"head_acc_x_g", {'1', '3', "HEAD", "00", "00", "", "AC", 'X', "Head acceleration X"}},
      {"head_acc_y_g", {'1', '3', "HEAD", "00", "00", "", "AC", 'Y', "Head acceleration Y"}},
      {"head_acc_z_g", {'1', '3', "HEAD", "00", "00", "", "AC", 'Z', "Head acceleration Z"}},
      {"chest_acc_res_g",
          {'1', '3', "CHST", "00", "00", "", "AC", 'R', "Chest acceleration resultant"}},
      {"chest_acc_x_g", {'1', '3', "CHST", "00", "00", "", "AC", 'X', "Chest acceleration X"}},
      {"chest_acc_z_g", {'1', '3', "CHST", "00", "00", "", "AC", 'Z', "Chest acceleration Z"}},
      {"defl_c1_m", {'1', '3', "CHST", "00", "00", "", "DS", 'X', "Chest deflection (c1)"}},
      {"defl_c2_m", {'1', '3', "ABDO", "00", "00", "", "DS", 'X', "Abdomen deflection (c2)"}},
      {"defl_c3_m", {'1', '3', "PELV", "00", "00", "", "DS", 'X', "Pelvis deflection (c3)"}},
      {"F_b1_N",
          {'1', '3', "SEBE", "00", "00", "B3", "FO", '0', "Belt force b1, shoulder belt"}},
      {"F_b2_N",
          {'1', '3', "SEBE", "MI", "00", "B3", "FO", '0', "Belt force b2, middle of diagonal"}},
      {"F_b3_N", {'1', '3', "SEBE", "00", "00", "B4", "FO", '0', "Belt force b3, lower diagonal"}},
      {"F_b4_N", {'1', '3', "SEBE", "00", "00", "B5", "FO", '0', "Belt force b4, lap belt inside"}},
      {"F_b5_N",
          {'1', '3', "SEBE", "00", "00", "B6", "FO", '0', "Belt force b5, lap belt outside"}},
      {"neck_Fx_N", {'1', '3', "NECK", "UP", "00", "", "FO", 'X', "Upper neck force X"}},
      {"neck_Fz_N", {'1', '3', "NECK", "UP", "00", "", "FO", 'Z', "Upper neck force Z"}},
      {"neck_My_Nm", {'1', '3', "NECK", "UP", "00", "", "MO", 'Y', "Upper neck moment Y"}},
      {"femur_F_N", {'1', '3', "FEMR", "LE", "00", "", "FO", 'Z', "Femur force Z, one leg"}},
      {"vehicle_acc_x_mps2",
          {'1', '0', "VEHC", "CG", "00", "00", "AC", 'X', "Vehicle acceleration X"}},
      {"vehicle_acc_x_g",
          {'1', '0', "VEHC", "CG", "00", "00", "AC", 'X', "Vehicle acceleration X"}},
  }};
  // clang-format on
  for (const auto& [name, spec] : kChannels)
    if (name == column) return spec;
  return std::nullopt;
}

}  // namespace

std::string psos_isomme_code(std::string_view column, std::string_view dummy, int cfc) {
  const auto spec = find_psos_channel(column);
  if (!spec) throw InputError(fmt::format("no ISO-MME channel code for PSOS column '{}'", column));
  const std::string fine3 =
      spec->fine3.empty() ? isomme_dummy_code(dummy) : std::string(spec->fine3);
  return isomme_channel_code(spec->test_object, spec->position, spec->main_location, spec->fine1,
                             spec->fine2, fine3, spec->dimension, spec->direction, cfc);
}

IsoMmeChannel psos_isomme_channel(std::string_view column, std::vector<double> values, double dt_s,
                                  double t0_s, int cfc, std::string_view dummy) {
  const auto spec = find_psos_channel(column);
  if (!spec) throw InputError(fmt::format("no ISO-MME channel code for PSOS column '{}'", column));
  IsoMmeChannel channel;
  channel.code16 = psos_isomme_code(column, dummy, cfc);
  channel.name = std::string(spec->name);
  channel.dt_s = dt_s;
  channel.t0_s = t0_s;
  channel.dimension = std::string(spec->dimension);
  channel.direction = std::string(1, spec->direction);
  channel.cfc = cfc;
  const std::string unit = unit_from_column_name(column);
  // ISO-MME tools read units literally ("g" would be grams), so accelerations go out in m/s^2.
  if (unit == "g") {
    for (double& v : values) v *= kStandardGravity_mps2;
    channel.unit = "m/(s*s)";
  } else if (unit == "m/s2") {
    channel.unit = "m/(s*s)";
  } else {
    channel.unit = unit;
  }
  channel.samples = std::move(values);
  return channel;
}

// -----------------------------------------------------------------------------------------------
// ISO-MME writing.

std::string isomme_header_line(std::string_view key, std::string_view value) {
  if (key.size() > 28)
    throw InputError(fmt::format("ISO-MME header key '{}' is longer than 28 characters", key));
  std::string v(trim(value));
  std::replace(v.begin(), v.end(), '\n', ' ');
  std::replace(v.begin(), v.end(), '\r', ' ');
  if (v.empty()) v = "NOVALUE";
  return fmt::format("{:<28}:{}\n", key, v);
}

namespace {

std::string format_sample(double v) { return fmt::format("{:.9E}", v); }

// Time of sample k on a channel's implicit axis.
double sample_time_s(const IsoMmeChannel& ch, std::size_t k) {
  return ch.t0_s + static_cast<double>(k) * ch.dt_s;
}

std::string channel_file_text(const IsoMmeChannel& ch) {
  const std::string& code = ch.code16;
  std::string out;
  auto add = [&](std::string_view key, std::string_view value) {
    out += isomme_header_line(key, value);
  };
  // First global extremes and their times (docs/criteria.md §7 lists them in the header).
  std::size_t i_max = 0, i_min = 0;
  for (std::size_t k = 1; k < ch.samples.size(); ++k) {
    if (ch.samples[k] > ch.samples[i_max]) i_max = k;
    if (ch.samples[k] < ch.samples[i_min]) i_min = k;
  }
  const bool has_samples = !ch.samples.empty();
  auto time_of = [&](std::size_t k) { return format_sample(sample_time_s(ch, k)); };
  add("Channel code", code);
  add("Laboratory channel code", code);
  add("Customer channel code", code);
  add("Reference channel", "implicit");
  add("Reference channel name", "");
  add("Data source", "calculation");
  add("Test object number",
      std::isdigit(static_cast<unsigned char>(code[0])) ? code.substr(0, 1) : "");
  add("Name of the channel", ch.name);
  add("Location", code);
  add("Direction", ch.direction.empty() ? code.substr(14, 1) : ch.direction);
  add("Pre-filter type", "");
  add("Channel frequency class", ch.cfc > 0 ? std::to_string(ch.cfc) : "");
  add("Cut off frequency", "");
  add("Reference system", "");
  add("Transducer type", "");
  add("Channel amplitude class", "");
  add("Sampling interval", format_double(ch.dt_s));
  add("Unit", ch.unit);
  add("Time of first sample", format_double(ch.t0_s));
  add("Number of samples", std::to_string(ch.samples.size()));
  add("First global maximum value", has_samples ? format_sample(ch.samples[i_max]) : "");
  add("Time of maximum value", has_samples ? time_of(i_max) : "");
  add("First global minimum value", has_samples ? format_sample(ch.samples[i_min]) : "");
  add("Time of minimum value", has_samples ? time_of(i_min) : "");
  add("Dimension", ch.dimension.empty() ? code.substr(12, 2) : ch.dimension);
  add("Bit resolution", "");
  add("Start offset interval", "");
  add("End offset interval", "");
  add("Data status", "ok");
  for (const double v : ch.samples) {
    out += format_sample(v);
    out += '\n';
  }
  return out;
}

// Everything write_isomme checks before the first file is written.
void validate_isomme_test(const IsoMmeTest& test) {
  const bool name_ok = !test.test_name.empty() &&
                       std::all_of(test.test_name.begin(), test.test_name.end(), [](char c) {
                         return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '-';
                       });
  if (!name_ok)
    throw InputError(fmt::format("ISO-MME test name '{}': expected letters, digits, '_' or '-'",
                                 test.test_name));
  if (test.channels.size() > 999)
    throw InputError(fmt::format("ISO-MME: {} channels; at most 999 fit the .001 .. .999 files",
                                 test.channels.size()));
  for (std::size_t c = 0; c < test.channels.size(); ++c) {
    const IsoMmeChannel& ch = test.channels[c];
    if (ch.code16.size() != 16)
      throw InputError(
          fmt::format("ISO-MME channel {}: code '{}' is not 16 characters", c + 1, ch.code16));
    if (!(ch.dt_s > 0.0) || !std::isfinite(ch.dt_s) || !std::isfinite(ch.t0_s))
      throw InputError(
          fmt::format("ISO-MME channel {} ({}): sampling interval {} s, first sample "
                      "at {} s",
                      c + 1, ch.code16, ch.dt_s, ch.t0_s));
    for (std::size_t k = 0; k < ch.samples.size(); ++k)
      if (!std::isfinite(ch.samples[k]))
        throw InputError(
            fmt::format("ISO-MME channel {} ({}): sample {} is not finite", c + 1, ch.code16, k));
  }
}

// The test header, .mme (docs/criteria.md §7 shows the key set of a real test).
std::string mme_text(const IsoMmeTest& test) {
  const std::pair<const char*, std::string> lines[] = {
      {"Data format edition number", "1.6"},
      {"Laboratory name", "PSOS"},
      {"Laboratory contact name", ""},
      {"Laboratory test ref. number", test.test_name},
      {"Customer name", ""},
      {"Customer test ref. number", ""},
      {"Customer project ref. number", ""},
      {"Title", test.title},
      {"Medium no./number of media", "1/1"},
      {"Timestamp", test.timestamp},
      {"Type of the test", test.test_type},
      {"Subtype of the test", ""},
      {"Regulation", ""},
      {"Reference temperature", ""},
      {"Relative air humidity", ""},
      {"Date of the test", test.date},
      {"Number of test objects", "1"},
      {"Name of test object 1", test.test_object_name},
      {"Comments", test.comments}};
  std::string mme;
  for (const auto& [key, value] : lines) mme += isomme_header_line(key, value);
  return mme;
}

// The channel list, .chn: "code / name" as pyisomme writes it; readers take the code before '/'.
std::string chn_text(const IsoMmeTest& test) {
  std::string chn;
  chn += isomme_header_line("Instrumentation standard", test.instrumentation_standard);
  chn += isomme_header_line("Number of channels", std::to_string(test.channels.size()));
  for (std::size_t c = 0; c < test.channels.size(); ++c) {
    const IsoMmeChannel& ch = test.channels[c];
    const std::string entry =
        ch.name.empty() ? ch.code16 : fmt::format("{} / {}", ch.code16, ch.name);
    chn += isomme_header_line(fmt::format("Name of channel {:03}", c + 1), entry);
  }
  return chn;
}

}  // namespace

void write_isomme(const fs::path& dir, const IsoMmeTest& test) {
  validate_isomme_test(test);
  const std::string mme = mme_text(test), chn = chn_text(test);
  const fs::path channel_dir = dir / "Channel";
  fs::create_directories(channel_dir);
  for (std::size_t c = 0; c < test.channels.size(); ++c)
    write_file_atomic(channel_dir / fmt::format("{}.{:03}", test.test_name, c + 1),
                      channel_file_text(test.channels[c]));
  write_file_atomic(channel_dir / (test.test_name + ".chn"), chn);
  // The .mme last: a folder with a .mme is complete.
  write_file_atomic(dir / (test.test_name + ".mme"), mme);
}

// -----------------------------------------------------------------------------------------------
// ISO-MME reading.

namespace {

// Header "key:value" pairs of a file, with the 1-based line of each; stops at the first line
// that is not a header line (no ':' at all) and returns its index in `data_start`.
struct HeaderField {
  std::string value;  // trimmed; NOVALUE mapped to ""
  std::size_t line;
};

std::map<std::string, HeaderField, std::less<>> parse_header(const std::vector<std::string>& lines,
                                                             const fs::path& file,
                                                             std::size_t& data_start) {
  std::map<std::string, HeaderField, std::less<>> fields;
  std::size_t k = 0;
  for (; k < lines.size(); ++k) {
    const std::string_view line = lines[k];
    if (trim(line).empty()) continue;
    const auto colon = line.find(':');
    if (colon == std::string_view::npos) break;
    const std::string key(trim(line.substr(0, colon)));
    if (key.empty())
      throw InputError(
          fmt::format("{}:{}: header line has no key before ':'", file.string(), k + 1));
    std::string value(trim(line.substr(colon + 1)));
    if (value == "NOVALUE") value.clear();
    fields.emplace(key, HeaderField{value, k + 1});  // the first occurrence wins
  }
  data_start = k;
  return fields;
}

std::string header_value(const std::map<std::string, HeaderField, std::less<>>& fields,
                         std::string_view key) {
  const auto it = fields.find(key);
  return it == fields.end() ? std::string() : it->second.value;
}

// Finds a directory entry by name, ignoring case.
std::optional<fs::path> find_entry_ci(const fs::path& dir, std::string_view name, bool directory) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec)) {
    if (directory ? !entry.is_directory() : !entry.is_regular_file()) continue;
    if (lower(entry.path().filename().string()) == lower(name)) return entry.path();
  }
  return std::nullopt;
}

// The implicit time axis must be finite and increase at every sample: a first sample far from
// zero against the interval loses the interval to rounding.
void check_time_axis(const IsoMmeChannel& ch, const std::string& where, std::size_t t0_line) {
  double last = sample_time_s(ch, 0);
  for (std::size_t k = 1; k < ch.samples.size(); ++k) {
    const double t = sample_time_s(ch, k);
    if (!std::isfinite(t) || !(t > last))
      throw InputError(fmt::format(
          "{}:{}: 'Time of first sample' {} s with 'Sampling interval' {} s gives sample times "
          "that do not increase (sample {} of {})", where, t0_line, ch.t0_s, ch.dt_s, k + 1,
          ch.samples.size()));
    last = t;
  }
}

}  // namespace

IsoMmeChannel read_isomme_channel_file(const fs::path& channel_file) {
  const std::vector<std::string> lines = read_lines(channel_file);
  const std::string where = channel_file.string();
  std::size_t data_start = 0;
  const auto fields = parse_header(lines, channel_file, data_start);
  if (fields.empty())
    throw InputError(fmt::format("{}:1: expected ISO-MME header lines 'key:value'", where));

  auto required_number = [&](std::string_view key) {
    const auto it = fields.find(key);
    if (it == fields.end() || it->second.value.empty())
      throw InputError(fmt::format("{}: header has no '{}'", where, key));
    return require_number(it->second.value, channel_file, it->second.line,
                          fmt::format("'{}'", key));
  };

  IsoMmeChannel ch;
  const std::string reference = lower(header_value(fields, "Reference channel"));
  if (!reference.empty() && reference != "implicit")
    throw InputError(fmt::format(
        "{}:{}: 'Reference channel' is '{}'; only an implicit time axis is supported", where,
        fields.find("Reference channel")->second.line, header_value(fields, "Reference channel")));
  ch.dt_s = required_number("Sampling interval");
  if (!(ch.dt_s > 0.0))
    throw InputError(fmt::format("{}:{}: 'Sampling interval' {} is not positive", where,
                                 fields.find("Sampling interval")->second.line, ch.dt_s));
  ch.t0_s = required_number("Time of first sample");
  ch.code16 = header_value(fields, "Channel code");
  ch.name = header_value(fields, "Name of the channel");
  ch.unit = header_value(fields, "Unit");
  ch.dimension = header_value(fields, "Dimension");
  ch.direction = header_value(fields, "Direction");
  if (const auto it = fields.find("Channel frequency class");
      it != fields.end() && !it->second.value.empty()) {
    ch.cfc = static_cast<int>(std::lround(require_number(
        it->second.value, channel_file, it->second.line, "'Channel frequency class'")));
  } else if (ch.code16.size() == 16) {
    ch.cfc = cfc_from_isomme_filter_class(ch.code16[15]);
  }
  if (ch.dimension.empty() && ch.code16.size() == 16) ch.dimension = ch.code16.substr(12, 2);
  if (ch.direction.empty() && ch.code16.size() == 16) ch.direction = ch.code16.substr(14, 1);

  for (std::size_t k = data_start; k < lines.size(); ++k) {
    if (trim(lines[k]).empty()) continue;
    ch.samples.push_back(require_number(lines[k], channel_file, k + 1, "sample"));
  }
  if (const auto it = fields.find("Number of samples");
      it != fields.end() && !it->second.value.empty()) {
    const double declared =
        require_number(it->second.value, channel_file, it->second.line, "'Number of samples'");
    if (declared != static_cast<double>(ch.samples.size()))
      throw InputError(fmt::format("{}:{}: 'Number of samples' is {} but the file has {} samples",
                                   where, it->second.line, it->second.value, ch.samples.size()));
  }
  if (ch.samples.empty()) throw InputError(fmt::format("{}: no samples after the header", where));
  check_time_axis(ch, where, fields.find("Time of first sample")->second.line);
  return ch;
}

Signal isomme_signal(const IsoMmeChannel& ch) {
  Signal signal;
  signal.name = ch.code16;
  signal.unit = canonical_unit(ch.unit);
  signal.t_s.resize(ch.samples.size());
  for (std::size_t k = 0; k < ch.samples.size(); ++k) signal.t_s[k] = sample_time_s(ch, k);
  signal.values = ch.samples;
  return signal;
}

Signal read_isomme_channel(const fs::path& channel_file) {
  Signal signal = isomme_signal(read_isomme_channel_file(channel_file));
  if (signal.name.empty()) signal.name = channel_file.filename().string();
  return signal;
}

bool isomme_code_matches(std::string_view pattern, std::string_view code) {
  if (pattern.size() != code.size()) return false;
  for (std::size_t k = 0; k < code.size(); ++k) {
    const auto up = [](char c) { return std::toupper(static_cast<unsigned char>(c)); };
    if (pattern[k] != '?' && up(pattern[k]) != up(code[k])) return false;
  }
  return true;
}

IsoMmeTest read_isomme(const fs::path& dir) {
  std::vector<fs::path> mme_files;
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file() && lower(entry.path().extension().string()) == ".mme")
      mme_files.push_back(entry.path());
  if (ec) throw InputError(fmt::format("{}: cannot list folder: {}", dir.string(), ec.message()));
  if (mme_files.size() != 1)
    throw InputError(
        fmt::format("{}: expected one .mme file, found {}", dir.string(), mme_files.size()));

  IsoMmeTest test;
  test.test_name = mme_files[0].stem().string();
  std::size_t ignored = 0;
  const auto mme = parse_header(read_lines(mme_files[0]), mme_files[0], ignored);
  test.title = header_value(mme, "Title");
  test.date = header_value(mme, "Date of the test");
  test.timestamp = header_value(mme, "Timestamp");
  test.test_type = header_value(mme, "Type of the test");
  test.test_object_name = header_value(mme, "Name of test object 1");
  test.comments = header_value(mme, "Comments");

  const auto channel_dir = find_entry_ci(dir, "Channel", true);
  if (!channel_dir) throw InputError(fmt::format("{}: no Channel folder", dir.string()));
  const auto chn_file = find_entry_ci(*channel_dir, test.test_name + ".chn", false);
  if (!chn_file)
    throw InputError(fmt::format("{}: no {}.chn", channel_dir->string(), test.test_name));
  const auto chn = parse_header(read_lines(*chn_file), *chn_file, ignored);
  test.instrumentation_standard = header_value(chn, "Instrumentation standard");

  // "Name of channel NNN" entries in numeric order (std::map orders the zero-padded keys).
  for (const auto& [key, field] : chn) {
    constexpr std::string_view kPrefix = "Name of channel ";
    if (!std::string_view(key).starts_with(kPrefix)) continue;
    const std::string number(trim(std::string_view(key).substr(kPrefix.size())));
    const auto file = find_entry_ci(*channel_dir, test.test_name + "." + number, false);
    if (!file)
      throw InputError(fmt::format("{}:{}: channel file {}.{} not found", chn_file->string(),
                                   field.line, test.test_name, number));
    test.channels.push_back(read_isomme_channel_file(*file));
  }
  return test;
}

std::vector<const IsoMmeChannel*> find_isomme_channels(const IsoMmeTest& test,
                                                       std::string_view selector) {
  std::vector<const IsoMmeChannel*> found;
  for (const auto& ch : test.channels)
    if (isomme_code_matches(selector, ch.code16)) found.push_back(&ch);
  if (!found.empty()) return found;
  for (const auto& ch : test.channels)
    if (!ch.name.empty() && lower(ch.name) == lower(selector)) found.push_back(&ch);
  return found;
}

// -----------------------------------------------------------------------------------------------
// Any source.

std::string_view signal_source_name(SignalSource source) {
  switch (source) {
    case SignalSource::kPsosResult:
      return "PSOS result folder";
    case SignalSource::kCsv:
      return "CSV file";
    case SignalSource::kIsoMmeTest:
      return "ISO-MME test";
    case SignalSource::kIsoMmeChannel:
      return "ISO-MME channel file";
    case SignalSource::kNhtsaAscii:
      return "NHTSA ASCII file";
  }
  return "";
}

namespace {

bool has_mme_file(const fs::path& dir) {
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.is_regular_file() && lower(entry.path().extension().string()) == ".mme") return true;
  return false;
}

// The kind of a file from its first line that is neither blank nor a '#' comment.
SignalSource sniff_file(const fs::path& file) {
  for (const std::string& line : read_lines(file)) {
    if (is_skipped_line(line)) continue;
    const auto colon = line.find(':');
    if (colon != std::string::npos && !trim(std::string_view(line).substr(0, colon)).empty() &&
        !is_number(trim(std::string_view(line).substr(0, colon))))
      return SignalSource::kIsoMmeChannel;
    const auto fields = split_whitespace(line);
    if (fields.size() == 2 && is_number(fields[0]) && is_number(fields[1]))
      return SignalSource::kNhtsaAscii;
    return SignalSource::kCsv;
  }
  return SignalSource::kCsv;  // the CSV reader reports the empty file
}

}  // namespace

SignalSource detect_signal_source(const fs::path& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) {
    if (fs::is_regular_file(path / "timeseries.csv", ec)) return SignalSource::kPsosResult;
    if (has_mme_file(path)) return SignalSource::kIsoMmeTest;
    throw InputError(fmt::format(
        "{}: a folder with neither timeseries.csv (a PSOS result) nor a .mme file (an ISO-MME "
        "test)",
        path.string()));
  }
  if (!fs::exists(path, ec)) throw InputError(fmt::format("{}: no such file", path.string()));
  if (lower(path.extension().string()) == ".mme") return SignalSource::kIsoMmeTest;
  return sniff_file(path);
}

Signal read_signal(const fs::path& path, const std::string& channel,
                   const std::string& time_column) {
  switch (detect_signal_source(path)) {
    case SignalSource::kPsosResult:
      return read_csv_signal(path / "timeseries.csv", "t_s", channel);
    case SignalSource::kCsv:
      return read_csv_signal(path, time_column, channel);
    case SignalSource::kIsoMmeChannel:
      return read_isomme_channel(path);
    case SignalSource::kNhtsaAscii:
      return read_nhtsa_ascii(path);
    case SignalSource::kIsoMmeTest:
      break;
  }
  const fs::path dir = fs::is_directory(path) ? path : path.parent_path();
  const IsoMmeTest test = read_isomme(dir);
  const auto found = find_isomme_channels(test, channel);
  if (found.size() == 1) return isomme_signal(*found.front());
  std::vector<std::string> codes;
  if (found.empty())
    for (const auto& ch : test.channels) codes.push_back(ch.code16);
  else
    for (const auto* ch : found) codes.push_back(ch->code16);
  throw InputError(fmt::format(
      "{}: channel '{}' {} ({})", dir.string(), channel,
      found.empty() ? "matches no channel code or name; the test has" : "is ambiguous; it matches",
      fmt::join(codes, ", ")));
}

}  // namespace psos::criteria
