// The CLI contract: JSON lines, exit codes, errors on stderr that name the file.
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <array>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

#include <unistd.h>

namespace fs = std::filesystem;

namespace {

struct CliRun {
  int status;
  std::string out, err;
};

CliRun run(const std::string& args) {
  // One file per call and process: ctest -j runs the CLI tests side by side.
  static int calls = 0;
  const std::string err_file = ::testing::TempDir() + "/cli_err_" + std::to_string(getpid()) + "_" +
                               std::to_string(calls++) + ".txt";
  const std::string cmd = std::string(GPPC_EXE) + " " + args + " 2>" + err_file;
  FILE* pipe = popen(cmd.c_str(), "r");
  std::string out;
  std::array<char, 4096> buf;
  while (std::fgets(buf.data(), buf.size(), pipe)) out += buf.data();
  const int status = pclose(pipe);
  std::ifstream e(err_file);
  std::stringstream ss;
  ss << e.rdbuf();
  return {WEXITSTATUS(status), out, ss.str()};
}

}  // namespace

TEST(Cli, VersionAndHelp) {
  EXPECT_EQ(run("--version").status, 0);
  const CliRun h = run("--help");
  EXPECT_EQ(h.status, 0);
  EXPECT_NE(h.out.find("detect"), std::string::npos);
  EXPECT_EQ(run("detect").status, 2);          // INPUT is required
  EXPECT_EQ(run("frobnicate").status, 2);
}

TEST(Cli, SimThenDetectPrintsTheContract) {
  const std::string dir = ::testing::TempDir() + "/cli_sim";
  ASSERT_EQ(run("sim --protocol paper16 --count 2 --seed 3 --out " + dir).status, 0);
  const std::string missing = dir + "/missing.pcd";
  const CliRun r = run("detect --png " + dir + "/png " + dir + "/paper16_00000.pcd " + missing + " " +
                    dir + "/paper16_00001.pcd");
  EXPECT_EQ(r.status, 1);  // one bad input
  EXPECT_NE(r.err.find(missing), std::string::npos);
  EXPECT_NE(r.err.find("no such file"), std::string::npos);
  std::istringstream lines(r.out);
  std::string line;
  int n = 0;
  while (std::getline(lines, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_TRUE(j["ground"]["found"].get<bool>());
    EXPECT_NEAR(j["ground"]["offset"].get<double>(), 1.0, 0.03);
    ASSERT_EQ(j["detections"].size(), 1u);
    for (const char* key : {"score", "center", "head", "feet", "length", "width"})
      EXPECT_TRUE(j["detections"][0].contains(key)) << key;
    for (const char* key : {"ground", "project", "grid", "match", "total"})
      EXPECT_TRUE(j["timing_ms"].contains(key)) << key;
    ++n;
  }
  EXPECT_EQ(n, 2);
  EXPECT_TRUE(fs::exists(dir + "/png/paper16_00000.png"));

  const CliRun e = run("eval --gt " + dir);
  EXPECT_EQ(e.status, 0);
  EXPECT_NE(e.out.find("overall"), std::string::npos);
}

TEST(Cli, LoadsTheShippedBankByDefault) {
  // data/templates.txt (or its installed copy) unless the config names another bank.
  const CliRun r = run("config");
  ASSERT_EQ(r.status, 0);
  EXPECT_NE(r.out.find("templates.txt\"  #"), std::string::npos) << r.out;
  const std::string cfg = ::testing::TempDir() + "/bank.yaml";
  std::ofstream(cfg) << "grid:\n  cell_size: 0.03\n";
  const CliRun other = run("config --config " + cfg);  // no shipped bank at 3 cm: built in
  ASSERT_EQ(other.status, 0);
  EXPECT_NE(other.out.find("template_bank: \"\"  #"), std::string::npos) << other.out;
}

TEST(Cli, TheLidarPresetFindsItsBankFromAnyFolder) {
  // config/lidar.yaml names templates_lidar.txt: found among the shipped banks, whatever the
  // working folder (the tests run in the build tree).
  const CliRun r = run(std::string("config --config ") + GPPC_SOURCE_DIR + "/config/lidar.yaml");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto at = r.out.find("template_bank: \"");
  ASSERT_NE(at, std::string::npos) << r.out;
  const auto start = at + 16, end = r.out.find('"', start);
  const std::string bank = r.out.substr(start, end - start);
  EXPECT_TRUE(std::filesystem::is_regular_file(bank)) << bank;
  EXPECT_EQ(std::filesystem::path(bank).filename(), "templates_lidar.txt");
  EXPECT_NE(r.out.find("fill_surface: true"), std::string::npos) << r.out;
  // A floor sampled at random (no beams, no rings) under the LiDAR preset: the floor is found,
  // with a warning that nothing was filled.
  const std::string flat = ::testing::TempDir() + "/no_rings.pcd";
  {
    std::ofstream f(flat);
    f << "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH 4000\nHEIGHT 1\n"
         "VIEWPOINT 0 0 0 1 0 0 0\nPOINTS 4000\nDATA ascii\n";
    unsigned state = 7;
    const auto next = [&] { return (state = state * 1103515245u + 12345u) / 4294967296.0; };
    for (int i = 0; i < 4000; ++i) f << 1.0 + 5.0 * next() << " " << -2.0 + 4.0 * next() << " -0.8\n";
  }
  const CliRun unringed = run(std::string("detect --config ") + GPPC_SOURCE_DIR + "/config/lidar.yaml " + flat);
  EXPECT_EQ(unringed.status, 0) << unringed.err;
  EXPECT_NE(unringed.out.find("\"found\":true"), std::string::npos) << unringed.out;
  EXPECT_NE(unringed.err.find("no LiDAR rings"), std::string::npos) << unringed.err;
  // A bank that is nowhere is an error naming it.
  const std::string cfg = ::testing::TempDir() + "/nobank.yaml";
  std::ofstream(cfg) << "match:\n  template_bank: no_such_bank.txt\n";
  const CliRun missing = run("detect --config " + cfg + " x.pcd");
  EXPECT_NE(missing.status, 0);
  EXPECT_NE(missing.err.find("no_such_bank.txt"), std::string::npos) << missing.err;
}

TEST(Cli, BadConfigIsAnError) {
  const std::string cfg = ::testing::TempDir() + "/bad.yaml";
  std::ofstream(cfg) << "grid:\n  cell_sise: 0.02\n";
  const CliRun r = run("detect --config " + cfg + " x.pcd");
  EXPECT_EQ(r.status, 1);
  EXPECT_NE(r.err.find("unknown key"), std::string::npos);
}

TEST(Cli, MakeHumanProtocolNeedsAReadableMesh) {
  const std::string dir = ::testing::TempDir() + "/cli_mh";
  const CliRun none = run("sim --protocol makehuman --count 1 --out " + dir);
  EXPECT_EQ(none.status, 1);
  EXPECT_NE(none.err.find("--protocol makehuman needs --mesh"), std::string::npos) << none.err;
  const std::string bad = ::testing::TempDir() + "/cli_bad.obj";
  std::ofstream(bad) << "v 0 0 0\nv 1 0\n";
  const CliRun malformed = run("sim --protocol makehuman_lidar --count 1 --mesh " + bad + " --out " + dir);
  EXPECT_EQ(malformed.status, 1);
  EXPECT_NE(malformed.err.find("cli_bad.obj:2: a vertex needs three numbers"), std::string::npos) << malformed.err;
  EXPECT_FALSE(fs::exists(dir + "/makehuman_lidar_00000.pcd"));
}

TEST(Cli, SimulatedLidarScansCarryTheirRingField) {
  // As a Velodyne or Ouster driver's clouds do; detect reads it back and sorts the scan by it.
  const std::string dir = ::testing::TempDir() + "/cli_sim_lidar";
  ASSERT_EQ(run("sim --protocol lidar --count 1 --seed 4 --out " + dir).status, 0);
  std::ifstream pcd(dir + "/lidar_00000.pcd");
  std::string line, fields;
  while (std::getline(pcd, line) && line.rfind("DATA", 0) != 0)
    if (line.rfind("FIELDS", 0) == 0) fields = line;
  EXPECT_EQ(fields, "FIELDS x y z ring");
  const CliRun r = run("detect --config " + std::string(GPPC_SOURCE_DIR) + "/config/lidar.yaml " + dir +
                       "/lidar_00000.pcd");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(r.err.find("no LiDAR rings"), std::string::npos) << r.err;  // the fill ran
  EXPECT_TRUE(nlohmann::json::parse(r.out)["ground"]["found"].get<bool>());
}
