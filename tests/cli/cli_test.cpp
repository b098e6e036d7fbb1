// The command line as a user runs it: exit codes, report, JSON schema, bad usage.
#include <gtest/gtest.h>
#include <sys/wait.h>

#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

namespace {

namespace fs = std::filesystem;
std::string const kBinary = LEVERARM_BINARY;
std::string const kExamples = std::string(LEVERARM_SOURCE_DIR) + "/examples/simav2022/";

struct CliRun {
  int exit_code;
  std::string out;  // standard output
  std::string err;  // standard error
};

fs::path scratch() {
  fs::path const dir = fs::temp_directory_path() / ("leverarm-cli-" + std::to_string(::getpid()));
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
  std::string const command = kBinary + " " + args + " >" + out.string() + " 2>" + err.string();
  int const status = std::system(command.c_str());
  return {WIFEXITED(status) ? WEXITSTATUS(status) : -1, slurp(out), slurp(err)};
}

fs::path write(std::string const& name, std::string const& text) {
  fs::path const p = scratch() / name;
  std::ofstream(p) << text;
  return p;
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

}  // namespace
