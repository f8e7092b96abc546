// The psos command line (src/cli/main.cpp, docs/interface.md): exit codes, messages that name the
// JSON pointer, and no output for bad input.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <fcntl.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <thread>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>

#include "cli/metrics_command.hpp"
#include "test_support.hpp"

namespace psos {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;

std::string read_text(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

struct CommandResult {
  int exit_code = -1;
  std::string out, err;
};

// A scratch folder per test, removed afterwards.
class Cli : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           (std::string("psos_test_cli_") + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  CommandResult psos(const std::string& args) const {
    const fs::path out = dir_ / "stdout.txt", err = dir_ / "stderr.txt";
    const std::string cmd = std::string("'") + PSOS_EXE + "' " + args + " >'" + out.string() +
                            "' 2>'" + err.string() + "'";
    const int status = std::system(cmd.c_str());
    CommandResult r;
    r.exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
    r.out = read_text(out);
    r.err = read_text(err);
    return r;
  }

  // A config that extends the shipped standard case (by absolute path) with `patch`.
  fs::path derived_config(const json& patch) const {
    json doc = patch;
    doc["extends"] = test::config_path("standard_case.json").string();
    const fs::path file = dir_ / "case.json";
    std::ofstream(file) << doc.dump(2);
    return file;
  }

  // `psos simulate` of the derived config: exit code 2, the pointer in the message, no output.
  void expect_bad_input(const json& patch, const std::string& pointer) const {
    const fs::path config = derived_config(patch);
    const fs::path out = dir_ / "out";
    const CommandResult r = psos("simulate '" + config.string() + "' -o '" + out.string() + "'");
    EXPECT_EQ(r.exit_code, 2) << r.err;
    EXPECT_NE(r.err.find(pointer), std::string::npos) << "stderr: " << r.err;
    EXPECT_FALSE(fs::exists(out)) << "output folder written for bad input";
  }

  fs::path dir_;
};

TEST_F(Cli, VersionExitsZero) {
  const CommandResult r = psos("--version");
  EXPECT_EQ(r.exit_code, 0);
  EXPECT_NE(r.out.find("psos"), std::string::npos) << r.out;
}

TEST_F(Cli, MetricsJsonPrintsTheRegistryAndTheTableOneLinePerMetric) {
  const CommandResult j = psos("metrics --json");
  ASSERT_EQ(j.exit_code, 0) << j.err;
  EXPECT_EQ(json::parse(j.out), metrics_json());
  const CommandResult t = psos("metrics");
  ASSERT_EQ(t.exit_code, 0) << t.err;
  EXPECT_EQ(t.out, metrics_table());
}

TEST_F(Cli, CheckOfShippedStandardCaseExitsZero) {
  const CommandResult r = psos("check '" + test::config_path("standard_case.json").string() + "'");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// Every shipped configuration and study spec (configs/, configs/paper/) is valid: a spec's design
// pointers exist in its resolved base, its metrics are known.
TEST_F(Cli, CheckOfEveryShippedConfigAndSpecExitsZero) {
  int checked = 0;
  for (const char* dir : {"", "paper"})
    for (const auto& e : std::filesystem::directory_iterator(test::config_path(dir))) {
      if (e.path().extension() != ".json") continue;
      const CommandResult r = psos("check '" + e.path().string() + "'");
      EXPECT_EQ(r.exit_code, 0) << e.path() << ": " << r.err;
      ++checked;
    }
  EXPECT_GE(checked, 12);
}

TEST_F(Cli, CheckOfBadConfigExitsTwo) {
  const CommandResult r = psos("check '" + derived_config({{"solver", {{"rtoll", 1e-6}}}}).string() + "'");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("/solver/rtoll"), std::string::npos) << r.err;
}

TEST_F(Cli, UnknownKeyExitsTwo) { expect_bad_input({{"solver", {{"rtoll", 1e-6}}}}, "/solver/rtoll"); }

TEST_F(Cli, WrongTypeExitsTwo) {
  expect_bad_input({{"occupant", {{"segments", {{"head", {{"mass_kg", "5.41"}}}}}}}},
                   "/occupant/segments/head/mass_kg");
}

TEST_F(Cli, BadEnumNameExitsTwo) {
  expect_bad_input({{"solver", {{"method", "euler"}}}}, "/solver/method");
}

TEST_F(Cli, NegativeMassExitsTwo) {
  expect_bad_input({{"occupant", {{"segments", {{"thigh", {{"mass_kg", -22.09}}}}}}}},
                   "/occupant/segments/thigh/mass_kg");
}

TEST_F(Cli, NonMonotonicTableExitsTwo) {
  const json depths = {0, 0.02, 0.01, 0.06, 0.08, 0.10};
  expect_bad_input(
      {{"vehicle", {{"contact_laws", {{"seat_foam", {{"loading", {{"depth_m", depths}}}}}}}}}},
      "/vehicle/contact_laws/seat_foam/loading/depth_m/2");
}

TEST_F(Cli, EmptyPulseTableExitsTwo) {
  // The standard pulse is a half-sine: its duration_s is dropped (merge patch null).
  const json pulse = {{"type", "table"},
                      {"duration_s", nullptr},
                      {"table", {{"t_s", json::array()}, {"a_g", json::array()}}}};
  expect_bad_input({{"pulse", pulse}}, "/pulse/table/t_s");
}

TEST_F(Cli, EmptyPulseFileExitsTwo) {
  const fs::path csv = dir_ / "empty_pulse.csv";
  std::ofstream(csv) << "t_s,a_g\n";
  const json pulse = {{"type", "file"},        {"file", csv.string()}, {"format", "csv"},
                      {"time_column", "t_s"},  {"accel_column", "a_g"}, {"accel_unit", "g"},
                      {"duration_s", nullptr}};
  // The message names the file (docs/interface.md, exit codes: the file, the pointer or line).
  expect_bad_input({{"pulse", pulse}}, csv.string());
}

TEST_F(Cli, ReferenceTestChannelMatchingNoTestChannelExitsTwoNamingItsPointer) {
  const fs::path test = test::config_path("reference_tests/synthetic_viscous_belt");
  const json reference = {{"isomme", test.string()}, {"channels", {{"F_b1_N", "11SEBE0000B3FO0?"}}}};
  expect_bad_input({{"reference_test", reference}}, "/reference_test/channels/F_b1_N");
}

TEST_F(Cli, BadSetPointerExitsTwo) {
  const fs::path out = dir_ / "out";
  const CommandResult r = psos("simulate '" + test::config_path("standard_case.json").string() + "' -o '" +
                     out.string() + "' --set /nosuch/key=1");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/nosuch/key"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out));
  // A misspelt key under an existing object is caught by the strict reader.
  const CommandResult r2 = psos("simulate '" + test::config_path("standard_case.json").string() + "' -o '" +
                      out.string() + "' --set /solver/rtoll=1e-6");
  EXPECT_EQ(r2.exit_code, 2) << r2.err;
  EXPECT_NE(r2.err.find("/solver/rtoll"), std::string::npos) << r2.err;
  EXPECT_FALSE(fs::exists(out));
}

// --- Output folders: one psos at a time, and nothing half-written ----------------------------

// (Quoted for the shell; std::string's operator+ here draws a false -Wrestrict from GCC 12.)
std::string standard_case() {
  std::string quoted = test::config_path("standard_case.json").string();
  quoted.insert(quoted.begin(), '\'');
  quoted.push_back('\'');
  return quoted;
}
const char* kShortRun = " --set /solver/end_time_s=0.05 --set /output/isomme=false";

TEST_F(Cli, SimulateIntoAFolderLockedByAnotherProcessIsRefusedUntilThatOneIsKilled) {
  const fs::path out = dir_ / "out";
  test::LockHolder holder(out);
  ASSERT_TRUE(holder.locked());
  const std::string args = "simulate " + standard_case() + " -o '" + out.string() + "'" + kShortRun;
  const CommandResult refused = psos(args);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find(out.string() + ": another psos (process " +
                             std::to_string(holder.pid()) + ")"),
            std::string::npos)
      << refused.err;
  EXPECT_FALSE(fs::exists(out / "timeseries.csv"));
  EXPECT_FALSE(fs::exists(out / "summary.json"));
  holder.kill9();
  const CommandResult after = psos(args);
  EXPECT_EQ(after.exit_code, 0) << after.err;
  EXPECT_TRUE(fs::exists(out / "summary.json"));
}

TEST_F(Cli, OptimizeIntoAFolderLockedByAnotherProcessIsRefusedUntilThatOneEnds) {
  const fs::path out = dir_ / "opt";
  test::LockHolder holder(out);
  ASSERT_TRUE(holder.locked());
  const std::string args = "optimize '" + test::config_path("optimize_small.json").string() +
                           "' -o '" + out.string() + "' --set /stop/max_evaluations=2";
  const CommandResult refused = psos(args);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find(out.string() + ": another psos"), std::string::npos) << refused.err;
  EXPECT_FALSE(fs::exists(out / "history.csv"));
  holder.end();
  const CommandResult after = psos(args);
  EXPECT_EQ(after.exit_code, 0) << after.err;
  EXPECT_TRUE(fs::exists(out / "history.csv"));
}

// A second `psos sweep --resume` into the folder of a sweep that still
// runs is refused (today both would write sweep.csv); after the first ends it resumes.
TEST_F(Cli, SweepResumeIsRefusedWhileAnotherSweepRunsInTheFolderAndResumesAfterIt) {
  const fs::path out = dir_ / "sweep", log = dir_ / "first.log";
  const std::string spec = test::config_path("paper/fig4_speed.json").string();
  const pid_t first = ::fork();
  if (first == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(fd, 1);
    ::dup2(fd, 2);
    ::execl(PSOS_EXE, PSOS_EXE, "sweep", spec.c_str(), "-o", out.c_str(), "--jobs", "1",
            "--set", "/set={\"/output/isomme\": false}", static_cast<char*>(nullptr));
    ::_exit(127);
  }
  // The first holds the lock once its process id is in the lock file.
  const std::string holder = std::to_string(first) + "\n";
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::seconds(120);
  while (read_text(out / kOutputLockFile) != holder && std::chrono::steady_clock::now() < deadline)
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  ASSERT_EQ(read_text(out / kOutputLockFile), holder) << read_text(log);
  const std::string args = "sweep '" + spec + "' -o '" + out.string() + "' --resume" +
                           " --set '/set={\"/output/isomme\": false}'";
  const CommandResult refused = psos(args);
  EXPECT_EQ(refused.exit_code, 2) << refused.err;
  EXPECT_NE(refused.err.find(out.string() + ": another psos (process " + std::to_string(first)),
            std::string::npos)
      << refused.err;
  int status = 0;
  ASSERT_EQ(::waitpid(first, &status, 0), first);
  ASSERT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << read_text(log);
  const std::string rows = read_text(out / "sweep.csv");
  const CommandResult resumed = psos(args);
  EXPECT_EQ(resumed.exit_code, 0) << resumed.err;
  EXPECT_EQ(read_text(out / "sweep.csv"), rows) << "the resumed sweep had nothing left to run";
}

TEST_F(Cli, SimulateIntoAFullFolderExitsTwoNamingItAndLeavesNothing) {
  test::ScratchMount full("psos_test_cli_full", "64k");
  if (!full.mounted()) GTEST_SKIP() << "mounting a 64 KiB tmpfs needs root";
  const fs::path out = full.dir() / "out";
  const CommandResult r =
      psos("simulate " + standard_case() + " -o '" + out.string() + "'");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(out.string() + ": cannot write"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("No space left on device"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(out)) << "a failed run left its new folder behind";
}

TEST_F(Cli, SimulateIntoAReadOnlyFolderExitsTwoNamingIt) {
  test::ScratchMount ro("psos_test_cli_ro", "64k", /*read_only=*/true);
  if (!ro.mounted()) {
    if (::geteuid() == 0) GTEST_SKIP() << "root, but mounting a read-only tmpfs is not allowed";
    ::chmod(ro.dir().c_str(), 0555);
  }
  const fs::path out = ro.dir() / "out";
  const CommandResult r = psos("simulate " + standard_case() + " -o '" + out.string() + "'" + kShortRun);
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(out.string() + ": cannot create the output folder"), std::string::npos)
      << r.err;
  ::chmod(ro.dir().c_str(), 0755);
}

TEST_F(Cli, RatePrintsOneJsonObjectAndComparesWritesCompareJson) {
  const fs::path run = dir_ / "run";
  ASSERT_EQ(psos("simulate '" + test::config_path("standard_case.json").string() + "' -o '" +
                 run.string() + "'")
                .exit_code,
            0);
  // The run against its own ISO-MME export: every score 1.
  const CommandResult r = psos("rate '" + (run / "isomme").string() + "' '" + run.string() +
                               "' --time t_s --signal head_acc_res_g --test-signal "
                               "13HEAD0000H3ACR0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const json j = json::parse(r.out);
  for (const char* key :
       {"corridor", "phase", "magnitude", "slope", "overall", "grade", "interval"})
    EXPECT_TRUE(j.contains(key)) << key;
  EXPECT_NEAR(j["overall"].get<double>(), 1.0, 1e-6);
  const fs::path out = dir_ / "cmp";
  const CommandResult c = psos("compare '" + run.string() + "' '" + run.string() + "' -o '" +
                               out.string() + "'");
  ASSERT_EQ(c.exit_code, 0) << c.err;
  const json doc = json::parse(read_text(out / "compare.json"));
  EXPECT_GE(doc["summary"]["rated"].get<int>(), 5);
  EXPECT_NEAR(doc["summary"]["mean_overall"].get<double>(), 1.0, 1e-6);
  EXPECT_NE(c.out.find("compare.json"), std::string::npos) << c.out;
  // The vehicle channel of the run gets the pulse severity from `psos criteria`.
  const CommandResult p = psos("criteria '" + (run / "timeseries.csv").string() +
                               "' --time t_s --signal vehicle_acc_x_mps2 --unit m/s2");
  ASSERT_EQ(p.exit_code, 0) << p.err;
  EXPECT_NEAR(json::parse(p.out)["pulse"]["delta_v_mps"].get<double>(), 13.4, 0.01);
}

TEST_F(Cli, RateOfAMissingChannelExitsTwoNamingFileAndChannel) {
  const fs::path csv = dir_ / "a.csv";
  std::ofstream(csv) << "t_s,F_N\n0,1\n0.001,2\n";
  const CommandResult r = psos("rate '" + csv.string() + "' '" + csv.string() +
                               "' --signal nosuch_N");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find(csv.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("nosuch_N"), std::string::npos) << r.err;
}

}  // namespace
}  // namespace psos
