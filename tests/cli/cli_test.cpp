// The command line as a user runs it: exit codes, report, JSON schema, bad usage.
#include <fmt/format.h>
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <tuple>

#include "leverarm/io/write_file.hpp"
#include "leverarm/io/write_project.hpp"
#include "support/synthetic_network.hpp"

namespace {

namespace fs = std::filesystem;
// A path as one shell word, whatever it holds: single-quoted, with each ' written as '\''.
std::string shell_word(std::string const& path) {
  std::string out = "'";
  for (char c : path) out += c == '\'' ? std::string("'\\''") : std::string(1, c);
  return out + "'";
}

std::string const kBinary = shell_word(LEVERARM_BINARY);
std::string const kExamples = std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/";

struct CliRun {
  int exit_code;
  std::string out;  // standard output
  std::string err;  // standard error
};

fs::path scratch() {
  fs::path dir = fs::temp_directory_path() / ("leverarm-cli-" + std::to_string(::getpid()));
  fs::create_directories(dir);
  return dir;
}

std::string slurp(fs::path const& p) {
  std::ifstream in(p);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

CliRun run(std::string const& args) {
  fs::path const out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  std::string const command = kBinary + " " + args + " >" + shell_word(out) + " 2>" + shell_word(err);
  int const status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

fs::path write(std::string const& name, std::string const& text) {
  fs::path p = scratch() / name;
  std::ofstream(p) << text;
  return p;
}

TEST(Cli, HtmlReportNamesItsInputByHashAndIsWrittenOnlyOnSuccess) {
  fs::path const page = scratch() / "report.html";
  fs::remove(page);
  std::string const input = std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml";
  CliRun const r = run("solve " + input + " --report " + page.string() + " -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  std::string const html = slurp(page);
  EXPECT_EQ(html.rfind("<!DOCTYPE html>", 0), 0u);
  // The SHA-256 as coreutils computes it.
  std::string const hash_file = (scratch() / "sha.txt").string();
  ASSERT_EQ(std::system(("sha256sum " + shell_word(input) + " > " + shell_word(hash_file)).c_str()), 0);
  std::string const sha = slurp(hash_file).substr(0, 64);
  EXPECT_NE(html.find(sha), std::string::npos) << sha;
  EXPECT_EQ(html.find("<script"), std::string::npos);
  // Bad input: exit 2 and no page.
  fs::remove(page);
  fs::path const bad = write("bad.yaml", "format: leverarm/1\nangle_unit: gon\nmarkers: {A: [0, 0]}\n");
  CliRun const b = run("solve " + bad.string() + " --report " + page.string());
  EXPECT_EQ(b.exit_code, 2);
  EXPECT_FALSE(fs::exists(page));
  // A folder gets a file name suggestion that fits.
  CliRun const d = run("solve " + input + " --report " + scratch().string());
  EXPECT_EQ(d.exit_code, 2);
  EXPECT_NE(d.err.find("report.html"), std::string::npos) << d.err;
}

TEST(Cli, SolvesBothPaperExamples) {
  for (std::string file : {"corrected.yaml", "as_printed.yaml"}) {
    CliRun const r = run("solve " + kExamples + file);
    EXPECT_EQ(r.exit_code, 1) << file << " (the global test fails on the paper's data)\n" << r.err;
    EXPECT_NE(r.out.find("LEVER ARMS in the IMU frame"), std::string::npos);
    EXPECT_NE(r.out.find("GNSS"), std::string::npos);
    EXPECT_NE(r.out.find("RESIDUALS"), std::string::npos);
  }
}

TEST(Cli, EveryExampleSolves) {
  int count = 0;
  for (auto const& entry : fs::recursive_directory_iterator(std::string(LEVERARM_SOURCE_DIR) + "/examples")) {
    if (entry.path().extension() != ".yaml") continue;
    if (entry.path().parent_path().filename() == "import") continue;  // BASE files: no stations
    if (entry.path().parent_path().filename() == "plan") continue;    // plans: no observations
    ++count;
    fs::path const json_path = scratch() / "example.json";
    CliRun const r = run("solve " + entry.path().string() + " --json " + json_path.string());
    EXPECT_TRUE(r.exit_code == 0 || r.exit_code == 1) << entry.path() << " exited " << r.exit_code << "\n"
                                                      << r.err;
    nlohmann::json const j = nlohmann::json::parse(slurp(json_path));
    EXPECT_TRUE(j["converged"].get<bool>()) << entry.path();
    EXPECT_FALSE(j["sensors"].empty()) << entry.path();
  }
  EXPECT_GE(count, 4);
}

// `plan --suggest`: the ranking in text, JSON and HTML; the plan shown is the file's stations'.
TEST(Cli, PlanSuggestRanksTheCandidatesEverywhere) {
  fs::path const json_path = scratch() / "suggest.json", page = scratch() / "suggest.html";
  CliRun const r =
      run("plan " + std::string(LEVERARM_SOURCE_DIR) + "/examples/plan/car_suggest.yaml --suggest --json " +
          json_path.string() + " --report " + page.string());
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("SUGGESTED SET-UPS (16 candidates"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("WHAT WOULD HELP at "), std::string::npos);
  EXPECT_NE(r.out.find("the file's own stations: worst sd"), std::string::npos);
  nlohmann::json const j = nlohmann::json::parse(slurp(json_path));
  EXPECT_EQ(j["mode"], "plan");
  ASSERT_TRUE(j.contains("suggest"));
  EXPECT_EQ(j["suggest"]["candidates"].size(), 16U);
  ASSERT_FALSE(j["suggest"]["ranking"].empty());
  EXPECT_TRUE(j["suggest"]["file_stations"]["usable"].get<bool>());
  EXPECT_EQ(j["suggest"]["gains"].size(), 3U);
  std::string const html = slurp(page);
  EXPECT_NE(html.find("Where to set up (candidates)"), std::string::npos);
  EXPECT_NE(html.find(j["suggest"]["ranking"][0].get<std::string>() + " (1)"), std::string::npos);
  // The table shows the best 15 of the 16 and says so (issue 26, item 19).
  EXPECT_NE(html.find("The best 15 of 16 ranked candidates"), std::string::npos);
  // Without stations the plan shown is the best candidate's.
  fs::path const alone = scratch() / "alone.yaml";
  std::string text = slurp(std::string(LEVERARM_SOURCE_DIR) + "/examples/plan/car_suggest.yaml");
  text.erase(text.find("stations:"), text.find("candidates:") - text.find("stations:"));
  std::ofstream(alone) << text;
  CliRun const a = run("plan " + alone.string() + " --suggest");
  ASSERT_EQ(a.exit_code, 0) << a.err;
  EXPECT_NE(a.out.find("STATIONS (marker frame)\n  " + j["suggest"]["ranking"][0].get<std::string>()),
            std::string::npos)
      << a.out;
}

TEST(Cli, JsonHasTheSchemaKeys) {
  fs::path const json_path = scratch() / "result.json";
  CliRun const r = run("solve " + kExamples + "corrected.yaml --json " + json_path.string());
  ASSERT_EQ(r.exit_code, 1) << r.err;
  nlohmann::json const j = nlohmann::json::parse(slurp(json_path));
  EXPECT_EQ(j["format"], "leverarm-result/1");
  for (char const* key : {"converged", "iterations", "observations", "unknowns", "dof", "sigma0",
                          "global_test", "points", "stations", "sensors", "residuals"}) {
    EXPECT_TRUE(j.contains(key)) << key;
  }
  EXPECT_EQ(j["observations"], 57);
  EXPECT_EQ(j["unknowns"], 7);
  EXPECT_EQ(j["dof"], 50);
  for (char const* key : {"statistic", "lower", "upper", "passed"})
    EXPECT_TRUE(j["global_test"].contains(key)) << key;
  for (char const* key : {"xyz", "sd", "sd_apriori", "cov"})
    EXPECT_TRUE(j["points"]["Reflector"].contains(key)) << key;
  for (char const* key : {"xyz", "sd", "orientation", "orientation_sd"}) {
    EXPECT_TRUE(j["stations"]["Standing"].contains(key)) << key;
  }
  for (char const* key : {"lever_arm", "sd", "cov", "mdb_effect"})
    EXPECT_TRUE(j["sensors"]["GNSS"].contains(key)) << key;
  ASSERT_EQ(j["residuals"].size(), 57u);
  for (char const* key :
       {"station", "target", "kind", "observed", "residual", "redundancy", "w", "tau", "mdb", "outlier"}) {
    EXPECT_TRUE(j["residuals"][0].contains(key)) << key;
  }
  EXPECT_EQ(j["residuals"][0]["kind"], "distance");
  EXPECT_EQ(j["residuals"][1]["kind"], "direction");
  EXPECT_DOUBLE_EQ(j["residuals"][1]["observed"].get<double>(), 89.336667);  // angle_unit, as read
  EXPECT_EQ(j["sensors"]["GNSS"]["cov"].size(), 3u);
}

// The residual rows are formed as text of their own (result_json.cpp, FlatObject): a name with
// a quote, a backslash and a non-ASCII letter is escaped as RapidJSON escapes it elsewhere.
TEST(Cli, JsonRowsEscapeNamesAsTheRestOfTheJson) {
  std::string text = slurp(std::string(LEVERARM_SOURCE_DIR) + "/examples/aircraft_free_tilt.yaml");
  std::size_t const at = text.find("  - name: TS1\n");
  ASSERT_NE(at, std::string::npos);
  std::string const name = "T\"S\\1\xC3\xA9";          // T"S\1é
  text.replace(at, 14, "  - name: '" + name + "'\n");  // single-quoted: as written
  fs::path const input = write("escaped.yaml", text);
  fs::path const json_path = scratch() / "escaped.json";
  CliRun const r = run("solve " + input.string() + " --json " + json_path.string() + " -q");
  ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
  std::string const raw = slurp(json_path);
  EXPECT_NE(raw.find("\"station\": \"T\\\"S\\\\1\xC3\xA9\""), std::string::npos);
  nlohmann::json const j = nlohmann::json::parse(raw);
  EXPECT_TRUE(j["stations"].contains(name));
  EXPECT_EQ(j["residuals"][0]["station"], name);
}

TEST(Cli, JsonToStandardOutputIsOnlyJson) {
  CliRun const r = run("solve " + kExamples + "corrected.yaml --json -");
  EXPECT_EQ(r.exit_code, 1);
  nlohmann::json const j = nlohmann::json::parse(r.out);  // throws if anything else is mixed in
  EXPECT_EQ(j["format"], "leverarm-result/1");
  EXPECT_NE(r.err.find("LEVER ARMS"), std::string::npos);  // the report moved to standard error
}

TEST(Cli, BadUsageExitsTwo) {
  EXPECT_EQ(run("").exit_code, 2);
  EXPECT_EQ(run("solve").exit_code, 2);
  EXPECT_EQ(run("solve /nonexistent/project.yaml").exit_code, 2);
  EXPECT_EQ(run("solve " + kExamples + "corrected.yaml --no-such-option").exit_code, 2);
  EXPECT_EQ(run("solve " + kExamples + "corrected.yaml --estimator median").exit_code, 2);
  EXPECT_EQ(run("frobnicate").exit_code, 2);
  CliRun const v = run("--version");
  EXPECT_EQ(v.exit_code, 0);
  EXPECT_NE(v.out.find("leverarm "), std::string::npos);
}

TEST(Cli, BadFileExitsTwoNamingLineAndWritesNothing) {
  std::string text = slurp(kExamples + "corrected.yaml");
  text.replace(text.find("  L-7:"), 6, "  L-7x:");  // an observation now names an unknown point
  fs::path const input = write("bad.yaml", text);
  fs::path const json_path = scratch() / "must-not-exist.json";
  fs::remove(json_path);
  CliRun const r = run("solve " + input.string() + " --json " + json_path.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.yaml:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("unknown point 'L-7'; did you mean 'L-7x'?"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(json_path));
  EXPECT_TRUE(r.out.empty());
}

TEST(Cli, UndeterminedGeometryExitsThreeNamingIt) {
  std::string text = slurp(kExamples + "corrected.yaml");
  text.replace(text.find("[Reflector, 10.866,"), 19, "[Reflector, ~,");
  text.replace(text.find("90.023056, 87.895000]"), 21, "90.023056, ~]");
  fs::path const input = write("undetermined.yaml", text);
  CliRun const r = run("solve " + input.string());
  EXPECT_EQ(r.exit_code, 3) << r.out << r.err;
  EXPECT_NE(r.out.find("point Reflector"), std::string::npos) << r.out;
}

// --- Files (issue 8): no output ever replaces an input, a link or a device; inputs are files.

// Runs with a shell prefix (e.g. "ulimit -f 1;"), standard input from `input` when given.
CliRun run_with(std::string const& prefix, std::string const& args, std::string const& input = "") {
  fs::path const out = scratch() / "stdout.txt", err = scratch() / "stderr.txt";
  std::string const command = "(" + prefix + " " + kBinary + " " + args +
                              (input.empty() ? "" : " <" + shell_word(input)) + ") >" + shell_word(out) +
                              " 2>" + shell_word(err);
  int const status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

// No temporary file of ours is left in `dir`.
bool no_leftovers(fs::path const& dir) {
  for (auto const& entry : fs::directory_iterator(dir)) {
    if (entry.path().filename().string().rfind(".leverarm-", 0) == 0) return false;
  }
  return true;
}

TEST(Files, JsonOntoTheInputIsRefusedHoweverItIsNamed) {
  std::string const original = slurp(kExamples + "corrected.yaml");
  fs::path const dir = scratch() / "onto-input";
  fs::create_directories(dir);
  fs::path const input = dir / "survey.yaml";
  std::ofstream(input) << original;
  fs::remove(dir / "hard.yaml");
  fs::create_hard_link(input, dir / "hard.yaml");
  fs::remove(dir / "link.json");
  fs::create_symlink("survey.yaml", dir / "link.json");
  for (std::string const& output : {input.string(), (dir / "hard.yaml").string(),
                                    (dir / "link.json").string(), (dir / "." / "survey.yaml").string()}) {
    CliRun const r = run("solve " + input.string() + " --json " + output + " -q");
    EXPECT_EQ(r.exit_code, 2) << output << r.err;
    EXPECT_NE(r.err.find(output + ""), std::string::npos) << r.err;
    EXPECT_NE(r.err.find("is the input file"), std::string::npos) << r.err;
    EXPECT_EQ(slurp(input), original) << output;
  }
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  // Standard input is an input too.
  CliRun const r = run_with("", "solve - --json " + input.string() + " -q", input.string());
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(slurp(input), original);
  EXPECT_TRUE(no_leftovers(dir));
}

TEST(Files, JsonThroughASymlinkWritesItsTargetAndKeepsTheLink) {
  fs::path const dir = scratch() / "symlink";
  fs::create_directories(dir);
  fs::remove(dir / "result.json");
  fs::remove(dir / "latest.json");
  fs::create_symlink("result.json", dir / "latest.json");
  CliRun const r =
      run("solve " + kExamples + "corrected.yaml --json " + (dir / "latest.json").string() + " -q");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(fs::is_symlink(dir / "latest.json"));
  EXPECT_EQ(nlohmann::json::parse(slurp(dir / "result.json"))["format"], "leverarm-result/1");
}

TEST(Files, DevicesAreWrittenAsStreamsAndAFullOneIsReported) {
  fs::path const dir = scratch() / "devices";
  fs::create_directories(dir);
  fs::path const null = dir / "null", full = dir / "full";
  fs::remove(null);
  fs::remove(full);
  if (::mknod(null.c_str(), S_IFCHR | 0666, makedev(1, 3)) != 0 ||
      ::mknod(full.c_str(), S_IFCHR | 0666, makedev(1, 7)) != 0)
    GTEST_SKIP() << "cannot create device nodes here (not root)";
  CliRun const ok = run("solve " + kExamples + "corrected.yaml --json " + null.string() + " -q");
  EXPECT_EQ(ok.exit_code, 1) << ok.err;
  CliRun const no_space = run("solve " + kExamples + "corrected.yaml --json " + full.string() + " -q");
  EXPECT_EQ(no_space.exit_code, 2);
  EXPECT_NE(no_space.err.find(full.string() + ": writing failed: No space left on device"), std::string::npos)
      << no_space.err;
  struct stat st {};
  ASSERT_EQ(::stat(null.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  ASSERT_EQ(::stat(full.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode));
  // The report onto a full standard output is an error too.
  CliRun const stdout_full = run_with("", "solve " + kExamples + "corrected.yaml >" + full.string());
  EXPECT_EQ(stdout_full.exit_code, 2) << stdout_full.err;
}

TEST(Files, AFailedWriteLeavesTheOldFileAndNoTemporaryFile) {
  fs::path const dir = scratch() / "limit";
  fs::create_directories(dir);
  fs::path const target = dir / "result.json";
  std::ofstream(target) << "old";
  // A file-size limit of 1 block stops the write part-way, as a full disk would.
  CliRun const r =
      run_with("ulimit -f 1;", "solve " + kExamples + "corrected.yaml --json " + target.string() + " -q");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find(target.string() + ": writing failed"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("the file was not changed"), std::string::npos) << r.err;
  EXPECT_EQ(slurp(target), "old");
  EXPECT_TRUE(no_leftovers(dir));
}

// The JSON is written as it is formed (OutputFile::write with a producer): when forming it fails
// part-way, after pieces were written, the old file stays and no temporary file is left.
TEST(Files, AProducerThatFailsLeavesTheOldFileAndNoTemporaryFile) {
  fs::path const dir = scratch() / "producer";
  fs::create_directories(dir);
  fs::path const target = dir / "result.json";
  std::ofstream(target) << "old";
  auto const out = leverarm::io::OutputFile::check(target.string(), {});
  EXPECT_THROW(out.write([](std::function<void(std::string_view)> const& sink) {
    sink(std::string(1 << 17, 'x'));
    throw std::bad_alloc();
  }),
               std::bad_alloc);
  EXPECT_EQ(slurp(target), "old");
  EXPECT_TRUE(no_leftovers(dir));
  out.write([](std::function<void(std::string_view)> const& sink) {
    sink("new ");
    sink("text\n");
  });
  EXPECT_EQ(slurp(target), "new text\n");
  EXPECT_TRUE(no_leftovers(dir));
}

TEST(Files, ALongOutputNameIsWritten) {
  fs::path const dir = scratch() / "long";
  fs::create_directories(dir);
  fs::path const target = dir / (std::string(245, 'a') + ".json");  // 250 characters, NAME_MAX is 255
  CliRun const r = run("solve " + kExamples + "corrected.yaml --json " + target.string() + " -q");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_TRUE(fs::exists(target));
  EXPECT_TRUE(no_leftovers(dir));
}

TEST(Files, OnlyRegularFilesOrStandardInputAreRead) {
  fs::path const dir = scratch() / "inputs";
  fs::create_directories(dir);
  fs::path const fifo = dir / "fifo";
  fs::remove(fifo);
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0600), 0);
  for (auto const& [path, words] :
       {std::pair<std::string, std::string>{"/dev/zero", "/dev/zero: is a character device"},
        {fifo.string(), "is a FIFO"},
        {dir.string(), "is a folder"},
        {(dir / "missing.yaml").string(), "missing.yaml: cannot open it: no such file"}}) {
    CliRun const r = run("solve " + path + " -q");
    EXPECT_EQ(r.exit_code, 2) << path;
    EXPECT_NE(r.err.find(words), std::string::npos) << r.err;
  }
  // Larger than the cap (a sparse file: no disk is used).
  fs::path const huge = dir / "huge.yaml";
  { std::ofstream(huge) << "format: leverarm/1\n"; }
  fs::resize_file(huge, (std::uintmax_t{65} << 20));
  CliRun const big = run("solve " + huge.string() + " -q");
  EXPECT_EQ(big.exit_code, 2);
  EXPECT_NE(big.err.find("more than a project file may have (64 MiB"), std::string::npos) << big.err;
  // Standard input, stated as "-".
  CliRun const piped = run_with("", "solve - -q --json -", kExamples + "corrected.yaml");
  EXPECT_EQ(piped.exit_code, 1) << piped.err;
  EXPECT_EQ(nlohmann::json::parse(piped.out)["format"], "leverarm-result/1");
}

TEST(Files, TextIsUtf8AtFileLineColumn) {
  std::string const original = slurp(kExamples + "corrected.yaml");
  std::string const title = "title: ";
  std::size_t const at = original.find(title);
  ASSERT_NE(at, std::string::npos);
  int const line =
      1 + static_cast<int>(std::count(original.begin(), original.begin() + static_cast<long>(at), '\n'));
  std::string latin1 = original;
  latin1.insert(at + title.size(), "caf\xE9 ");
  CliRun const r = run("solve " + write("latin1.yaml", latin1).string() + " -q");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("latin1.yaml:" + std::to_string(line) + ":11: byte 0xE9 is not UTF-8"),
            std::string::npos)
      << r.err;
  std::string nul = original;
  nul.insert(at + title.size(), std::string("a\0b", 3));
  CliRun const n = run("solve " + write("nul.yaml", nul).string() + " -q");
  EXPECT_EQ(n.exit_code, 2);
  EXPECT_NE(n.err.find("nul.yaml:" + std::to_string(line) + ":9: a control character (U+0000)"),
            std::string::npos)
      << n.err;
  CliRun const bom = run("solve " + write("bom.yaml", "\xEF\xBB\xBF" + original).string() + " -q");
  EXPECT_EQ(bom.exit_code, 1) << bom.err;
}

// Issue 8: the same input gives byte-identical JSON and reports, run after run and for any BLAS
// thread count (50 stations: a reduced system of 200, factorized by LAPACK with threads).
TEST(Determinism, SameInputSameBytesForAnyThreadCount) {
  leverarm::test::NetworkSize size;
  size.stations = 50;
  size.fixed = 60;
  size.unknown = 15;
  size.k = 12;
  size.m = 6;
  size.side_m = 80.0;
  fs::path const input = write(
      "determinism.yaml",
      leverarm::io::write_project(leverarm::test::make_synthetic_network(size), leverarm::AngleUnit::gon));
  std::string first_json, first_report;
  for (std::string const threads : {"", "OPENBLAS_NUM_THREADS=1", "OPENBLAS_NUM_THREADS=2", ""}) {
    fs::path const json = scratch() / "determinism.json";
    CliRun const r = run_with(threads, "solve " + input.string() + " --json " + json.string());
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
    if (first_json.empty()) {
      first_json = slurp(json);
      first_report = r.out;
      continue;
    }
    // Not EXPECT_EQ: gtest's diff of two multi-megabyte strings needs memory quadratic in them.
    auto const first_difference = [](std::string const& a, std::string const& b) {
      return std::mismatch(a.begin(), a.end(), b.begin(), b.end()).first - a.begin();
    };
    std::string const json_text = slurp(json);
    EXPECT_TRUE(json_text == first_json) << threads << ": the JSON differs from the first run's at byte "
                                         << first_difference(json_text, first_json);
    EXPECT_TRUE(r.out == first_report) << threads << ": the report differs from the first run's at byte "
                                       << first_difference(r.out, first_report);
  }
}

// Every input that once crashed, hung or misled (found by hand or by scripts/fuzz.sh) keeps its
// expected exit code: tests/regress/YYYY-MM-DD-what.exitN.yaml.
TEST(Regress, EveryRecordedInputGivesItsExitCode) {
  int count = 0;
  for (auto const& entry : fs::directory_iterator(std::string(LEVERARM_SOURCE_DIR) + "/tests/regress")) {
    std::string const name = entry.path().filename().string();
    auto const at = name.rfind(".exit");
    if (at == std::string::npos) continue;
    int const expected = std::stoi(name.substr(at + 5));
    CliRun const r = run("solve " + entry.path().string() + " -q");
    EXPECT_EQ(r.exit_code, expected) << name << ":\n" << r.err;
    EXPECT_EQ(r.err.find("internal error"), std::string::npos) << name << ":\n" << r.err;
    ++count;
  }
  EXPECT_GE(count, 1);
}

// The files a project names (ANTEX) are inputs too: no output may replace them, whatever the
// command; and `atx: "-"` is no file name inside a project.
TEST(Files, NoOutputReplacesAnAntexFileTheProjectReads) {
  fs::path const dir = scratch() / "onto-antex";
  fs::create_directories(dir / "antennas");
  std::string const atx = slurp(std::string(LEVERARM_SOURCE_DIR) + "/examples/antennas/leverarm_demo.atx");
  std::ofstream(dir / "antennas" / "leverarm_demo.atx") << atx;
  std::string const project = slurp(std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml");
  std::ofstream(dir / "van.yaml") << project;
  std::string const van = (dir / "van.yaml").string(),
                    target = (dir / "antennas" / "leverarm_demo.atx").string();
  for (std::string const& command :
       {"solve " + van + " --json " + target + " -q", "solve " + van + " --report " + target + " -q",
        "simulate " + van + " --trials 2 --seed 1 --json " + target + " -q",
        "import gsi " + std::string(LEVERARM_SOURCE_DIR) + "/examples/import/TS1.gsi --into " + van + " -o " +
            target}) {
    CliRun const r = run(command);
    EXPECT_EQ(r.exit_code, 2) << command << "\n" << r.err;
    EXPECT_NE(r.err.find("is an input (an ANTEX file"), std::string::npos) << command << "\n" << r.err;
    EXPECT_EQ(slurp(target), atx) << command;
  }
  std::string dash = project;
  dash.replace(dash.find("atx: antennas/leverarm_demo.atx"), 31, "atx: \"-\"");
  std::ofstream(dir / "dash.yaml") << dash;
  CliRun const r = run("solve " + (dir / "dash.yaml").string() + " -q < /dev/null");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("atx: '-' is not a file name here"), std::string::npos) << r.err;
}

// simulate: a seed is whole or refused (-1 and 2^64 were taken as 2^64 − 1, and the JSON said
// -1); `--json -q` is no file name (issue 26, item 13).
TEST(Files, SimulateSeedsAndOutputNames) {
  std::string const van = std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml";
  for (std::string const seed : {"-1", "18446744073709551616", "1.5", "x"}) {
    CliRun const r = run("simulate " + van + " --trials 2 --seed " + seed + " -q");
    EXPECT_EQ(r.exit_code, 2) << seed << "\n" << r.err;
    EXPECT_NE(r.err.find("a seed is a whole number from 0 to 18446744073709551615"), std::string::npos)
        << r.err;
  }
  CliRun const top = run("simulate " + van + " --trials 2 --seed 18446744073709551615 --json - -q");
  EXPECT_EQ(top.exit_code, 0) << top.err;
  EXPECT_NE(top.out.find("\"seed\": 18446744073709551615,"), std::string::npos) << top.out;
  fs::path const dir = scratch() / "simulate-args";
  fs::create_directories(dir);
  CliRun const option =
      run_with("cd " + dir.string() + " &&", "simulate " + van + " --trials 2 --seed 1 --json -q");
  EXPECT_EQ(option.exit_code, 2);
  EXPECT_NE(option.err.find("--json -q: a file name that starts with '-' looks like an option"),
            std::string::npos)
      << option.err;
  EXPECT_FALSE(fs::exists(dir / "-q"));
}

// Two outputs onto one file are a usage error; a failed second output leaves the first unwritten
// (issue 26, item 7).
TEST(Files, TwoOutputsAreCommittedTogetherOrNotAtAll) {
  fs::path const dir = scratch() / "two-outputs";
  fs::create_directories(dir);
  std::string const van = std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml";
  fs::path const out = dir / "x.out";
  CliRun r = run("solve " + van + " --json " + out.string() + " --report " + out.string() + " -q");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("are one file: each output needs its own"), std::string::npos) << r.err;
  // Not there yet, and named two ways: still one file.
  for (std::string const& other :
       std::vector<std::string>{"./y.out", "sub/../y.out", (dir / "y.out").string()}) {
    fs::create_directories(dir / "sub");
    r = run_with("cd " + dir.string() + " &&", "solve " + van + " --json y.out --report " + other + " -q");
    EXPECT_EQ(r.exit_code, 2) << other << ": " << r.err;
    EXPECT_FALSE(fs::exists(dir / "y.out")) << other;
  }
  std::ofstream(out) << "kept";
  fs::create_symlink(out, dir / "link.out");
  r = run("simulate " + van + " --trials 2 --seed 1 --json " + out.string() + " --report " +
          (dir / "link.out").string() + " -q");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_EQ(slurp(out.string()), "kept");
  fs::path const json = dir / "a.json";
  r = run("solve " + van + " --json " + json.string() + " --report /dev/full -q");
  EXPECT_EQ(r.exit_code, 2) << r.err;
  EXPECT_NE(r.err.find("/dev/full: writing failed"), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(json)) << "the JSON was written although the report failed";
  for (auto const& entry : fs::directory_iterator(dir))
    EXPECT_EQ(entry.path().filename().string().find(".leverarm-"), std::string::npos) << entry.path();
  r = run("solve " + van + " --json /dev/null --report /dev/null -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
}

// -q leaves out the report and the notes, never the verdict (issue 26, item 19).
TEST(Files, QuietKeepsTheVerdict) {
  CliRun r = run("solve " + kExamples + "corrected.yaml -q");
  EXPECT_EQ(r.exit_code, 1);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("leverarm: done, but the global test or an outlier test failed (exit 1)"),
            std::string::npos)
      << r.err;
  std::string const van = std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml";
  r = run("export " + van + " --to novatel -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err.find("note:"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("warning: ODO"), std::string::npos) << r.err;
  r = run("import gsi " + std::string(LEVERARM_SOURCE_DIR) + "/examples/import/TS1.gsi --into " +
          std::string(LEVERARM_SOURCE_DIR) + "/examples/import/van_base.yaml -q");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_TRUE(r.err.empty()) << r.err;
  EXPECT_NE(r.out.find("format: leverarm/1"), std::string::npos);
}

// /dev/stdout on a pipe is standard output, written to its descriptor as `-` is (issue 26, item 14).
TEST(Files, DevStdoutOnAPipeIsStandardOutput) {
  CliRun const r = run("solve " + kExamples + "corrected.yaml --json /dev/stdout");
  EXPECT_EQ(r.exit_code, 1) << r.err;
  EXPECT_EQ(r.out.rfind("{\n  \"format\": \"leverarm-result/1\"", 0), 0U) << r.out.substr(0, 200);
  EXPECT_NE(r.err.find("SUMMARY"), std::string::npos) << "the report goes to standard error then";
}

TEST(Files, AnOptionOrNothingAfterJsonIsNotAFileName) {
  fs::path const dir = scratch() / "json-args";
  fs::create_directories(dir);
  CliRun const option =
      run_with("cd " + dir.string() + " &&", "solve " + kExamples + "corrected.yaml --json -q");
  EXPECT_EQ(option.exit_code, 2);
  EXPECT_NE(option.err.find("--json -q: a file name that starts with '-' looks like an option"),
            std::string::npos)
      << option.err;
  EXPECT_FALSE(fs::exists(dir / "-q"));
  CliRun const empty = run("solve " + kExamples + "corrected.yaml --json '' -q");
  EXPECT_EQ(empty.exit_code, 2);
  EXPECT_NE(empty.err.find("an empty output file name"), std::string::npos) << empty.err;
}
}  // namespace

// --- Import and export (issue 9): the whole path from a raw file to an INS command.

std::string const kImport = std::string(LEVERARM_SOURCE_DIR) + "/examples/import/";

TEST(Import, TwoGsiSetupsAndABaseBecomeAProjectThatSolvesAndExports) {
  fs::path const project = scratch() / "imported_van.yaml";
  CliRun const imp = run("import gsi " + kImport + "TS1.gsi " + kImport + "TS2.gsi --into " + kImport +
                         "van_base.yaml -o " + project.string());
  ASSERT_EQ(imp.exit_code, 0) << imp.err;
  EXPECT_NE(imp.err.find("imported 2 stations with 30 pointings"), std::string::npos) << imp.err;
  EXPECT_NE(imp.err.find("-17.5 mm"), std::string::npos) << "the prism constant TS2.gsi records\n" << imp.err;
  EXPECT_TRUE(imp.out.empty());
  // Solves to the hand-written survey's lever arms: the same observations, but without TS2's own
  // 2" instrument and one row's sigma, which a GSI file does not carry; 0.3 mm is about two of
  // their sds.
  fs::path const json = scratch() / "imported_van.json", json_ref = scratch() / "van.json";
  CliRun const solved = run("solve " + project.string() + " --json " + json.string() + " -q");
  ASSERT_TRUE(solved.exit_code == 0 || solved.exit_code == 1) << solved.err;
  ASSERT_EQ(run("solve " + std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml --json " +
                json_ref.string() + " -q")
                .exit_code,
            0);
  nlohmann::json const a = nlohmann::json::parse(slurp(json)), b = nlohmann::json::parse(slurp(json_ref));
  for (std::string const name : {"GNSS1", "GNSS2", "ODO"}) {
    for (std::size_t k = 0; k < 3; ++k) {
      EXPECT_NEAR(a["sensors"][name]["lever_arm"][k].get<double>(),
                  b["sensors"][name]["lever_arm"][k].get<double>(), 3e-4)
          << name;
    }
  }
  // The three exports the issue names, for the two-antenna van with its ANTEX phase centres.
  CliRun const novatel = run("export " + project.string() + " --to novatel");
  EXPECT_EQ(novatel.exit_code, 0) << novatel.err;
  // Two antennas and the mounting (RBV); the odometer is warned about, the frame and origin noted.
  EXPECT_EQ(std::count(novatel.out.begin(), novatel.out.end(), '\n'), 3) << novatel.out;
  EXPECT_EQ(novatel.out.rfind("SETINSTRANSLATION ANT1 ", 0), 0U) << novatel.out;
  EXPECT_NE(novatel.out.find("\nSETINSROTATION RBV "), std::string::npos) << novatel.out;
  EXPECT_NE(novatel.err.find("warning: ODO (odometer) is not written"), std::string::npos) << novatel.err;
  EXPECT_NE(novatel.err.find("note: vehicle frame: the marker frame's axes"), std::string::npos)
      << novatel.err;
  EXPECT_NE(novatel.err.find("note: origin: SPAN measures from the IMU's centre of navigation"),
            std::string::npos);
  // Bad options: exit 2, nothing printed.
  CliRun const bad_floor = run("export " + project.string() + " --to novatel --sd-floor-mm 5000");
  EXPECT_EQ(bad_floor.exit_code, 2) << bad_floor.err;
  EXPECT_NE(bad_floor.err.find("--sd-floor-mm 5000 is not in [0, 1000] mm"), std::string::npos)
      << bad_floor.err;
  EXPECT_TRUE(bad_floor.out.empty());
  CliRun const floor = run("export " + project.string() + " --to novatel --sd-floor-mm 3");
  EXPECT_NE(floor.out.find(" 0.0030 0.0030 0.0030 IMUBODY"), std::string::npos) << floor.out;
  double const apc_z = a["sensors"]["GNSS1"]["lever_arm_apc"][2].get<double>();
  EXPECT_NE(novatel.out.find(fmt::format(" {:.4f} ", apc_z)), std::string::npos) << novatel.out << apc_z;
  CliRun const tf = run("export " + project.string() + " --to ros-tf");
  EXPECT_EQ(std::count(tf.out.begin(), tf.out.end(), '\n'), 3) << tf.out;
  CliRun const ublox = run("export " + project.string() + " --to ublox");
  EXPECT_EQ(ublox.exit_code, 0);
  EXPECT_NE(ublox.out.find("CFG-SFIMU-IMU2ANT_LA_Z "), std::string::npos) << ublox.out;
  EXPECT_NE(ublox.err.find("whole centimetres"), std::string::npos) << ublox.err;
}

TEST(Import, BadRawFilesAndUsageExitTwo) {
  fs::path const bad =
      write("bad.gsi", "*110001+0000000000000M01 21.322+0000000012345670\n*110002+0000000000000M01 21.3\n");
  CliRun r = run("import gsi " + bad.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("bad.gsi:2:"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  r = run("import dbx " + bad.string());
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("supported: gsi"), std::string::npos) << r.err;
  r = run("import gsi " + kImport + "TS1.gsi -o " + kImport + "TS1.gsi");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("is the input file"), std::string::npos) << r.err;
  // Without BASE the stations are written and the missing markers are pointed out.
  r = run("import gsi " + kImport + "TS1.gsi");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(r.out.find("- name: TS1"), std::string::npos) << r.out;
  EXPECT_NE(r.err.find("no markers yet"), std::string::npos) << r.err;
}

TEST(Export, BadTargetOrNoSolution) {
  CliRun r = run("export " + kExamples + "corrected.yaml --to garmin");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("unknown target 'garmin' (targets: novatel, "), std::string::npos) << r.err;
  r = run("export " + kExamples + "corrected.yaml --to novatell");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("did you mean 'novatel'?"), std::string::npos) << r.err;
  EXPECT_TRUE(r.out.empty());
  std::string text = slurp(kExamples + "corrected.yaml");
  text.replace(text.find("[Reflector, 10.866,"), 19, "[Reflector, ~,");
  text.replace(text.find("90.023056, 87.895000]"), 21, "90.023056, ~]");
  fs::path const input = write("undetermined_export.yaml", text);
  r = run("export " + input.string() + " --to csv");
  EXPECT_EQ(r.exit_code, 3) << r.err;
  EXPECT_TRUE(r.out.empty()) << r.out;
  r = run("export " + kExamples + "corrected.yaml --to novatel");  // sensors without a type
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("type: gnss"), std::string::npos) << r.err;
}

TEST(Import, EveryFormatFromTheCommandLine) {
  std::string const raw = std::string(LEVERARM_SOURCE_DIR) + "/tests/data/raw/";
  for (auto const& [format, file, station] :
       {std::tuple{"csv", "columns.csv", "TS1"}, std::tuple{"landxml", "spec_landxml.xml", "STN1"},
        std::tuple{"jobxml", "spec_jobxml.jxl", "TS1"},
        std::tuple{"gsi", "../../../examples/import/TS1.gsi", "TS1"}}) {
    CliRun const r = run(std::string("import ") + format + " " + raw + file);
    EXPECT_EQ(r.exit_code, 0) << format << "\n" << r.err;
    EXPECT_NE(r.out.find(std::string("- name: ") + station), std::string::npos) << format << "\n" << r.out;
  }
  // An XML file given to a line-based reader names the right importer.
  CliRun const r = run("import gsi " + raw + "spec_landxml.xml");
  EXPECT_EQ(r.exit_code, 2);
  EXPECT_NE(r.err.find("import landxml"), std::string::npos) << r.err;
}

TEST(Export, TargetNamesIgnoreCase) {
  CliRun const r =
      run("export " + std::string(LEVERARM_SOURCE_DIR) + "/examples/van_two_stations.yaml --to NovAtel");
  EXPECT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.out.rfind("SETINSTRANSLATION ANT1", 0), 0U) << r.out;
}

// FORMAT.md: rows that are not station observations have station and target null and say what
// they are (issue 10: tilt rows were labelled with the first marker's name).
TEST(Cli, TiltAndMarkerRowsSayWhatTheyAre) {
  for (std::string const example : {"van_two_stations.yaml", "aircraft_free_tilt.yaml"}) {
    fs::path const json = scratch() / "rows.json";
    CliRun const r = run("solve " + std::string(LEVERARM_SOURCE_DIR) + "/examples/" + example + " --json " +
                         json.string() + " -q");
    ASSERT_TRUE(r.exit_code == 0 || r.exit_code == 1) << r.err;
    int special = 0;
    nlohmann::json const result = nlohmann::json::parse(slurp(json));
    for (auto const& row : result["residuals"]) {
      std::string const kind = row["kind"];
      if (kind != "tilt" && kind != "coordinate") continue;
      ++special;
      EXPECT_TRUE(row["station"].is_null()) << row;
      EXPECT_TRUE(row["target"].is_null()) << row;
      EXPECT_TRUE(row["axis"].is_string()) << row;
      if (kind == "coordinate") {
        EXPECT_TRUE(row["point"].is_string()) << row;
      }
    }
    EXPECT_GT(special, 0) << example;
  }
}
