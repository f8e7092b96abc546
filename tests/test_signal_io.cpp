// Tests of the CSV, NHTSA ASCII and ISO-MME readers and the ISO-MME writer
// (docs/criteria.md, sections 6 and 7).
#include <gtest/gtest.h>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <random>
#include <regex>
#include <sstream>
#include <string>
#include <vector>

#include "base/error.hpp"
#include "criteria/hic.hpp"
#include "io/signal_io.hpp"

namespace psos::criteria {
namespace {

namespace fs = std::filesystem;

// A fresh folder under the system temp directory, removed afterwards.
class TempDirTest : public testing::Test {
 protected:
  void SetUp() override {
    std::random_device rd;
    dir_ = fs::temp_directory_path() /
           ("psos_signal_io_" + std::to_string(rd()) + "_" + std::to_string(rd()));
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }
  fs::path write(const std::string& name, const std::string& text) const {
    const fs::path p = dir_ / name;
    std::ofstream(p, std::ios::binary) << text;
    return p;
  }
  static std::string slurp(const fs::path& p) {
    std::ifstream in(p, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  fs::path dir_;
};

// Expects InputError whose message names the file and the "file:line:" location.
template <typename F>
void expect_input_error_at(F f, const fs::path& file, int line, const std::string& needle) {
  try {
    f();
    ADD_FAILURE() << "expected InputError for " << file;
  } catch (const InputError& e) {
    const std::string message = e.what();
    const std::string location =
        line > 0 ? file.string() + ":" + std::to_string(line) + ":" : file.string() + ":";
    EXPECT_NE(message.find(location), std::string::npos) << message;
    EXPECT_NE(message.find(needle), std::string::npos) << message;
  }
}

using CsvSignal = TempDirTest;

TEST_F(CsvSignal, ReadsNamedColumnsWithUnitFromNameSuffix) {
  const auto p = write("a.csv",
                       "# comment\nt_s,F_b1_N,head_acc_res_g\n0,1,10\n0.0001,2,20\n\n"
                       "0.0002,3,30\r\n");
  const Signal s = read_csv_signal(p, "t_s", "head_acc_res_g");
  EXPECT_EQ(s.t_s, (std::vector<double>{0.0, 0.0001, 0.0002}));
  EXPECT_EQ(s.values, (std::vector<double>{10, 20, 30}));
  EXPECT_EQ(s.unit, "g");
  EXPECT_EQ(s.name, "head_acc_res_g");
  EXPECT_EQ(s.source_lines, (std::vector<std::size_t>{3, 4, 6}));
  EXPECT_EQ(read_csv_signal(p, "t_s", "F_b1_N").unit, "N");
}

TEST_F(CsvSignal, ReadsUnitRowSemicolonsQuotesAndMilliseconds) {
  const auto p = write("b.csv", "\"time\";\"accel\"\n[ms];[m/s^2]\n0;1.5\n0.1;-2.5e1\n0.2;+3\n");
  const Signal s = read_csv_signal(p, "time", "accel");
  ASSERT_EQ(s.t_s.size(), 3u);
  EXPECT_DOUBLE_EQ(s.t_s[1], 0.0001);
  EXPECT_EQ(s.values, (std::vector<double>{1.5, -25.0, 3.0}));
  EXPECT_EQ(s.unit, "m/s2");
}

TEST_F(CsvSignal, MissingColumnIsInputErrorNamingFileAndLine) {
  const auto p = write("c.csv", "t_s,a_g\n0,1\n");
  expect_input_error_at([&] { read_csv_signal(p, "t_s", "b_g"); }, p, 1, "no column 'b_g'");
  expect_input_error_at([&] { read_csv_signal(p, "time", "a_g"); }, p, 1, "no column 'time'");
}

TEST_F(CsvSignal, MalformedNumberIsInputErrorNamingFileAndLine) {
  const auto p = write("d.csv", "t_s,a_g\n0,1\n0.0001,1.2.3\n");
  expect_input_error_at([&] { read_csv_signal(p, "t_s", "a_g"); }, p, 3, "'1.2.3' is not a number");
  const auto q = write("d2.csv", "t_s,a_g\n0,1\n0.0001,\n");
  expect_input_error_at([&] { read_csv_signal(q, "t_s", "a_g"); }, q, 3, "is not a number");
}

TEST_F(CsvSignal, WrongFieldCountIsInputErrorNamingFileAndLine) {
  const auto p = write("e.csv", "t_s,a_g,b_g\n0,1,2\n0.0001,1\n");
  expect_input_error_at([&] { read_csv_signal(p, "t_s", "a_g"); }, p, 3, "expected 3 fields");
}

TEST_F(CsvSignal, NonIncreasingTimeIsInputErrorNamingFileAndLine) {
  const auto p = write("f.csv", "t_s,a_g\n0,1\n0.0001,2\n0.0001,3\n");
  expect_input_error_at([&] { read_csv_signal(p, "t_s", "a_g"); }, p, 4, "does not increase");
  const auto q = write("f2.csv", "t_s,a_g\n0.1,1\n0.0,2\n");
  expect_input_error_at([&] { read_csv_signal(q, "t_s", "a_g"); }, q, 3, "does not increase");
}

TEST_F(CsvSignal, NanAndInfinityAreInputErrorsNamingFileAndLine) {
  const auto p = write("g.csv", "t_s,a_g\n0,1\n0.0001,nan\n");
  expect_input_error_at([&] { read_csv_signal(p, "t_s", "a_g"); }, p, 3, "NaN");
  const auto q = write("g2.csv", "t_s,a_g\n0,1\nNaN,2\n");
  expect_input_error_at([&] { read_csv_signal(q, "t_s", "a_g"); }, q, 3, "NaN");
  const auto r = write("g3.csv", "t_s,a_g\n0,inf\n");
  expect_input_error_at([&] { read_csv_signal(r, "t_s", "a_g"); }, r, 2, "infinite");
}

TEST_F(CsvSignal, BadHeaderIsInputErrorNamingFileAndLine) {
  const auto dup = write("h1.csv", "t_s,a_g,a_g\n0,1,2\n");
  expect_input_error_at([&] { read_csv_signal(dup, "t_s", "a_g"); }, dup, 1, "duplicate");
  const auto numeric = write("h2.csv", "0,1\n0.0001,2\n");
  expect_input_error_at([&] { read_csv_signal(numeric, "t_s", "a_g"); }, numeric, 1,
                        "expected column names");
  const auto empty_name = write("h3.csv", "\n# c\nt_s,,a_g\n0,1,2\n");
  expect_input_error_at([&] { read_csv_signal(empty_name, "t_s", "a_g"); }, empty_name, 3,
                        "has no name");
  const auto time_unit = write("h4.csv", "t,a\ng,g\n0,1\n");
  expect_input_error_at([&] { read_csv_signal(time_unit, "t", "a"); }, time_unit, 2,
                        "expected s or ms");
}

TEST_F(CsvSignal, EmptyOrMissingFileIsInputError) {
  const auto empty = write("i.csv", "# only a comment\n\n");
  expect_input_error_at([&] { read_csv_signal(empty, "t_s", "a_g"); }, empty, 0, "empty file");
  const auto header_only = write("j.csv", "t_s,a_g\n");
  expect_input_error_at([&] { read_csv_signal(header_only, "t_s", "a_g"); }, header_only, 0,
                        "no data rows");
  const fs::path missing = dir_ / "missing.csv";
  expect_input_error_at([&] { read_csv_signal(missing, "t_s", "a_g"); }, missing, 0, "cannot open");
}

TEST(SignalUnits, CanonicalUnitsAndColumnSuffixes) {
  EXPECT_EQ(canonical_unit(" m/s**2 "), "m/s2");
  EXPECT_EQ(canonical_unit("m/(s*s)"), "m/s2");
  EXPECT_EQ(canonical_unit("G"), "g");
  EXPECT_EQ(canonical_unit("furlong"), "furlong");
  EXPECT_EQ(unit_from_column_name("t_s"), "s");
  EXPECT_EQ(unit_from_column_name("vehicle_acc_x_mps2"), "m/s2");
  EXPECT_EQ(unit_from_column_name("defl_c1_m"), "m");
  EXPECT_EQ(unit_from_column_name("strain_b1"), "");
  EXPECT_EQ(unit_from_column_name("time"), "");
}

using NhtsaAscii = TempDirTest;

TEST_F(NhtsaAscii, ReadsTwoWhitespaceColumns) {
  const auto p = write("v11391.001", "  -0.0100  1.5\n-0.0099\t-2.0E+00\n\n-0.0098   3\n");
  const Signal s = read_nhtsa_ascii(p);
  EXPECT_EQ(s.t_s, (std::vector<double>{-0.01, -0.0099, -0.0098}));
  EXPECT_EQ(s.values, (std::vector<double>{1.5, -2.0, 3.0}));
  EXPECT_EQ(s.name, "v11391.001");
  EXPECT_EQ(s.unit, "");
}

TEST_F(NhtsaAscii, MalformedInputIsInputErrorNamingFileAndLine) {
  const auto header = write("v1.001", "TIME VALUE\n0 1\n");
  expect_input_error_at([&] { read_nhtsa_ascii(header); }, header, 1, "'TIME' is not a number");
  const auto three = write("v2.001", "0 1\n0.1 2 3\n");
  expect_input_error_at([&] { read_nhtsa_ascii(three); }, three, 2, "expected 2");
  const auto number = write("v3.001", "0 1\n0.1 x2\n");
  expect_input_error_at([&] { read_nhtsa_ascii(number); }, number, 2, "'x2' is not a number");
  const auto order = write("v4.001", "0 1\n0.1 2\n0.05 3\n");
  expect_input_error_at([&] { read_nhtsa_ascii(order); }, order, 3, "does not increase");
  const auto nan = write("v5.001", "0 1\n0.1 nan\n");
  expect_input_error_at([&] { read_nhtsa_ascii(nan); }, nan, 2, "NaN");
  const auto empty = write("v6.001", "\n\n");
  expect_input_error_at([&] { read_nhtsa_ascii(empty); }, empty, 0, "no samples");
}

using IsoMme = TempDirTest;

TEST(IsoMmeCodes, PsosChannelsHaveSixteenCharacterCodesPerReference) {
  EXPECT_EQ(psos_isomme_code("head_acc_res_g", "hybrid3_50m", 1000), "13HEAD0000H3ACRA");
  EXPECT_EQ(psos_isomme_code("chest_acc_res_g", "hybrid3_50m", 180), "13CHST0000H3ACRC");
  EXPECT_EQ(psos_isomme_code("defl_c1_m", "hybrid3_05f", 180), "13CHST0000HFDSXC");
  EXPECT_EQ(psos_isomme_code("F_b1_N", "hybrid3_50m", 60), "13SEBE0000B3FO0D");
  EXPECT_EQ(psos_isomme_code("F_b2_N", "hybrid3_50m", 60), "13SEBEMI00B3FO0D");
  EXPECT_EQ(psos_isomme_code("F_b3_N", "hybrid3_50m", 60), "13SEBE0000B4FO0D");
  EXPECT_EQ(psos_isomme_code("F_b4_N", "hybrid3_50m", 60), "13SEBE0000B5FO0D");
  EXPECT_EQ(psos_isomme_code("F_b5_N", "hybrid3_50m", 0), "13SEBE0000B6FO00");
  EXPECT_EQ(psos_isomme_code("vehicle_acc_x_mps2", "hybrid3_50m", 60), "10VEHCCG0000ACXD");
  EXPECT_EQ(isomme_channel_code('1', '1', "HEAD", "00", "00", "H3", "AC", 'X', 1000),
            "11HEAD0000H3ACXA");
  EXPECT_THROW(isomme_channel_code('1', '1', "HEA", "00", "00", "H3", "AC", 'X', 1000), InputError);
  EXPECT_THROW(isomme_channel_code('1', '1', "head", "00", "00", "H3", "AC", 'X', 1000),
               InputError);
  EXPECT_THROW(isomme_channel_code('1', '1', "HEAD", "00", "00", "H3", "AC", 'X', 200), InputError);
  EXPECT_THROW(psos_isomme_code("strain_b1", "hybrid3_50m", 60), InputError);
  EXPECT_THROW(psos_isomme_code("head_acc_res_g", "robot", 60), InputError);
  EXPECT_EQ(cfc_from_isomme_filter_class('C'), 180);
  EXPECT_EQ(cfc_from_isomme_filter_class('P'), 0);
}

TEST(IsoMmeCodes, HeaderLineIsKeyPaddedTo28ThenColonThenValue) {
  EXPECT_EQ(isomme_header_line("Unit", "N"), "Unit                        :N\n");
  EXPECT_EQ(isomme_header_line("Customer project ref. number", ""),
            "Customer project ref. number:NOVALUE\n");
  EXPECT_THROW(isomme_header_line("A key that is far too long for it", "x"), InputError);
}

TEST_F(IsoMme, ExportThenImportGivesSameSamplesAndExactHeaderSyntax) {
  std::mt19937_64 rng(99);
  std::normal_distribution<double> noise(0.0, 1.0);
  const double dt = 1e-4, t0 = -0.01;
  auto random_values = [&](double scale) {
    std::vector<double> v(1201);
    for (double& x : v) x = scale * noise(rng);
    return v;
  };
  IsoMmeTest test;
  test.title = "Standard belt, 56 km/h";
  test.date = "2024-05-17";
  test.comments = "synthetic";
  test.instrumentation_standard = "SAE J211-1";
  const std::vector<double> head_g = random_values(40.0);
  test.channels.push_back(
      psos_isomme_channel("head_acc_res_g", head_g, dt, t0, 1000, "hybrid3_50m"));
  test.channels.push_back(
      psos_isomme_channel("F_b1_N", random_values(5000.0), dt, t0, 60, "hybrid3_50m"));
  test.channels.push_back(
      psos_isomme_channel("defl_c1_m", random_values(0.03), dt, t0, 180, "hybrid3_50m"));
  IsoMmeChannel raw;  // a hand-made channel with tiny and huge values, unfiltered
  raw.code16 = "13SEBE0000B6FO00";
  raw.unit = "N";
  raw.dt_s = 5e-5;
  raw.t0_s = 0.0;
  raw.samples = {0.0, 1e-300, -1.234567890123e12, 6.02214076e23, -3.0};
  test.channels.push_back(raw);

  const fs::path out = dir_ / "isomme";
  write_isomme(out, test);
  ASSERT_TRUE(fs::exists(out / "psos.mme"));
  ASSERT_TRUE(fs::exists(out / "Channel" / "psos.chn"));
  for (const char* ext : {"001", "002", "003", "004"})
    ASSERT_TRUE(fs::exists(out / "Channel" / (std::string("psos.") + ext))) << ext;
  EXPECT_FALSE(fs::exists(out / "Channel" / "psos.005"));

  // Every header line: exactly 28 characters of key, ':', a non-empty value (NOVALUE if none).
  const std::regex header_line(R"(^[^:]{28}:\S.*$)");
  auto check_header = [&](const fs::path& file, bool has_data) {
    std::istringstream in(slurp(file));
    std::string line;
    int headers = 0;
    while (std::getline(in, line)) {
      if (has_data && line.find(':') == std::string::npos) break;  // first sample
      EXPECT_TRUE(std::regex_match(line, header_line)) << file << ": '" << line << "'";
      EXPECT_NE(line.back(), ' ') << file << ": '" << line << "'";
      ++headers;
    }
    EXPECT_GT(headers, 0) << file;
  };
  check_header(out / "psos.mme", false);
  check_header(out / "Channel" / "psos.chn", false);
  for (const char* ext : {"001", "002", "003", "004"})
    check_header(out / "Channel" / (std::string("psos.") + ext), true);
  EXPECT_NE(slurp(out / "psos.mme").find("Customer name               :NOVALUE\n"),
            std::string::npos);
  EXPECT_NE(slurp(out / "Channel" / "psos.chn")
                .find("Name of channel 001         :13HEAD0000H3ACRA / Head acceleration "
                      "resultant\n"),
            std::string::npos);

  const IsoMmeTest back = read_isomme(out);
  EXPECT_EQ(back.test_name, "psos");
  EXPECT_EQ(back.title, test.title);
  EXPECT_EQ(back.date, test.date);
  EXPECT_EQ(back.timestamp, "");
  EXPECT_EQ(back.instrumentation_standard, "SAE J211-1");
  ASSERT_EQ(back.channels.size(), test.channels.size());
  for (std::size_t c = 0; c < test.channels.size(); ++c) {
    const IsoMmeChannel& a = test.channels[c];
    const IsoMmeChannel& b = back.channels[c];
    SCOPED_TRACE(a.code16);
    EXPECT_EQ(b.code16.size(), 16u);
    EXPECT_EQ(b.code16, a.code16);
    EXPECT_EQ(b.name, a.name);
    EXPECT_EQ(b.unit, a.unit);
    EXPECT_EQ(b.dt_s, a.dt_s);  // shortest round-trip print
    EXPECT_EQ(b.t0_s, a.t0_s);
    EXPECT_EQ(b.cfc, a.cfc);
    EXPECT_EQ(b.dimension, a.code16.substr(12, 2));
    EXPECT_EQ(b.direction, a.code16.substr(14, 1));
    ASSERT_EQ(b.samples.size(), a.samples.size());
    // %.9E keeps 10 significant digits: relative error at most 5e-10.
    for (std::size_t k = 0; k < a.samples.size(); ++k)
      ASSERT_LE(std::abs(b.samples[k] - a.samples[k]), 5e-10 * std::abs(a.samples[k]))
          << "sample " << k;
  }
  // Accelerations in g go out in m/s^2.
  EXPECT_EQ(back.channels[0].unit, "m/(s*s)");
  EXPECT_NEAR(back.channels[0].samples[7], head_g[7] * kStandardGravity_mps2,
              5e-10 * std::abs(head_g[7] * kStandardGravity_mps2));

  // A channel file read as a Signal: implicit time axis t0 + i*dt.
  const Signal s = read_isomme_channel(out / "Channel" / "psos.002");
  EXPECT_EQ(s.name, "13SEBE0000B3FO0D");
  EXPECT_EQ(s.unit, "N");
  ASSERT_EQ(s.t_s.size(), 1201u);
  EXPECT_DOUBLE_EQ(s.t_s[0], -0.01);
  EXPECT_DOUBLE_EQ(s.t_s[1200], -0.01 + 1200 * 1e-4);
}

TEST_F(IsoMme, InvalidTestIsRejectedBeforeWriting) {
  IsoMmeTest test;
  IsoMmeChannel ch;
  ch.code16 = "13SEBE0000B3FO0";  // 15 characters
  ch.dt_s = 1e-4;
  ch.samples = {1.0};
  test.channels.push_back(ch);
  EXPECT_THROW(write_isomme(dir_ / "bad", test), InputError);
  test.channels[0].code16 = "13SEBE0000B3FO0D";
  test.channels[0].dt_s = 0.0;
  EXPECT_THROW(write_isomme(dir_ / "bad", test), InputError);
  test.channels[0].dt_s = 1e-4;
  test.test_name = "../escape";
  EXPECT_THROW(write_isomme(dir_ / "bad", test), InputError);
  EXPECT_FALSE(fs::exists(dir_ / "bad"));
}

TEST_F(IsoMme, ReadsAVerbatimPublishedChannelHeader) {
  // pyisomme's test channel header (docs/criteria.md 7), verbatim, with "Number of samples" set
  // to the three samples given.
  const std::string text =
      "Channel code                :24NECKUP00P2MOZP\n"
      "Laboratory channel code     :24NECKUP00P2MOZP\n"
      "Customer channel code       :24NECKUP00P2MOZP\n"
      "Reference channel           :implicit\n"
      "Reference channel name      :NOVALUE\n"
      "Data source                 :transducer\n"
      "Test object number          :2\n"
      "Name of the channel         :Neck Upper Moment Z, IDN P1.5\n"
      "Location                    :24NECKUP00P2MOZP\n"
      "Direction                   :Z\n"
      "Pre-filter type             :2000\n"
      "Channel frequency class     :NOVALUE\n"
      "Cut off frequency           :NOVALUE\n"
      "Reference system            :local\n"
      "Transducer type             :NOVALUE\n"
      "Channel amplitude class     :35\n"
      "Sampling interval           :0.0001\n"
      "Unit                        :Nm\n"
      "Time of first sample        :-0.1\n"
      "Number of samples           :3\n"
      "First global maximum value  :2.171756E+0\n"
      "Time of maximum value       :1.417000E-1\n"
      "First global minimum value  :-1.540194E+0\n"
      "Time of minimum value       :3.310000E-2\n"
      "Dimension                   :MO\n"
      "Bit resolution              :16\n"
      "Start offset interval       :-1.000000E-2\n"
      "End offset interval         :0.000000E+0\n"
      "Data status                 :ok\n"
      "-6.774550E-4\r\n"
      "-6.774550E-4\n"
      "1.0E+0\n";
  const auto p = write("test.001", text);
  const IsoMmeChannel ch = read_isomme_channel_file(p);
  EXPECT_EQ(ch.code16, "24NECKUP00P2MOZP");
  EXPECT_EQ(ch.name, "Neck Upper Moment Z, IDN P1.5");
  EXPECT_EQ(ch.unit, "Nm");
  EXPECT_DOUBLE_EQ(ch.dt_s, 1e-4);
  EXPECT_DOUBLE_EQ(ch.t0_s, -0.1);
  EXPECT_EQ(ch.dimension, "MO");
  EXPECT_EQ(ch.direction, "Z");
  EXPECT_EQ(ch.cfc, 0);  // 'P' prefiltered, no class
  EXPECT_EQ(ch.samples, (std::vector<double>{-6.774550E-4, -6.774550E-4, 1.0}));
  const Signal s = read_isomme_channel(p);
  EXPECT_DOUBLE_EQ(s.t_s[2], -0.1 + 2e-4);
}

TEST_F(IsoMme, MalformedChannelFileIsInputErrorNamingFileAndLine) {
  const std::string head =
      "Channel code                :13SEBE0000B3FO0D\n"
      "Sampling interval           :0.0001\n"
      "Time of first sample        :0\n";
  const auto bad_sample = write("a.001", head + "1.0\n2.0x\n");
  expect_input_error_at([&] { read_isomme_channel_file(bad_sample); }, bad_sample, 5,
                        "'2.0x' is not a number");
  const auto count = write("b.001", head + "Number of samples           :3\n1.0\n2.0\n");
  expect_input_error_at([&] { read_isomme_channel_file(count); }, count, 4,
                        "'Number of samples' is 3");
  const auto explicit_axis =
      write("c.001", "Reference channel           :explicit\n" + head + "1\n");
  expect_input_error_at([&] { read_isomme_channel_file(explicit_axis); }, explicit_axis, 1,
                        "implicit");
  const auto no_dt = write("d.001",
                           "Channel code                :13SEBE0000B3FO0D\n"
                           "Time of first sample        :0\n1\n");
  expect_input_error_at([&] { read_isomme_channel_file(no_dt); }, no_dt, 0, "Sampling interval");
  const auto bad_dt = write("e.001",
                            "Sampling interval           :fast\n"
                            "Time of first sample        :0\n1\n");
  expect_input_error_at([&] { read_isomme_channel_file(bad_dt); }, bad_dt, 1, "'fast'");
  const auto nan = write("f.001", head + "nan\n");
  expect_input_error_at([&] { read_isomme_channel_file(nan); }, nan, 4, "NaN");
  const auto no_header = write("g.001", "1.0\n2.0\n");
  expect_input_error_at([&] { read_isomme_channel_file(no_header); }, no_header, 1, "header");
}

// A first sample at 8e26 s leaves no room for a 0.2 ms interval in a double: the implicit time
// axis would not increase (a fuzzing finding, tests/fuzz/isomme/finding_time_axis_flat).
// Times that do resolve the interval, far from zero, still read.
TEST_F(IsoMme, TimeAxisThatDoesNotIncreaseIsInputErrorNamingTheFirstSampleLine) {
  const std::string head =
      "Channel code                :13SEBE0000B3FO0D\n"
      "Sampling interval           :0.0002\n";
  const auto flat = write("a.001", head + "Time of first sample        :81541E+0022\n1\n2\n");
  expect_input_error_at([&] { read_isomme_channel_file(flat); }, flat, 3,
                        "sample times that do not increase (sample 2 of 2)");
  const auto far = write("b.001", head + "Time of first sample        :1e6\n1\n2\n");
  const Signal s = read_isomme_channel(far);
  EXPECT_GT(s.t_s[1], s.t_s[0]);
  EXPECT_NEAR(s.t_s[1] - s.t_s[0], 2e-4, 1e-9);
}

// A small ISO-MME test with a head acceleration (m/s^2, CFC 1000) and a shoulder belt force.
IsoMmeTest two_channel_test() {
  IsoMmeTest test;
  test.test_name = "t1";
  for (int k = 0; k < 2; ++k) {
    IsoMmeChannel ch;
    ch.code16 = k == 0 ? "11HEAD0000H3ACRA" : "11SEBE0000B3FO0D";
    ch.name = k == 0 ? "Head acceleration resultant" : "Shoulder belt force";
    ch.unit = k == 0 ? "m/(s*s)" : "N";
    ch.dt_s = 1e-4;
    ch.t0_s = -0.001;
    ch.cfc = k == 0 ? 1000 : 60;
    ch.samples = {0.0, 1.0, 2.0, 3.0};
    test.channels.push_back(ch);
  }
  return test;
}

TEST_F(TempDirTest, IsoMmeCodesMatchWithWildcardsAndIgnoringCase) {
  EXPECT_TRUE(isomme_code_matches("11HEAD0000H3ACRA", "11head0000h3acra"));
  EXPECT_TRUE(isomme_code_matches("1?HEAD0000??ACR?", "13HEAD0000HFACR0"));
  EXPECT_FALSE(isomme_code_matches("1?HEAD0000??ACR?", "21HEAD0000H3ACRA"));
  EXPECT_FALSE(isomme_code_matches("1?HEAD0000??ACR", "11HEAD0000H3ACRA"));  // length
}

TEST_F(TempDirTest, TestChannelsAreFoundByCodePatternOrByName) {
  const IsoMmeTest test = two_channel_test();
  ASSERT_EQ(find_isomme_channels(test, "11??????????????").size(), 2u);
  const auto by_code = find_isomme_channels(test, "11SEBE0000B3FO0?");
  ASSERT_EQ(by_code.size(), 1u);
  EXPECT_EQ(by_code[0]->code16, "11SEBE0000B3FO0D");
  const auto by_name = find_isomme_channels(test, "head acceleration RESULTANT");
  ASSERT_EQ(by_name.size(), 1u);
  EXPECT_EQ(by_name[0]->code16, "11HEAD0000H3ACRA");
  EXPECT_TRUE(find_isomme_channels(test, "11NECKUP00H3FOZA").empty());
}

TEST_F(TempDirTest, SourcesAreRecognisedByFolderContentAndFirstLine) {
  write_isomme(dir_ / "iso", two_channel_test());
  EXPECT_EQ(detect_signal_source(dir_ / "iso"), SignalSource::kIsoMmeTest);
  EXPECT_EQ(detect_signal_source(dir_ / "iso" / "t1.mme"), SignalSource::kIsoMmeTest);
  EXPECT_EQ(detect_signal_source(dir_ / "iso" / "Channel" / "t1.001"),
            SignalSource::kIsoMmeChannel);
  fs::create_directories(dir_ / "run");
  write("run/timeseries.csv", "t_s,a_g\n0,1\n0.1,2\n");
  EXPECT_EQ(detect_signal_source(dir_ / "run"), SignalSource::kPsosResult);
  EXPECT_EQ(detect_signal_source(write("v1.001", "0.0 1.5\n0.0001 2.5\n")),
            SignalSource::kNhtsaAscii);
  EXPECT_EQ(detect_signal_source(write("a.csv", "# c\nt_s,a_g\n0,1\n")), SignalSource::kCsv);
  fs::create_directories(dir_ / "empty");
  expect_input_error_at([&] { detect_signal_source(dir_ / "empty"); }, dir_ / "empty", 0,
                        "timeseries.csv");
  expect_input_error_at([&] { detect_signal_source(dir_ / "nope"); }, dir_ / "nope", 0,
                        "no such file");
}

TEST_F(TempDirTest, ReadSignalReadsEveryKindOfSource) {
  write_isomme(dir_ / "iso", two_channel_test());
  const Signal head = read_signal(dir_ / "iso", "11HEAD0000H3ACRA", "unused");
  EXPECT_EQ(head.unit, "m/s2");
  EXPECT_EQ(head.values, (std::vector<double>{0, 1, 2, 3}));
  EXPECT_NEAR(head.t_s[3], -0.001 + 3e-4, 1e-15);
  EXPECT_EQ(read_signal(dir_ / "iso", "Shoulder belt force", "").unit, "N");
  EXPECT_EQ(read_signal(dir_ / "iso" / "Channel" / "t1.002", "", "").name, "11SEBE0000B3FO0D");
  fs::create_directories(dir_ / "run");
  write("run/timeseries.csv", "t_s,F_b1_N\n0,1\n0.1,2\n");
  EXPECT_EQ(read_signal(dir_ / "run", "F_b1_N", "ignored").values, (std::vector<double>{1, 2}));
  const fs::path csv = write("a.csv", "time,x\ns,kN\n0,1\n0.1,2\n");
  EXPECT_EQ(read_signal(csv, "x", "time").unit, "kN");
  const Signal nhtsa = read_signal(write("v1.001", "0.0 1.5\n0.0001 2.5\n"), "any", "");
  EXPECT_EQ(nhtsa.values, (std::vector<double>{1.5, 2.5}));
  EXPECT_EQ(nhtsa.unit, "");
}

TEST_F(TempDirTest, MissingOrAmbiguousTestChannelIsInputErrorListingChannels) {
  write_isomme(dir_ / "iso", two_channel_test());
  try {
    read_signal(dir_ / "iso", "11NECKUP00H3FOZA", "");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("11NECKUP00H3FOZA"), std::string::npos) << m;
    EXPECT_NE(m.find("11HEAD0000H3ACRA, 11SEBE0000B3FO0D"), std::string::npos) << m;
  }
  try {
    read_signal(dir_ / "iso", "11??????????????", "");
    ADD_FAILURE() << "no error";
  } catch (const InputError& e) {
    EXPECT_NE(std::string(e.what()).find("ambiguous"), std::string::npos) << e.what();
  }
}

TEST_F(TempDirTest, CsvColumnNamesAreTheCheckedHeader) {
  EXPECT_EQ(read_csv_column_names(write("a.csv", "# x\n\nt_s;b\n0;1\n")),
            (std::vector<std::string>{"t_s", "b"}));
  expect_input_error_at([&] { read_csv_column_names(write("d.csv", "a,a\n")); }, dir_ / "d.csv", 1,
                        "duplicate");
}

}  // namespace
}  // namespace psos::criteria
