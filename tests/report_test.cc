// End-to-end tests of `sepsim report` through the command-line binary: a run of
// problems/examples/simple_hinge.yaml (as given, and with outlines added so that the
// clearance figure and the outline drawing are exercised) and a 3-run sweep of it are
// rendered; every PNG the HTML references exists and is a valid, non-empty PNG (signature
// and IHDR with width, height > 0), and every PNG in the folder is referenced by the HTML.
// Skipped when Debian's /usr/bin/python3 or its matplotlib is missing (the report needs them).
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <map>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include <Eigen/Geometry>
#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "testing/scenario_support.h"

namespace sepsim {
namespace {

namespace fs = std::filesystem;

using testing::ReadBytes;
fs::path Binary() { return testing::SepsimBinary(); }

fs::path TempRoot() { return fs::temp_directory_path() / ("sepsim_report_test_" + std::to_string(::getpid())); }

class RemoveTempRoot : public ::testing::Environment {
 public:
  void TearDown() override { fs::remove_all(TempRoot()); }
};
::testing::Environment* const kRemoveTempRoot = ::testing::AddGlobalTestEnvironment(new RemoveTempRoot);

fs::path TempDir(const std::string& name) {
  const fs::path dir = TempRoot() / name;
  fs::remove_all(dir);
  fs::create_directories(dir);
  return dir;
}

// Exit status of a shell command (its output to a file, echoed on failure).
int Shell(const std::string& command, bool show_failure = true) {
  fs::create_directories(TempRoot());
  const fs::path err = TempRoot() / "output.txt";
  const int status = std::system((command + " > " + err.string() + " 2>&1").c_str());
  const int code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  if (code != 0 && show_failure) std::cerr << command << "\n" << ReadBytes(err);
  return code;
}

std::string Quote(const fs::path& p) { return "'" + p.string() + "'"; }

#define SKIP_WITHOUT_MATPLOTLIB()                                                                   \
  do {                                                                                              \
    if (::access("/usr/bin/python3", X_OK) != 0)                                                    \
      GTEST_SKIP() << "/usr/bin/python3 is missing: sepsim report needs Debian's Python "           \
                      "(scripts/setup.sh)";                                                         \
    if (Shell("/usr/bin/python3 -c 'import matplotlib, numpy'", false) != 0)                        \
      GTEST_SKIP() << "/usr/bin/python3 has no matplotlib/numpy: apt-get install "                  \
                      "python3-matplotlib python3-numpy (scripts/setup.sh)";                        \
  } while (0)

uint32_t BigEndian32(const std::string& s, size_t at) {
  return (uint32_t(uint8_t(s[at])) << 24) | (uint32_t(uint8_t(s[at + 1])) << 16) |
         (uint32_t(uint8_t(s[at + 2])) << 8) | uint32_t(uint8_t(s[at + 3]));
}

// Checks report.html in `dir` against the PNG files there; returns the referenced names.
std::set<std::string> CheckReportFolder(const fs::path& dir, const std::string& scenario = "simple_hinge") {
  std::set<std::string> referenced;
  const std::string html = ReadBytes(dir / "report.html");
  EXPECT_FALSE(html.empty()) << dir / "report.html";
  EXPECT_NE(html.find(scenario), std::string::npos) << "the scenario name is on the page";
  EXPECT_NE(html.find("sepsim "), std::string::npos) << "the tool version is on the page";
  const std::regex src(R"(src='([^']+\.png)')");
  for (auto it = std::sregex_iterator(html.begin(), html.end(), src); it != std::sregex_iterator(); ++it)
    referenced.insert((*it)[1]);
  for (const std::string& name : referenced) {
    const fs::path png = dir / name;
    const std::string bytes = fs::exists(png) ? ReadBytes(png) : std::string();
    EXPECT_TRUE(fs::exists(png)) << png << " is referenced but missing";
    EXPECT_GT(bytes.size(), 33u) << png << ": too short for a PNG with its IHDR";
    if (bytes.size() <= 33u) continue;
    EXPECT_EQ(bytes.substr(0, 8), std::string("\x89PNG\r\n\x1a\n", 8)) << png << ": PNG signature";
    EXPECT_EQ(BigEndian32(bytes, 8), 13u) << png << ": IHDR length";
    EXPECT_EQ(bytes.substr(12, 4), "IHDR") << png;
    EXPECT_GT(BigEndian32(bytes, 16), 0u) << png << ": width";
    EXPECT_GT(BigEndian32(bytes, 20), 0u) << png << ": height";
  }
  for (const auto& entry : fs::directory_iterator(dir)) {
    if (entry.path().extension() == ".png") {
      EXPECT_TRUE(referenced.count(entry.path().filename().string()))
          << entry.path() << " is in the folder but not referenced by report.html";
    }
  }
  return referenced;
}

fs::path SimpleHinge() { return fs::path(SEPSIM_SOURCE_DIR) / "problems/examples/simple_hinge.yaml"; }

TEST(ReportCli, RunReportHasValidReferencedFigures) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  SKIP_WITHOUT_MATPLOTLIB();
  const fs::path dir = TempDir("run");
  ASSERT_EQ(Shell(Quote(Binary()) + " run " + Quote(SimpleHinge()) + " -o " + Quote(dir / "out")), 0);
  ASSERT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out") + " --out " + Quote(dir / "report")), 0);
  const std::set<std::string> figures = CheckReportFolder(dir / "report");
  // The figures a hinged two-body run must have: the channels all exist in this scenario.
  for (const char* name : {"relative_position.png", "alpha.png", "pitch_rate.png", "loads.png",
                           "timelapse.png", "stills.png"})
    EXPECT_TRUE(figures.count(name)) << name;
  EXPECT_TRUE(fs::exists(dir / "report/separation.gif"));
  // Default report folder: OUTDIR/report.
  ASSERT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out")), 0);
  EXPECT_TRUE(fs::exists(dir / "out/report/report.html"));
}

std::map<std::string, std::vector<double>> ReadHistory(const fs::path& path);

// Independently of the summary's code: the sampled minimum of c over t ≥ from, and the
// vertex of the parabola through it and its two neighbours (Lagrange form, neighbours also
// at t ≥ from), kept if lower. Returns {value, time}.
std::pair<double, double> MinimumFrom(const std::vector<double>& t, const std::vector<double>& c, double from) {
  size_t k = 0;
  double sampled = INFINITY;
  for (size_t i = 0; i < t.size(); ++i)
    if (t[i] >= from && c[i] < sampled) sampled = c[k = i];
  double expected = sampled, when = t[k];
  if (k > 0 && k + 1 < t.size() && t[k - 1] >= from && t[k - 1] < t[k] && t[k] < t[k + 1]) {
    const double h0 = t[k] - t[k - 1], h1 = t[k + 1] - t[k];
    const double d0 = (c[k] - c[k - 1]) / h0, d1 = (c[k + 1] - c[k]) / h1;
    const double curvature = (d1 - d0) / (h0 + h1);  // a of a t^2 + b t + c
    if (curvature > 0) {
      const double slope_at_k = d0 + curvature * h0;  // derivative of the parabola at t[k]
      const double dt = -slope_at_k / (2 * curvature);
      const double vertex = c[k] + slope_at_k * dt + curvature * dt * dt;
      if (t[k] + dt > t[k - 1] && t[k] + dt < t[k + 1] && vertex < sampled) {
        expected = vertex;
        when = t[k] + dt;
      }
    }
  }
  return {expected, when};
}

// The scenario with capsule outlines around each CG (the clearance channels exist).
std::string HingeWithOutlines() {
  std::string text = ReadBytes(SimpleHinge());
  for (const auto& [key, radius] : {std::pair<std::string, std::string>{"\n  core:\n", "8 ft"},
                                    std::pair<std::string, std::string>{"\n  aux:\n", "5 ft"}}) {
    const size_t at = text.find(key);
    if (at == std::string::npos) return "";
    text.insert(at + key.size(), "    geometry: {outline: [{capsule: {from: [40 ft, 0 ft, 0 ft], to: [-60 ft, 0 ft, 0 ft], radius: " +
                                     radius + "}}]}\n");
  }
  return text;
}

// Every entry of summary.json's min_clearance_after_release against the history: the
// time the pair is free, found here from resolved.json's joints and the summary's release
// times (every joint between the two free; if none joins them, every joint of either), and
// the minimum of the pair's clearance channel in history.csv from then on. history.csv has
// 12 significant digits, so 1e-9 relative covers the printing. Returns the summary.
nlohmann::json CheckMinimaAfterRelease(const fs::path& out) {
  const nlohmann::json summary = nlohmann::json::parse(ReadBytes(out / "summary.json"));
  const nlohmann::json resolved = nlohmann::json::parse(ReadBytes(out / "resolved.json"));
  const auto h = ReadHistory(out / "history.csv");
  const std::string text = ReadBytes(out / "history.csv");
  const std::string header = text.substr(0, text.find('\n'));
  std::map<std::string, double> freed;
  for (const auto& r : summary["release_times"])
    if (r["released"].get<bool>()) freed[r["joint"]] = r["time_s"].get<double>();
  const nlohmann::json& after = summary["min_clearance_after_release"];
  EXPECT_FALSE(after.empty());
  for (const auto& [channel, m] : after.items()) {
    // Bodies of the channel: the first and the one before the kind ("A.B.clearance",
    // "A.POINT.B.clearance", "A.PLUME.B.plume_clearance").
    std::vector<std::string> parts;
    std::string part;
    for (std::istringstream in(channel); std::getline(in, part, '.');) parts.push_back(part);
    const std::string first = parts.front(), second = parts[parts.size() - 2];
    std::vector<std::string> between, touching;
    for (const auto& j : resolved["joints"]) {
      const std::string p = j["parent"], c = j["child"];
      if ((p == first && c == second) || (p == second && c == first)) between.push_back(j["name"]);
      if (p == first || c == first || p == second || c == second) touching.push_back(j["name"]);
    }
    double from = -INFINITY;
    bool released = true;
    for (const std::string& j : between.empty() ? touching : between) {
      if (!freed.count(j)) released = false;
      else from = std::max(from, freed[j]);
    }
    EXPECT_EQ(m.is_null(), !released) << channel;
    if (!released || m.is_null()) continue;
    EXPECT_EQ(m["from_s"].get<double>(), from) << channel;
    const bool feet = header.find(channel + " {ft}") != std::string::npos;
    const auto [value, when] = MinimumFrom(h.at("time"), h.at(channel), from);
    const double expected = value * (feet ? 0.3048 : 1.0);
    EXPECT_NEAR(m["min_m"].get<double>(), expected, 1e-9 * std::abs(expected) + 1e-12) << channel;
    EXPECT_NEAR(m["time_s"].get<double>(), when, 1e-9 * when) << channel;
    EXPECT_GE(m["min_m"].get<double>(), summary["min_clearance"][channel]["min_m"].get<double>() - 1e-12) << channel;
    std::printf("%s after release (t >= %.6g s): %.9g m at %.6g s (history %.9g m at %.6g s), whole run %.9g m\n",
                channel.c_str(), from, m["min_m"].get<double>(), m["time_s"].get<double>(), expected, when,
                summary["min_clearance"][channel]["min_m"].get<double>());
  }
  return summary;
}

// The hinged pair with outlines (its minimum is after the release, where the capsules
// overlap); and the three-element case, whose booster-to-booster whole-run minimum is the
// mated gap at t = 0 while the minimum after both links are free is larger.
TEST(RunSummary, MinimumClearanceAfterReleaseIsTheHistorysMinimumFromTheRelease) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  const fs::path dir = TempDir("after_release");
  const std::string text = HingeWithOutlines();
  ASSERT_FALSE(text.empty());
  std::ofstream(dir / "hinge_outlines.yaml") << text;
  ASSERT_EQ(Shell(Quote(Binary()) + " run " + Quote(dir / "hinge_outlines.yaml") + " -o " + Quote(dir / "hinge")), 0);
  const nlohmann::json hinge = CheckMinimaAfterRelease(dir / "hinge");
  EXPECT_TRUE(hinge["min_clearance_after_release"]["core.aux.clearance"].is_object());
  if (testing::SharedDataDir().empty() || !fs::exists(testing::SharedDataDir() / "hl20/HL20_aero.dml"))
    GTEST_SKIP() << "../shared/data/hl20/HL20_aero.dml is absent: the three-element case flies on the HL-20 model";
  ASSERT_EQ(Shell(Quote(Binary()) + " run " + Quote(fs::path(SEPSIM_SOURCE_DIR) / "problems/shuttle_three_element.yaml") +
                  " -o " + Quote(dir / "shuttle")),
            0);
  const nlohmann::json shuttle = CheckMinimaAfterRelease(dir / "shuttle");
  const double whole = shuttle["min_clearance"]["upper.lower.clearance"]["min_m"];
  const double after = shuttle["min_clearance_after_release"]["upper.lower.clearance"]["min_m"];
  EXPECT_EQ(shuttle["min_clearance"]["upper.lower.clearance"]["time_s"].get<double>(), 0.0) << "the mated gap";
  EXPECT_GT(after, whole + 0.1) << "after release the boosters are further apart than mated";
}

// The same scenario with outlines (capsules around each CG, body axes): the clearance
// channels exist, so the clearance figure must appear and the stills draw outlines.
TEST(ReportCli, RunWithOutlinesHasClearanceFigure) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  SKIP_WITHOUT_MATPLOTLIB();
  const fs::path dir = TempDir("outlines");
  const std::string text = HingeWithOutlines();
  ASSERT_FALSE(text.empty());
  std::ofstream(dir / "hinge_outlines.yaml") << text;
  ASSERT_EQ(Shell(Quote(Binary()) + " run " + Quote(dir / "hinge_outlines.yaml") + " -o " + Quote(dir / "out")), 0);
  ASSERT_NE(ReadBytes(dir / "out/history.csv").find("core.aux.clearance"), std::string::npos);
  ASSERT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out") + " --out " + Quote(dir / "report")), 0);
  const std::set<std::string> figures = CheckReportFolder(dir / "report");
  EXPECT_TRUE(figures.count("clearance.png"));
  EXPECT_TRUE(figures.count("timelapse.png"));
  EXPECT_EQ(ReadBytes(dir / "report/report.html").find("No outline geometry"), std::string::npos);
  // The pair's minimum after its release, beside the whole-run one: the sampled minimum of
  // the history from the release on (the page may refine it by a parabola, only lower, and
  // prints 4 digits).
  const std::string html = ReadBytes(dir / "report/report.html");
  const std::regex row(R"(min core\.aux\.clearance after release \(t ≥ ([0-9.e+-]+) s\)</td><td>([0-9.e+-]+) m at)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(html, m, row)) << "the row of the minimum after release";
  const auto h = ReadHistory(dir / "out/history.csv");
  const nlohmann::json summary = nlohmann::json::parse(ReadBytes(dir / "out/summary.json"));
  const double released = summary["release_times"][0]["time_s"];
  EXPECT_NEAR(std::stod(m[1]), released, 5e-4 * released);
  const double expected = 0.3048 * MinimumFrom(h.at("time"), h.at("core.aux.clearance"), released).first;
  const double shown = std::stod(m[2]);
  EXPECT_NEAR(shown, expected, 5e-4 * std::abs(expected) + 1e-4) << "4 significant digits";
  EXPECT_GT(expected, summary["min_clearance"]["core.aux.clearance"]["min_m"].get<double>() - 1e-9)
      << "no lower than the whole-run minimum";
}

// history.csv as columns by name (the unit dropped), numbers only.
std::map<std::string, std::vector<double>> ReadHistory(const fs::path& path) {
  std::istringstream in(ReadBytes(path));
  std::string line, cell;
  std::getline(in, line);
  std::vector<std::string> names;
  for (std::istringstream h(line); std::getline(h, cell, ',');) names.push_back(cell.substr(0, cell.find(" {")));
  std::map<std::string, std::vector<double>> cols;
  while (std::getline(in, line)) {
    std::istringstream r(line);
    for (size_t i = 0; i < names.size() && std::getline(r, cell, ','); ++i) cols[names[i]].push_back(std::strtod(cell.c_str(), nullptr));
  }
  return cols;
}

Eigen::Matrix3d Rot321(double roll, double pitch, double yaw) {
  return (Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) * Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
          Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()))
      .toRotationMatrix();
}

// The replay's scene data (replay_data.js) of the hinged run: each body's world pose is
// the core's composed with the pair channels; it must equal the body's own position and
// Euler-angle channels (an independent record of the same state). The joint glyph holds
// until the release and not after. With no page script built, the report says so and
// writes no replay.
TEST(ReportCli, ReplaySceneDataAgreesWithEachBodysOwnChannels) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  SKIP_WITHOUT_MATPLOTLIB();
  const fs::path dir = TempDir("replay");
  ASSERT_EQ(Shell(Quote(Binary()) + " run " + Quote(SimpleHinge()) + " -o " + Quote(dir / "out")), 0);
  std::ofstream(dir / "bundle.js") << "/* the page script */\n";
  ASSERT_EQ(Shell("SEPSIM_REPLAY_BUNDLE=" + Quote(dir / "bundle.js") + " " + Quote(Binary()) + " report " +
                  Quote(dir / "out") + " --out " + Quote(dir / "report")),
            0);
  EXPECT_NE(ReadBytes(dir / "report/report.html").find("href='replay.html'"), std::string::npos);
  const std::string page = ReadBytes(dir / "report/replay.html");
  EXPECT_NE(page.find("<script src=\"replay_data.js\"></script>"), std::string::npos);
  EXPECT_NE(page.find("<script src=\"replay.js\"></script>"), std::string::npos);
  EXPECT_EQ(page.find("http"), std::string::npos) << "nothing on the page names a network address";
  EXPECT_EQ(ReadBytes(dir / "report/replay.js"), ReadBytes(dir / "bundle.js")) << "the script is copied beside the page";
  std::string js = ReadBytes(dir / "report/replay_data.js");
  const std::string prefix = "window.SEPSIM_REPLAY_DATA = ";
  ASSERT_EQ(js.rfind(prefix, 0), 0u);
  js = js.substr(prefix.size(), js.rfind(';') - prefix.size());
  const nlohmann::json d = nlohmann::json::parse(js);
  ASSERT_EQ(d["frame"], "north-east-down");
  const auto h = ReadHistory(dir / "out/history.csv");
  constexpr double kFt = 0.3048, kDeg = M_PI / 180;
  const std::vector<double> t = d["t"].get<std::vector<double>>();
  ASSERT_EQ(t.size(), h.at("time").size()) << "a short run keeps every sample";
  ASSERT_EQ(d["bodies"].size(), 2u);
  for (const auto& b : d["bodies"]) {
    const std::string n = b["name"];
    const std::vector<double> p = b["position"].get<std::vector<double>>(), q = b["quaternion"].get<std::vector<double>>();
    double worst_m = 0, worst_rad = 0;
    for (size_t k = 0; k < t.size(); ++k) {
      for (int c = 0; c < 3; ++c) {
        const std::string axis(1, "xyz"[c]);
        const double own = (h.at(n + "." + axis)[k] - h.at("core." + axis)[0]) * kFt;
        worst_m = std::max(worst_m, std::abs(p[3 * k + c] - own));
      }
      const Eigen::Quaterniond qd(q[4 * k], q[4 * k + 1], q[4 * k + 2], q[4 * k + 3]);
      const Eigen::Matrix3d own = Rot321(h.at(n + ".roll")[k] * kDeg, h.at(n + ".pitch")[k] * kDeg, h.at(n + ".yaw")[k] * kDeg);
      worst_rad = std::max(worst_rad, Eigen::AngleAxisd(qd.toRotationMatrix().transpose() * own).angle());
    }
    // Positions are written to 0.1 mm and quaternions to 1e-6; the channels to 12 digits.
    EXPECT_LT(worst_m, 1e-4) << n;
    EXPECT_LT(worst_rad, 5e-6) << n;
  }
  // The stills are drawn from the same scene data: stills.json (their instants and each
  // body's pose in the core's axes as drawn) against the pair channels core.aux.d* of the
  // history at those instants, an independent record of the relative pose. Limits: the
  // scene's world positions have 0.1 mm, composed through the core's rotation (≤ 2e-4 m);
  // its quaternions 1e-6 (≤ 5e-6 rad).
  const nlohmann::json stills = nlohmann::json::parse(ReadBytes(dir / "report/stills.json"));
  ASSERT_EQ(stills["core"], "core");
  const std::vector<double> ts = stills["t_s"].get<std::vector<double>>();
  ASSERT_GT(ts.size(), 3u);
  double worst_m = 0, worst_rad = 0;
  for (size_t n = 0; n < ts.size(); ++n) {
    size_t k = 0;
    while (k + 1 < h.at("time").size() && std::abs(h.at("time")[k] - ts[n]) > 1e-9 * std::max(1.0, ts[n])) ++k;
    ASSERT_NEAR(h.at("time")[k], ts[n], 1e-9 * std::max(1.0, ts[n])) << "a still at a sample of the run";
    const nlohmann::json& aux = stills["bodies"]["aux"];
    for (int c = 0; c < 3; ++c) {
      const std::string axis(1, "xyz"[c]);
      worst_m = std::max(worst_m, std::abs(aux["d_m"][n][c].get<double>() - h.at("core.aux.d" + axis)[k] * kFt));
    }
    const Eigen::Quaterniond q(aux["quaternion"][n][0].get<double>(), aux["quaternion"][n][1].get<double>(),
                               aux["quaternion"][n][2].get<double>(), aux["quaternion"][n][3].get<double>());
    const Eigen::Matrix3d own =
        Rot321(h.at("core.aux.dphi")[k] * kDeg, h.at("core.aux.dtheta")[k] * kDeg, h.at("core.aux.dpsi")[k] * kDeg);
    worst_rad = std::max(worst_rad, Eigen::AngleAxisd(q.normalized().toRotationMatrix().transpose() * own).angle());
  }
  EXPECT_LT(worst_m, 2e-4) << "stills: CG position in the core's axes";
  EXPECT_LT(worst_rad, 5e-6) << "stills: attitude relative to the core";
  std::printf("stills against the pair channels: %.2e m, %.2e rad over %zu stills\n", worst_m, worst_rad, ts.size());
  ASSERT_EQ(d["joints"].size(), 1u);
  double released = NAN;
  for (const auto& e : d["events"])
    if (e["name"] == "aux_hinge.released") released = e["t"];
  ASSERT_TRUE(std::isfinite(released));
  const std::vector<int> held = d["joints"][0]["held"].get<std::vector<int>>();
  // At an instant written twice (before and after the event) the later sample is the state
  // from then on (the page shows the last sample at or before its time).
  for (size_t k = 0; k < t.size(); ++k)
    if (k + 1 == t.size() || t[k + 1] > t[k]) {
      EXPECT_EQ(held[k], t[k] < released ? 1 : 0) << "t = " << t[k];
    }
  EXPECT_EQ(std::count(t.begin(), t.end(), released), 2) << "both samples of the release carry its time";
  // No page script: no replay, and the report says why.
  ASSERT_EQ(Shell("SEPSIM_REPLAY_BUNDLE=/nonexistent/replay.js " + Quote(Binary()) + " report " + Quote(dir / "out") +
                  " --out " + Quote(dir / "report")),
            0);
  EXPECT_FALSE(fs::exists(dir / "report/replay.html")) << "a stale replay does not survive";
  EXPECT_NE(ReadBytes(dir / "report/report.html").find("needs node and npm"), std::string::npos);
}

// A Monte Carlo report of the three-element study (12 samples): figures are named in words
// with their unit, and the minima that are the mated gap at t = 0 in every sample are said
// to be constant instead of drawn as a one-bar histogram. The report re-simulates samples
// for the replay's trails: each re-run reproduces its row of samples.csv (to the table's 12
// digits, compared on the page), a chosen sample is the one replayed.
TEST(ReportCli, MonteCarloReportNamesFiguresInWordsAndSaysWhatIsConstant) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  SKIP_WITHOUT_MATPLOTLIB();
  if (testing::SharedDataDir().empty() || !fs::exists(testing::SharedDataDir() / "hl20/HL20_aero.dml"))
    GTEST_SKIP() << "../shared/data/hl20/HL20_aero.dml is absent: the three-element study flies on the HL-20 model";
  const fs::path dir = TempDir("montecarlo");
  const fs::path study = fs::path(SEPSIM_SOURCE_DIR) / "problems/examples/montecarlo_shuttle.yaml";
  ASSERT_EQ(Shell(Quote(Binary()) + " montecarlo " + Quote(study) + " --samples 12 --threads 2 --out " + Quote(dir / "out")), 0);
  ASSERT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out") + " --out " + Quote(dir / "report")), 0);
  CheckReportFolder(dir / "report", "shuttle_three_element");
  const std::string html = ReadBytes(dir / "report/report.html");
  EXPECT_NE(html.find("The same in every sample (no histogram): minimum clearance core–lower = "), std::string::npos);
  EXPECT_NE(html.find("peak |angle of attack| of upper [deg]"), std::string::npos);
  EXPECT_NE(html.find("time of joint phase change 1 (in time order) [s]"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "report/mc_histograms.png"));
  EXPECT_NE(html.find("minimum clearance upper–lower after release [m]"), std::string::npos)
      << "the after-release minimum is a figure of the study";
  // The samples are re-simulated for the replay (all 12: fewer than the default 50 trails),
  // and every re-run reproduces its table row.
  EXPECT_NE(html.find("12 of 12 re-simulated samples reproduce their samples.csv row"), std::string::npos);
  EXPECT_TRUE(fs::exists(dir / "report/samples/sample_11/history.csv"));
  // A chosen sample among 4 trails: samples 0–3 and 7 are re-run; the replay's data hold
  // their 5 trail sets with sample 7 selected. The study's own table is not touched.
  const std::string table = ReadBytes(dir / "out/samples.csv");
  std::ofstream(dir / "bundle.js") << "/* the page script */\n";
  ASSERT_EQ(Shell("SEPSIM_REPLAY_BUNDLE=" + Quote(dir / "bundle.js") + " " + Quote(Binary()) + " report " +
                  Quote(dir / "out") + " --sample 7 --trails 4 --out " + Quote(dir / "report7")),
            0);
  std::string js = ReadBytes(dir / "report7/replay_data.js");
  const std::string prefix = "window.SEPSIM_REPLAY_DATA = ";
  ASSERT_EQ(js.rfind(prefix, 0), 0u);
  const nlohmann::json d = nlohmann::json::parse(js.substr(prefix.size(), js.rfind(';') - prefix.size()));
  ASSERT_EQ(d["runs"].size(), 5u);
  EXPECT_EQ(d["runs"][d["selected_run"].get<int>()]["label"], "sample 7");
  EXPECT_EQ(d["runs"][0]["trails"].size(), 2u) << "upper and lower relative to the core";
  EXPECT_TRUE(fs::exists(dir / "report7/samples/sample_7/sample.json"));
  EXPECT_FALSE(fs::exists(dir / "report7/samples/sample_4"));
  EXPECT_NE(ReadBytes(dir / "report7/report.html").find("5 of 5 re-simulated samples reproduce"), std::string::npos);
  EXPECT_EQ(ReadBytes(dir / "out/samples.csv"), table);
  EXPECT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out") + " --sample 12 --out " + Quote(dir / "report12"), false), 2)
      << "a sample the study does not have";
  EXPECT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out") + " --run 1 --out " + Quote(dir / "report12"), false), 2)
      << "--run is a sweep's";
}

TEST(ReportCli, SweepReportHasTrajectoriesPerValue) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  SKIP_WITHOUT_MATPLOTLIB();
  const fs::path dir = TempDir("sweep");
  ASSERT_EQ(Shell(Quote(Binary()) + " sweep " + Quote(SimpleHinge()) +
                  " --vary 'joints.aux_hinge.phases[0].until[0].threshold=10:30:10 deg' --threads 2 --out " + Quote(dir / "out")),
            0);
  ASSERT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out") + " --out " + Quote(dir / "report")), 0);
  const std::set<std::string> figures = CheckReportFolder(dir / "report");
  EXPECT_TRUE(figures.count("sweep_trajectories.png"));
  const std::string html = ReadBytes(dir / "report/report.html");
  EXPECT_NE(html.find("3 runs"), std::string::npos) << "the summary table has the three runs";
}

// A calibration's output folder (data/calibration/captive_study.yaml: 8 unknowns,
// one captive data set; and the traverse study, 70 unknowns): data vs model, residuals and
// the correlation matrix, from fit_<data set>.csv, fit.json and covariance.csv.
TEST(ReportCli, CalibrateReportHasFitResidualAndCorrelationFigures) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  SKIP_WITHOUT_MATPLOTLIB();
  const fs::path dir = TempDir("calibrate");
  const fs::path data = fs::path(SEPSIM_SOURCE_DIR) / "data/calibration";
  ASSERT_EQ(Shell(Quote(Binary()) + " calibrate " + Quote(data / "captive_study.yaml") + " --out " + Quote(dir / "out")), 0);
  // fit_captive.csv: time, then measured / initial / fitted of each of the 6 channels.
  const std::string fit = ReadBytes(dir / "out/fit_captive.csv");
  EXPECT_NE(fit.find("time {s},aux.x measured {m},aux.x initial {m},aux.x fitted {m}"), std::string::npos) << fit.substr(0, 400);
  EXPECT_NE(fit.find("aux.pitch measured {rad}"), std::string::npos) << "angles stay SI, as fit.json's sigma";
  ASSERT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out") + " --out " + Quote(dir / "report")), 0);
  std::set<std::string> figures = CheckReportFolder(dir / "report", "captive_aux_separation");
  for (const char* name : {"calibrate_captive_fit.png", "calibrate_captive_residuals.png", "calibrate_correlation.png"})
    EXPECT_TRUE(figures.count(name)) << name;
  ASSERT_EQ(Shell(Quote(Binary()) + " calibrate " + Quote(data / "traverse_study.yaml") + " --out " + Quote(dir / "out2")), 0);
  ASSERT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out2") + " --out " + Quote(dir / "report2")), 0);
  figures = CheckReportFolder(dir / "report2", "traverse_aux");
  for (const char* name : {"calibrate_traverse_fit.png", "calibrate_traverse_residuals.png", "calibrate_correlation.png"})
    EXPECT_TRUE(figures.count(name)) << name;
}

// A design study's folder (sepsim optimize of problems/examples/design_hinge.yaml, vacuum,
// well under a second): detected as such (result.json + history.csv, not a run), with the
// convergence history, the variables and the initial-vs-optimized comparison.
TEST(ReportCli, OptimizeReportHasConvergenceAndComparison) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  SKIP_WITHOUT_MATPLOTLIB();
  const fs::path dir = TempDir("optimize");
  const fs::path study = fs::path(SEPSIM_SOURCE_DIR) / "problems/examples/design_hinge.yaml";
  ASSERT_EQ(Shell(Quote(Binary()) + " optimize " + Quote(study) + " --out " + Quote(dir / "out")), 0);
  ASSERT_TRUE(fs::exists(dir / "out/nominal/history.csv"));
  ASSERT_TRUE(fs::exists(dir / "out/optimum/summary.json"));
  ASSERT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "out") + " --out " + Quote(dir / "report")), 0);
  const std::set<std::string> figures = CheckReportFolder(dir / "report");
  for (const char* name : {"design_convergence.png", "design_variables.png", "design_comparison.png"})
    EXPECT_TRUE(figures.count(name)) << name;
  const std::string html = ReadBytes(dir / "report/report.html");
  EXPECT_NE(html.find("design optimization report"), std::string::npos);
  EXPECT_NE(html.find("hinge_angle"), std::string::npos) << "the constraints table names the constraints";
}

TEST(ReportCli, BadFoldersAndMissingInterpreterGiveClearExitCodes) {
  ASSERT_TRUE(fs::exists(Binary())) << Binary();
  const fs::path dir = TempDir("bad");
  // Not a folder, and a folder without any sepsim output: invalid input, 2.
  EXPECT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir / "nonexistent"), false), 2);
  EXPECT_EQ(Shell(Quote(Binary()) + " report " + Quote(dir), false), 2);
  EXPECT_NE(ReadBytes(TempRoot() / "output.txt").find("not a sepsim output folder"), std::string::npos);
  // A run folder but no interpreter: the report cannot be made, 1, saying why.
  std::ofstream(dir / "history.csv") << "time {s}\n0\n";
  EXPECT_EQ(Shell("SEPSIM_REPORT_PYTHON=/nonexistent/python3 " + Quote(Binary()) + " report " + Quote(dir), false), 1);
  EXPECT_NE(ReadBytes(TempRoot() / "output.txt").find("not found"), std::string::npos);
}

}  // namespace
}  // namespace sepsim
