// spine-avatar and spine-ik end to end on the bundled phantom
// share/examples/phantom01 (scan, markers, lateral-bending trial, truth).
#include <gtest/gtest.h>

#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <sstream>
#include <tuple>
#include <utility>

#include <nlohmann/json.hpp>

#include "core/csv.h"
#include "core/units.h"
#include "ik/ik_trial.h"
#include "io/avatar_file.h"
#include "io/c3d.h"
#include "io/ik_report.h"
#include "io/patient_json.h"
#include "io/trc.h"
#include "pipeline/avatar_step.h"
#include "rendering/png_reader.h"
#include "test_support.h"
#include "testing/long_trial.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using nlohmann::json;
using testing::ToolRun;

/// Frames of the trial the IK tests solve (the first ones: keeps them fast).
constexpr int kTrialFrames = 100;

ToolRun RunTool(const std::string& tool, const std::string& args, const std::string& err_file) {
  const std::string cmd = tool + " " + args + " 2> " + err_file + " > /dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream in(err_file);
  return {WEXITSTATUS(status), std::string(std::istreambuf_iterator<char>(in), {})};
}

json ReadJson(const std::string& path) {
  std::ifstream in(path);
  return json::parse(in);
}

std::vector<std::string> ReadLines(const std::string& path) {
  std::ifstream in(path);
  std::vector<std::string> lines;
  for (std::string line; std::getline(in, line);) lines.push_back(line);
  return lines;
}

std::vector<std::string> SplitCells(const std::string& line, char sep) {
  std::vector<std::string> cells;
  std::stringstream ss(line);
  for (std::string c; std::getline(ss, c, sep);) cells.push_back(c);
  return cells;
}

std::string Phantom01() { return testing::SourceDir() + "/share/examples/phantom01"; }

// The first `n` frames of `trial`, its header saying so.
MarkerTrial FirstFrames(MarkerTrial trial, int n) {
  trial.p_m.resize(n);
  trial.frame_numbers.resize(n);
  trial.times_s.resize(n);
  trial.header["NumFrames"] = std::to_string(n);
  trial.header["OrigNumFrames"] = std::to_string(n);
  return trial;
}

class AvatarTools : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    dir_ = testing::MakeTempDir("avatar_tools");
    avatar_run_ =
        RunTool(LIBSPINE_SPINE_AVATAR, Phantom01() + " --out " + dir_ + "/avatar --snapshot",
                dir_ + "/avatar_stderr.txt");
    WriteTrc(dir_ + "/short.trc",
             FirstFrames(ReadTrc(Phantom01() + "/trials/lateral_bending.trc"), kTrialFrames));
    ik_run_ =
        RunTool(LIBSPINE_SPINE_IK,
                dir_ + "/avatar/avatar.json --markers " + dir_ + "/short.trc --out " + dir_ + "/ik",
                dir_ + "/ik_stderr.txt");
  }
  static void TearDownTestSuite() { fs::remove_all(dir_); }

  static std::string dir_;
  static ToolRun avatar_run_;
  static ToolRun ik_run_;
};
std::string AvatarTools::dir_;
ToolRun AvatarTools::avatar_run_;
ToolRun AvatarTools::ik_run_;

TEST_F(AvatarTools, SpineAvatarBuildsPhantom01AndCorrectionLowersMarkerError) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  for (const char* f :
       {"avatar.json", "result.json", "markers.csv", "skin_G.ply", "marker_errors.png"}) {
    EXPECT_TRUE(fs::exists(dir_ + "/avatar/" + f)) << f;
  }
  const json r = ReadJson(dir_ + "/avatar/result.json");
  EXPECT_EQ(r["status"], "ok");
  const double before = r["marker_error_mm"]["mean_before"].get<double>();
  const double after = r["marker_error_mm"]["mean_after"].get<double>();
  const double final_mm = r["marker_error_mm"]["mean_final"].get<double>();
  std::cerr << "phantom01: inliers " << r["registration"]["inliers"].size() << " of "
            << r["markers"].size() << ", inlier RMS "
            << r["registration"]["inlier_rms_mm"].get<double>() << " mm; marker error " << before
            << " -> " << after << " mm (final " << final_mm << ")\n";
  EXPECT_LT(after, before);
  // The avatar's markers at the reference pose lie on the corrected skin.
  constexpr double kRebindTolerance_mm = 1e-6;
  for (const json& m : r["markers"]) {
    EXPECT_NEAR(m["final_mm"].get<double>(), m["after_mm"].get<double>(), kRebindTolerance_mm)
        << m["name"];
  }
  EXPECT_GE(r["registration"]["inliers"].size(), 3u);
  EXPECT_EQ(ReadLines(dir_ + "/avatar/markers.csv").size(), r["markers"].size() + 1);
  const json a = ReadJson(dir_ + "/avatar/avatar.json");
  EXPECT_EQ(a["format"], "libspine-avatar");
  EXPECT_EQ(a["format_version"], 1);
  EXPECT_EQ(a["markers"].size(), 18u);
  // Relative to avatar.json's folder: no absolute path names the user's
  // folders, and spine-ik (run from elsewhere) still finds the patient.
  EXPECT_FALSE(fs::path(a["patient"].get<std::string>()).is_absolute()) << a["patient"];
  EXPECT_EQ(fs::weakly_canonical(fs::path(dir_) / "avatar" / a["patient"].get<std::string>()),
            fs::weakly_canonical(Phantom01()));
  EXPECT_FALSE(fs::path(a["stiffness_table"].get<std::string>()).is_absolute());
}

TEST_F(AvatarTools, SpineIkSolvesEveryFrameAndWritesTables) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  ASSERT_EQ(ik_run_.exit_code, 0) << ik_run_.stderr_text;
  const json r = ReadJson(dir_ + "/ik/result.json");
  EXPECT_EQ(r["frames"], kTrialFrames);
  EXPECT_EQ(r["frames_converged"].get<int>() + r["frames_not_solved"].get<int>() +
                r["frames_failed"].get<int>(),
            kTrialFrames);
  std::cerr << "spine-ik: " << r["message"].get<std::string>() << ", mean RMS "
            << r["mean_rms_mm"].get<double>() << " mm, " << r["frames_per_second"].get<double>()
            << " frames/s\n";

  const std::vector<std::string> sto = ReadLines(dir_ + "/ik/poses.sto");
  int end = -1;
  bool rows = false, cols = false, deg = false;
  for (int i = 0; i < static_cast<int>(sto.size()); ++i) {
    if (sto[i] == "nRows=" + std::to_string(kTrialFrames)) rows = true;
    if (sto[i] == "nColumns=" + std::to_string(1 + 6 * 18)) cols = true;
    if (sto[i] == "inDegrees=yes") deg = true;
    if (sto[i] == "endheader") {
      end = i;
      break;
    }
  }
  ASSERT_GE(end, 0);
  EXPECT_TRUE(rows && cols && deg);
  ASSERT_EQ(static_cast<int>(sto.size()), end + 2 + kTrialFrames);  // column labels + rows
  const std::vector<std::string> labels = SplitCells(sto[end + 1], '\t');
  EXPECT_EQ(labels.size(), 1u + 6 * 18);
  EXPECT_EQ(labels[0], "time");
  EXPECT_EQ(labels[1], "T1_x");
  EXPECT_EQ(SplitCells(sto.back(), '\t').size(), labels.size());

  EXPECT_EQ(static_cast<int>(ReadLines(dir_ + "/ik/poses.csv").size()), 1 + 17 * kTrialFrames);
  EXPECT_EQ(static_cast<int>(ReadLines(dir_ + "/ik/marker_errors.csv").size()), 1 + kTrialFrames);
}

TEST_F(AvatarTools, SpineIkVertebralErrorAgainstTruthIsReported) {
  ASSERT_EQ(ik_run_.exit_code, 0) << ik_run_.stderr_text;
  // truth: frame,time_s,vertebra,x,y,z,...; IK: the same first columns.
  std::map<std::pair<int, std::string>, Eigen::Vector3d> truth;
  const std::vector<std::string> t = ReadLines(Phantom01() + "/truth/lateral_bending_poses.csv");
  for (std::size_t i = 1; i < t.size(); ++i) {
    const auto c = SplitCells(t[i], ',');
    truth[{std::stoi(c[0]), c[2]}] = {std::stod(c[3]), std::stod(c[4]), std::stod(c[5])};
  }
  const std::vector<std::string> p = ReadLines(dir_ + "/ik/poses.csv");
  double sum = 0.0, max = 0.0;
  int n = 0;
  for (std::size_t i = 1; i < p.size(); ++i) {
    const auto c = SplitCells(p[i], ',');
    if (c.back() != "converged") continue;
    const auto it = truth.find({std::stoi(c[0]), c[2]});
    ASSERT_NE(it, truth.end()) << p[i];
    const double e =
        (Eigen::Vector3d(std::stod(c[3]), std::stod(c[4]), std::stod(c[5])) - it->second).norm();
    sum += e;
    max = std::max(max, e);
    ++n;
  }
  ASSERT_GT(n, 0);
  std::cerr << "vertebral position error vs truth over " << n / 17 << " frames: mean " << sum / n
            << " mm, max " << max << " mm\n";
  RecordProperty("vertebra_error_mean_mm", std::to_string(sum / n));
  // Loose bound, above what was measured (docs/avatar.md).
  constexpr double kMeanVertebraErrorBound_mm = 15.0;
  EXPECT_LT(sum / n, kMeanVertebraErrorBound_mm);
}

TEST_F(AvatarTools, TrialMarkerUnknownToAvatarIsIgnoredWithWarning) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  constexpr int kShort = 10;
  MarkerTrial trial = FirstFrames(ReadTrc(dir_ + "/short.trc"), kShort);
  const std::string renamed = trial.marker_names[0];
  trial.marker_names[0] = "EXTRA_marker";
  WriteTrc(dir_ + "/extra.trc", trial);
  const ToolRun run = RunTool(
      LIBSPINE_SPINE_IK,
      dir_ + "/avatar/avatar.json --markers " + dir_ + "/extra.trc --out " + dir_ + "/ik_extra",
      dir_ + "/extra_stderr.txt");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("warning: trial markers not on the avatar, ignored: EXTRA_marker"),
            std::string::npos)
      << run.stderr_text;
  const json r = ReadJson(dir_ + "/ik_extra/result.json");
  EXPECT_EQ(r["trial_markers_ignored"], json::array({"EXTRA_marker"}));
  EXPECT_EQ(r["avatar_markers_absent_from_trial"], json::array({renamed}));
  EXPECT_EQ(r["frames"], kShort);
}

// The same frames as TRC and as C3D (WriteC3d: Intel floats, mm): the
// same poses, within what the C3D's floats round (~3e-5 mm on these
// coordinates) moves them.
TEST_F(AvatarTools, SpineIkSolvesAC3dTrialAsItsTrc) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  constexpr int kShort = 10;
  const MarkerTrial trial = FirstFrames(ReadTrc(dir_ + "/short.trc"), kShort);
  WriteTrc(dir_ + "/twin.trc", trial);
  WriteC3d(dir_ + "/twin.c3d", trial);
  for (const char* ext : {"trc", "c3d"}) {
    const ToolRun run = RunTool(LIBSPINE_SPINE_IK,
                                dir_ + "/avatar/avatar.json --markers " + dir_ + "/twin." + ext +
                                    " --out " + dir_ + "/ik_twin_" + ext,
                                dir_ + "/twin_stderr.txt");
    ASSERT_EQ(run.exit_code, 0) << ext << ": " << run.stderr_text;
  }
  const std::vector<std::string> a = ReadLines(dir_ + "/ik_twin_trc/poses.csv");
  const std::vector<std::string> b = ReadLines(dir_ + "/ik_twin_c3d/poses.csv");
  ASSERT_EQ(a.size(), b.size());
  ASSERT_EQ(static_cast<int>(a.size()), 1 + 17 * kShort);
  EXPECT_EQ(a[0], b[0]);
  constexpr double kTolerance = 1e-3;  // mm and degrees
  for (std::size_t i = 1; i < a.size(); ++i) {
    const auto ca = SplitCells(a[i], ','), cb = SplitCells(b[i], ',');
    ASSERT_EQ(ca.size(), cb.size()) << a[i];
    for (std::size_t c = 0; c < ca.size(); ++c) {
      char* end_a = nullptr;
      char* end_b = nullptr;
      const double va = std::strtod(ca[c].c_str(), &end_a);
      const double vb = std::strtod(cb[c].c_str(), &end_b);
      if (ca[c].empty() || *end_a != '\0' || *end_b != '\0') {
        EXPECT_EQ(ca[c], cb[c]) << a[i];
      } else {
        EXPECT_NEAR(va, vb, kTolerance) << a[0] << "\n" << a[i] << "\n" << b[i];
      }
    }
  }
  const json r = ReadJson(dir_ + "/ik_twin_c3d/result.json");
  EXPECT_EQ(r["frames"], kShort);
}

/// Largest difference between two spine-ik outputs' poses.csv: positions
/// (mm) and Cardan angles (deg); the frames, vertebrae and statuses equal.
std::pair<double, double> MaxPoseDifference(const std::string& a_dir, const std::string& b_dir) {
  const std::vector<std::string> a = ReadLines(a_dir + "/poses.csv");
  const std::vector<std::string> b = ReadLines(b_dir + "/poses.csv");
  EXPECT_EQ(a.size(), b.size()) << a_dir << " " << b_dir;
  double mm = 0.0, deg = 0.0;
  for (std::size_t i = 1; i < std::min(a.size(), b.size()); ++i) {
    const auto ca = SplitCells(a[i], ','), cb = SplitCells(b[i], ',');
    EXPECT_EQ(ca.size(), 10u);
    EXPECT_EQ(cb.size(), 10u);
    if (ca.size() != 10 || cb.size() != 10) break;
    for (int c : {0, 1, 2, 9}) EXPECT_EQ(ca[c], cb[c]) << a[i] << " | " << b[i];
    for (int c = 3; c < 6; ++c) mm = std::max(mm, std::abs(std::stod(ca[c]) - std::stod(cb[c])));
    for (int c = 6; c < 9; ++c) deg = std::max(deg, std::abs(std::stod(ca[c]) - std::stod(cb[c])));
  }
  return {mm, deg};
}

/// `trial` seen from a lab: positions p_L = X_LG p_G, labels as a lab names
/// them ("Pat01:" + the avatar's name with '_' -> '.').
MarkerTrial InLab(MarkerTrial trial, const Eigen::Isometry3d& X_LG) {
  for (auto& frame : trial.p_m)
    for (auto& p : frame)
      if (p.allFinite()) p = X_LG * p;
  for (std::string& name : trial.marker_names) {
    std::replace(name.begin(), name.end(), '_', '.');
    name = "Pat01:" + name;
  }
  return trial;
}

/// The map of InLab's labels, as a lab would write it (semicolons, CRLF).
std::string LabMap(const MarkerTrial& trial) {
  std::string csv = "lab_label;avatar_marker\r\n";
  for (const std::string& name : trial.marker_names) {
    std::string lab = name;
    std::replace(lab.begin(), lab.end(), '_', '.');
    csv += "Pat01:" + lab + ";" + name + "\r\n";
  }
  return csv;
}

std::string MatrixArgument(const Eigen::Isometry3d& X) {
  std::string s;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) {
      const double v = c == 3 && r < 3 ? units::MToMm(X.matrix()(r, c)) : X.matrix()(r, c);
      s += (s.empty() ? "" : ",") + std::to_string(v);
    }
  return s;
}

TEST_F(AvatarTools, SpineIkGivesTheSamePosesInGForATrialInALabFrameWithItsOwnLabels) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  constexpr int kShort = 30;
  const MarkerTrial trial = FirstFrames(ReadTrc(dir_ + "/short.trc"), kShort);
  const std::string avatar = dir_ + "/avatar/avatar.json";
  const std::string map = dir_ + "/lab_map.csv";
  std::ofstream(map, std::ios::binary) << LabMap(trial);
  WriteTrc(dir_ + "/g.trc", trial);
  // Two labs: one turned 90 deg about the vertical and 1.5 m away, one Y-up
  // (its X, Y, Z along G's Y, Z, X), both 10 deg off level.
  Eigen::Isometry3d turned = Eigen::Isometry3d::Identity();
  turned.linear() = (Eigen::AngleAxisd(units::DegToRad(90.0), Eigen::Vector3d::UnitZ()) *
                     Eigen::AngleAxisd(units::DegToRad(10.0), Eigen::Vector3d::UnitY()))
                        .toRotationMatrix();
  turned.translation() = Eigen::Vector3d(1.5, -0.3, 0.8);
  Eigen::Isometry3d y_up = Eigen::Isometry3d::Identity();
  y_up.linear() << 0, 1, 0, 0, 0, 1, 1, 0, 0;
  y_up.linear() =
      y_up.linear() *
      Eigen::AngleAxisd(units::DegToRad(10.0), Eigen::Vector3d::UnitX()).toRotationMatrix();
  y_up.translation() = Eigen::Vector3d(-2.0, 0.9, 0.1);
  const auto ik = [&](const std::string& trial_file, const std::string& out,
                      const std::string& flags) {
    return RunTool(
        LIBSPINE_SPINE_IK,
        avatar + " --markers " + trial_file + " --out " + dir_ + "/" + out + " --quiet " + flags,
        dir_ + "/" + out + "_stderr.txt");
  };
  ToolRun run = ik(dir_ + "/g.trc", "lab_g", "");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  run = ik(dir_ + "/g.trc", "lab_g_ref", "--reference-frame 1");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  for (const auto& [name, X_LG] : {std::pair{"turned", turned}, std::pair{"y_up", y_up}}) {
    SCOPED_TRACE(name);
    const std::string lab = dir_ + "/lab_" + std::string(name) + ".c3d";
    WriteC3d(lab, InLab(trial, X_LG));
    const std::string given = std::string(name) + "_given";
    run =
        ik(lab, given, "--marker-map " + map + " --lab-to-xray " + MatrixArgument(X_LG.inverse()));
    ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
    // The exact transform: the poses of the trial in G (to the C3D's float
    // precision and the files' 1e-6 mm).
    auto [mm, deg] = MaxPoseDifference(dir_ + "/lab_g", dir_ + "/" + given);
    EXPECT_LT(mm, 0.1);
    EXPECT_LT(deg, 0.1);
    const std::string reg = std::string(name) + "_ref";
    run = ik(lab, reg, "--marker-map " + map + " --reference-frame 1");
    ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
    // Registered on frame 1: the poses of the trial in G registered the
    // same way, whatever the lab frame.
    std::tie(mm, deg) = MaxPoseDifference(dir_ + "/lab_g_ref", dir_ + "/" + reg);
    EXPECT_LT(mm, 0.1);
    EXPECT_LT(deg, 0.1);
    // ... and of the trial in G as read, to the registration's accuracy on
    // one standing frame of 18 markers with 1 mm of noise (0.48 mm and
    // 0.096 deg measured).
    std::tie(mm, deg) = MaxPoseDifference(dir_ + "/lab_g", dir_ + "/" + reg);
    EXPECT_LT(mm, 1.0);
    EXPECT_LT(deg, 0.2);
    const json r = ReadJson(dir_ + "/" + reg + "/result.json");
    EXPECT_EQ(r["trial_frame"]["trial_frame"], "lab");
    EXPECT_EQ(r["trial_frame"]["method"], "reference-frame");
    EXPECT_EQ(r["trial_frame"]["registration"]["markers"], 18);
    EXPECT_TRUE(r["trial_frame"]["registration"]["outliers"].empty());
    EXPECT_EQ(r["marker_map"]["mapped"]["Pat01:T4.LL"], "T4_LL");
    EXPECT_TRUE(r["trial_markers_ignored"].empty());
    // The registration written reads back as --lab-to-xray: the same poses.
    const std::string again = std::string(name) + "_again";
    run = ik(lab, again,
             "--marker-map " + map + " --lab-to-xray " + dir_ + "/" + reg + "/lab_to_xray.txt");
    ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
    std::tie(mm, deg) = MaxPoseDifference(dir_ + "/" + reg, dir_ + "/" + again);
    EXPECT_LT(mm, 1e-3);
    EXPECT_LT(deg, 1e-3);
  }
  const json g = ReadJson(dir_ + "/lab_g/result.json");
  EXPECT_EQ(g["trial_frame"]["trial_frame"], "G");
  EXPECT_EQ(g["trial_frame"]["method"], "as-read");
  EXPECT_LT(g["trial_frame"]["check"]["rotation_deg"].get<double>(), 1.0);
}

TEST_F(AvatarTools, SpineIkRefusesALabTrialAsGSwappedLabelsAMovingStaticTrialAndABadMap) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  constexpr int kShort = 20;
  const MarkerTrial trial = FirstFrames(ReadTrc(dir_ + "/short.trc"), kShort);
  Eigen::Isometry3d X_LG = Eigen::Isometry3d::Identity();
  X_LG.linear() =
      Eigen::AngleAxisd(units::DegToRad(90.0), Eigen::Vector3d::UnitZ()).toRotationMatrix();
  X_LG.translation() = Eigen::Vector3d(1.5, 0.0, 0.0);
  MarkerTrial lab = InLab(trial, X_LG);
  for (std::string& n : lab.marker_names) n = n.substr(6);  // "Pat01:" off
  for (std::string& n : lab.marker_names) std::replace(n.begin(), n.end(), '.', '_');
  WriteTrc(dir_ + "/refuse_lab.trc", lab);
  MarkerTrial swapped = lab;
  std::swap(swapped.marker_names[*lab.FindMarker("T4_LL")],
            swapped.marker_names[*lab.FindMarker("T10_R")]);
  WriteTrc(dir_ + "/refuse_swapped.trc", swapped);
  // The same swap in the trial in G, read as it is (no registration).
  MarkerTrial swapped_g = trial;
  std::swap(swapped_g.marker_names[*trial.FindMarker("T4_LL")],
            swapped_g.marker_names[*trial.FindMarker("T10_R")]);
  WriteTrc(dir_ + "/refuse_swapped_g.trc", swapped_g);
  std::ofstream(dir_ + "/refuse_map.csv") << "lab_label,avatar_marker\nT1_mid,T99_mid\n";
  struct Case {
    std::string name, trial, flags, in_message;
  };
  const std::vector<Case> cases = {
      {"as_g", "refuse_lab.trc", "", "probably in a lab frame"},
      {"swapped", "refuse_swapped.trc", "--reference-frame 1", "T10_R ("},
      {"swapped_as_g", "refuse_swapped_g.trc", "", "T10_R ("},
      {"static_moves", "refuse_lab.trc", "--static " + dir_ + "/short.trc", "not a static trial"},
      {"no_frame", "refuse_lab.trc", "--reference-frame 500", "no frame 500"},
      {"bad_map", "refuse_lab.trc", "--reference-frame 1 --marker-map " + dir_ + "/refuse_map.csv",
       "T99_mid"},
      {"two_ways", "refuse_lab.trc",
       "--reference-frame 1 --lab-to-xray 1,0,0,0,0,1,0,0,0,0,1,0,0,0,0,1", "excludes"},
  };
  for (const Case& c : cases) {
    const std::string out = dir_ + "/refuse_" + c.name;
    const ToolRun run = RunTool(LIBSPINE_SPINE_IK,
                                dir_ + "/avatar/avatar.json --markers " + dir_ + "/" + c.trial +
                                    " --out " + out + " " + c.flags,
                                out + "_stderr.txt");
    EXPECT_EQ(run.exit_code, 2) << c.name << ": " << run.stderr_text;
    EXPECT_NE(run.stderr_text.find(c.in_message), std::string::npos)
        << c.name << ": " << run.stderr_text;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
}

// The window smoother through spine-ik: windows of 60 frames, the last 20
// solved again by the next (so 100 frames take three windows); the same
// tables, every frame converged, the solver named in result.json, and poses
// close to the frame-by-frame run's (the same data, another estimator: a few
// mm at most; docs/ik.md).
TEST_F(AvatarTools, SpineIkWindowSmootherWritesTheSameTables) {
  ASSERT_EQ(ik_run_.exit_code, 0) << ik_run_.stderr_text;
  const ToolRun run = RunTool(LIBSPINE_SPINE_IK,
                              dir_ + "/avatar/avatar.json --markers " + dir_ + "/short.trc --out " +
                                  dir_ + "/ik_window --smoother window --window-frames 60 " +
                                  "--window-overlap 20 --quiet",
                              dir_ + "/window_stderr.txt");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const json r = ReadJson(dir_ + "/ik_window/result.json");
  EXPECT_EQ(r["frames_converged"], kTrialFrames);
  EXPECT_EQ(r["ik_solver"]["smoother"], "window");
  EXPECT_EQ(r["ik_solver"]["window_frames"], 60);
  EXPECT_EQ(r["ik_solver"]["overlap_frames"], 20);
  EXPECT_EQ(ReadJson(dir_ + "/ik/result.json")["ik_solver"]["smoother"], "none");
  const std::vector<std::string> a = ReadLines(dir_ + "/ik/poses.csv");
  const std::vector<std::string> b = ReadLines(dir_ + "/ik_window/poses.csv");
  ASSERT_EQ(a.size(), b.size());
  EXPECT_EQ(a[0], b[0]);
  double largest_mm = 0.0;
  for (std::size_t i = 1; i < a.size(); ++i) {
    const auto ca = SplitCells(a[i], ','), cb = SplitCells(b[i], ',');
    ASSERT_EQ(ca[0], cb[0]);
    ASSERT_EQ(ca[2], cb[2]);
    EXPECT_EQ(cb.back(), "converged");
    largest_mm = std::max(largest_mm,
                          (Eigen::Vector3d(std::stod(ca[3]), std::stod(ca[4]), std::stod(ca[5])) -
                           Eigen::Vector3d(std::stod(cb[3]), std::stod(cb[4]), std::stod(cb[5])))
                              .norm());
  }
  EXPECT_GT(largest_mm, 0.0);
  EXPECT_LT(largest_mm, 10.0);
}

TEST_F(AvatarTools, SpineIkRefusesAnOverlapAsLongAsTheWindow) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  const ToolRun run =
      RunTool(LIBSPINE_SPINE_IK,
              dir_ + "/avatar/avatar.json --markers " + dir_ + "/short.trc --out " + dir_ +
                  "/ik_bad_window --smoother window --window-frames 50 " + "--window-overlap 49",
              dir_ + "/bad_window_stderr.txt");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("overlap_frames"), std::string::npos) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("49"), std::string::npos) << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir_ + "/ik_bad_window"));
}

TEST_F(AvatarTools, SpineIkRefusesUnknownExcludedMarker) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  const ToolRun run = RunTool(LIBSPINE_SPINE_IK,
                              dir_ + "/avatar/avatar.json --markers " + dir_ + "/short.trc --out " +
                                  dir_ + "/ik_bad --exclude NOPE",
                              dir_ + "/bad_stderr.txt");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("NOPE"), std::string::npos) << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir_ + "/ik_bad"));
}

TEST_F(AvatarTools, SpineIkRefusesATrialInOtherUnitsThanItsHeaderOrWithoutFrames) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  constexpr int kShort = 5;
  MarkerTrial trial = FirstFrames(ReadTrc(dir_ + "/short.trc"), kShort);
  struct Case {
    std::string name;
    double scale;  // applied to the metres before writing
    TrcUnits units;
    std::string in_message;
  };
  const std::vector<Case> cases = {
      {"mm_labelled_m", 1e3, TrcUnits::kMetres, "implausible coordinate"},
      {"m_labelled_mm", 1e-3, TrcUnits::kMillimetres, "times as far apart as on the avatar"},
      {"km_marker", 1.0, TrcUnits::kMillimetres, "implausible coordinate"},
      {"no_frames", 1.0, TrcUnits::kMillimetres, "the trial holds no frames"},
  };
  for (const Case& c : cases) {
    MarkerTrial t = trial;
    for (auto& frame : t.p_m)
      for (auto& p : frame) p *= c.scale;
    if (c.name == "km_marker") t.p_m[2][0].x() = 1e3;  // 1 km
    if (c.name == "no_frames") {
      t.p_m.clear();
      t.frame_numbers.clear();
      t.times_s.clear();
      t.header["NumFrames"] = "0";
    }
    const std::string trc = dir_ + "/" + c.name + ".trc";
    WriteTrc(trc, t, c.units);
    const std::string out = dir_ + "/ik_" + c.name;
    const ToolRun run =
        RunTool(LIBSPINE_SPINE_IK, dir_ + "/avatar/avatar.json --markers " + trc + " --out " + out,
                dir_ + "/" + c.name + "_stderr.txt");
    EXPECT_EQ(run.exit_code, 2) << c.name << ": " << run.stderr_text;
    EXPECT_NE(run.stderr_text.find(c.in_message), std::string::npos)
        << c.name << ": " << run.stderr_text;
    EXPECT_NE(run.stderr_text.find(trc), std::string::npos) << c.name << ": " << run.stderr_text;
    EXPECT_FALSE(fs::exists(out)) << c.name;
  }
}

TEST_F(AvatarTools, EveryCsvWrittenReadsBack) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  ASSERT_EQ(ik_run_.exit_code, 0) << ik_run_.stderr_text;
  EXPECT_GE(testing::ExpectEveryCsvReadsBack(dir_ + "/avatar"), 2);
  EXPECT_GE(testing::ExpectEveryCsvReadsBack(dir_ + "/ik"), 2);
}

// Bending amplitude toward the left (rad) computed here from its definition,
// independently of metrics/: the angle, in the frontal (Y-Z) plane, from the
// cephalad normal of the iliac-crest line to the L5->T1 line, positive
// toward +Y (the patient's left).
double AmplitudeTowardLeft(const Eigen::Vector3d& p_T1, const Eigen::Vector3d& p_L5,
                           const PelvisLandmarks& pelvis) {
  const Eigen::Vector3d c = pelvis.iliac_crest_left - pelvis.iliac_crest_right;
  const double n_y = -c.z(), n_z = c.y();  // c turned 90 degrees toward +Z
  const double d_y = p_T1.y() - p_L5.y(), d_z = p_T1.z() - p_L5.z();
  return std::atan2(n_z * d_y - n_y * d_z, n_y * d_y + n_z * d_z);
}

TEST_F(AvatarTools, SpineScoreTakesTheIkFrameAtTheFilmsAmplitude) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  const std::string trial = Phantom01() + "/trials/lateral_bending.trc";
  ASSERT_EQ(RunTool(LIBSPINE_SPINE_IK,
                    dir_ + "/avatar/avatar.json --markers " + trial + " --out " + dir_ + "/ik_full",
                    dir_ + "/ik_full_stderr.txt")
                .exit_code,
            0);
  const Patient patient = ReadPatient(Phantom01());
  // The frame the film's amplitude points to, found here from poses.csv.
  const CsvTable poses = ReadCsv(dir_ + "/ik_full/poses.csv");
  const double film_rad = patient.left_bending->amplitude_rad;
  int best_frame = -1;
  double best_gap = 1e9;
  for (size_t row = 0; row + kNumVertebrae <= poses.rows.size(); row += kNumVertebrae) {
    const auto p = [&](size_t r) {
      return Eigen::Vector3d(poses.Number(static_cast<int>(r), poses.Column("x_mm")),
                             poses.Number(static_cast<int>(r), poses.Column("y_mm")),
                             poses.Number(static_cast<int>(r), poses.Column("z_mm"))) *
             1e-3;
    };
    if (poses.rows[row][poses.Column("status")] != "converged") continue;
    const double gap = std::abs(
        AmplitudeTowardLeft(p(row), p(row + kNumVertebrae - 1), patient.pelvis) - film_rad);
    if (gap < best_gap) {
      best_gap = gap;
      best_frame = std::stoi(poses.rows[row][poses.Column("frame")]);
    }
  }
  ASSERT_GT(best_frame, 0);
  const std::string recon = Phantom01() + "/bending/left_reconstruction.csv";
  const ToolRun run =
      RunTool(LIBSPINE_SPINE_SCORE,
              dir_ + "/ik_full --reference " + recon + " --out " + dir_ + "/score_ik --no-shape",
              dir_ + "/score_ik_stderr.txt");
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const json score = ReadJson(dir_ + "/score_ik/score.json");
  EXPECT_EQ(score["prediction"]["kind"], "ik-frame");
  EXPECT_EQ(score["prediction"]["frame"], best_frame);
  EXPECT_NE(score["prediction"]["frame_rule"].get<std::string>().find("closest of 401 solved"),
            std::string::npos);
  // The avatar driven by the markers against the film's reconstruction
  // (Table 3's setting): within the paper's 3D error (10.7 mm "All").
  const json& all = score["table"][kNumVertebrae];
  EXPECT_LT(all["cells"]["3D Distance_mm"]["mae"].get<double>(), 10.7);
  // --frame picks a frame; a frame the trial lacks, --frame for a bend
  // prediction, or an IK prediction without a film to match are bad input.
  ASSERT_EQ(RunTool(LIBSPINE_SPINE_SCORE,
                    dir_ + "/ik_full --reference " + recon + " --frame 1 --out " + dir_ +
                        "/score_f1 --no-shape",
                    dir_ + "/score_f1_stderr.txt")
                .exit_code,
            0);
  EXPECT_EQ(ReadJson(dir_ + "/score_f1/score.json")["prediction"]["frame"], 1);
  EXPECT_EQ(RunTool(LIBSPINE_SPINE_SCORE,
                    dir_ + "/ik_full --reference " + recon + " --frame 99999 --out " + dir_ +
                        "/never --no-shape",
                    dir_ + "/never_stderr.txt")
                .exit_code,
            2);
  EXPECT_FALSE(fs::exists(dir_ + "/never"));
}

// spine-ik streams its tables; they are the bytes of the whole-trial path
// (ReadTrc, RunIkTrial and the tables as strings), and result.json's
// numbers are the in-memory run's.
TEST_F(AvatarTools, SpineIkTablesAreTheBytesOfTheInMemoryPath) {
  ASSERT_EQ(ik_run_.exit_code, 0) << ik_run_.stderr_text;
  const AvatarFile avatar = ReadAvatarFile(dir_ + "/avatar/avatar.json");
  const AvatarModel model = MakeAvatarModel(avatar);
  const MarkerTrial trial = ReadTrc(dir_ + "/short.trc");
  IkTrialRunOptions options;
  options.ik = avatar.ik_options;
  const IkTrialRun run = RunIkTrial(model, trial, options);
  EXPECT_EQ(testing::Slurp(dir_ + "/ik/poses.csv"), IkPosesToCsv(model, trial, run));
  EXPECT_EQ(testing::Slurp(dir_ + "/ik/poses.sto"), IkPosesToSto(model, trial, run));
  EXPECT_EQ(testing::Slurp(dir_ + "/ik/marker_errors.csv"), IkMarkerErrorsToCsv(model, trial, run));
  const json r = ReadJson(dir_ + "/ik/result.json");
  EXPECT_EQ(r["frames_converged"], run.result.num_converged);
  EXPECT_EQ(r["mean_rms_mm"].get<double>(), units::MToMm(run.mean_rms_m));
  EXPECT_EQ(r["max_marker_error_mm"].get<double>(), units::MToMm(run.max_error_m));
  EXPECT_EQ(r["message"], run.result.message);
  EXPECT_EQ(r["frames_by_status"]["converged"], run.result.num_converged);
  EXPECT_EQ(r["frames_not_converged_unlisted"], 0);
  EXPECT_FALSE(fs::exists(dir_ + "/ik/" + IkTableWriter::kIkStoRowsFile));
}

// Progress lines from a given clock (never the time of the run): the clock
// is read once at the start, once a frame and once at the end; a line every
// 10 "seconds", then the last.
TEST_F(AvatarTools, RunIkStepPrintsProgressAnIntervalApartByItsClock) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  std::vector<std::string> lines;
  IkStepOptions options;
  options.progress = [&](const std::string& line) { lines.push_back(line); };
  options.progress_interval_s = 10.0;
  double now_s = 0.0;
  options.clock_s = [&]() { return now_s++; };
  OutputPolicy policy;
  policy.tool = "spine-ik";
  const IkStepResult step = RunIkStep(dir_ + "/avatar/avatar.json", dir_ + "/short.trc", options,
                                      dir_ + "/ik_progress", policy);
  EXPECT_TRUE(step.Succeeded());
  EXPECT_EQ(step.summary.num_frames, kTrialFrames);
  ASSERT_EQ(lines.size(), 11u);
  EXPECT_EQ(lines[0], "frames 10 of 100 (10%), 1 frames/s, 1 min 30 s left");
  EXPECT_EQ(lines[9], "frames 100 of 100 (100%), 1 frames/s");
  EXPECT_EQ(lines[10], "frames 100 of 100 (100%) in 1 min 41 s, 1 frames/s");
  // The same tables as the tool's run.
  EXPECT_EQ(testing::Slurp(dir_ + "/ik_progress/poses.csv"),
            testing::Slurp(dir_ + "/ik/poses.csv"));
}

TEST_F(AvatarTools, SpineIkProgressLinesAtEveryFrameWithIntervalZeroNoneWithQuiet) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  auto progress_lines = [](const std::string& text) {
    int n = 0;
    for (std::size_t at = text.find("spine-ik: frames "); at != std::string::npos;
         at = text.find("spine-ik: frames ", at + 1))
      ++n;
    return n;
  };
  const std::string args = dir_ + "/avatar/avatar.json --markers " + dir_ + "/short.trc --out ";
  const ToolRun every = RunTool(LIBSPINE_SPINE_IK, args + dir_ + "/ik_every --progress-interval 0",
                                dir_ + "/every_stderr.txt");
  ASSERT_EQ(every.exit_code, 0) << every.stderr_text;
  EXPECT_EQ(progress_lines(every.stderr_text), kTrialFrames + 1) << every.stderr_text;
  EXPECT_NE(every.stderr_text.find("spine-ik: frames 50 of 100 (50%)"), std::string::npos);
  EXPECT_NE(every.stderr_text.find("spine-ik: frames 100 of 100 (100%) in "), std::string::npos);
  const ToolRun quiet =
      RunTool(LIBSPINE_SPINE_IK, args + dir_ + "/ik_quiet --progress-interval 0 --quiet",
              dir_ + "/quiet_stderr.txt");
  ASSERT_EQ(quiet.exit_code, 0) << quiet.stderr_text;
  EXPECT_EQ(progress_lines(quiet.stderr_text), 0) << quiet.stderr_text;
  EXPECT_NE(quiet.stderr_text.find("100 of 100 frames converged"), std::string::npos);
  EXPECT_EQ(RunTool(LIBSPINE_SPINE_IK, args + dir_ + "/ik_neg --progress-interval -1",
                    dir_ + "/neg_stderr.txt")
                .exit_code,
            2);
}

// A bad row deep in the trial is found when it is reached: exit 2 naming
// its line and column, nothing written.
TEST_F(AvatarTools, SpineIkRefusesABadRowMidTrialAndWritesNothing) {
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  std::vector<std::string> lines = ReadLines(dir_ + "/short.trc");
  ASSERT_GT(lines.size(), 60u);
  // Frame 50 is line 56 (5 header lines, a blank line); its 5th cell is T1_mid's Z.
  std::vector<std::string> cells = SplitCells(lines[55], '\t');
  ASSERT_EQ(cells[0], "50");
  cells[4] = "12.3.4";
  std::string row;
  for (std::size_t c = 0; c < cells.size(); ++c) row += (c ? "\t" : "") + cells[c];
  lines[55] = row;
  const std::string trc = dir_ + "/bad_row.trc";
  {
    std::ofstream out(trc);
    for (const std::string& line : lines) out << line << "\n";
  }
  const ToolRun run =
      RunTool(LIBSPINE_SPINE_IK,
              dir_ + "/avatar/avatar.json --markers " + trc + " --out " + dir_ + "/ik_bad_row",
              dir_ + "/bad_row_stderr.txt");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find(trc + ": line 56, column 5 (T1_mid Z): expected a number"),
            std::string::npos)
      << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir_ + "/ik_bad_row"));
  for (const auto& e : fs::directory_iterator(dir_))
    EXPECT_EQ(e.path().filename().string().rfind(".ik_bad_row", 0), std::string::npos) << e.path();
}

// Peak resident memory of a spine-ik process (wait4's ru_maxrss), MB.
double PeakRssOfSpineIk(const std::vector<std::string>& args, const std::string& err_file,
                        int* exit_code) {
  std::vector<std::string> argv = {LIBSPINE_SPINE_IK};
  argv.insert(argv.end(), args.begin(), args.end());
  std::vector<char*> c_argv;
  for (std::string& a : argv) c_argv.push_back(a.data());
  c_argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!std::freopen(err_file.c_str(), "w", stderr)) ::_exit(127);
    ::execv(c_argv[0], c_argv.data());
    ::_exit(127);
  }
  int status = 0;
  struct rusage usage = {};
  ::wait4(pid, &status, 0, &usage);
  *exit_code = WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  return usage.ru_maxrss / 1024.0;  // kB on Linux
}

// Memory independent of the trial's length: phantom01's trial played forward
// and back to N and 4N frames; the peak RSS of the longer run is within
// 20 MB of the shorter's (the whole-trial path grows by ~7.2 kB a frame,
// 108 MB over these 15,000 frames; docs/ik.md, "Long trials").
TEST_F(AvatarTools, SpineIkPeakMemoryDoesNotGrowWithTheTrialsLength) {
#if defined(__SANITIZE_ADDRESS__)
  // AddressSanitizer holds freed memory in quarantine (up to 256 MB), so
  // the peak RSS measures the sanitizer (it grew 96 MB here, no leak
  // reported); LeakSanitizer checks the memory in that build instead.
  GTEST_SKIP() << "peak RSS is not the program's under AddressSanitizer";
#endif
  ASSERT_EQ(avatar_run_.exit_code, 0) << avatar_run_.stderr_text;
  constexpr int kN = 5000;
  constexpr double kMaxGrowth_MB = 20.0;
  double peak_MB[2] = {0.0, 0.0};
  for (int k = 0; k < 2; ++k) {
    const int frames = k == 0 ? kN : 4 * kN;
    const std::string trc = dir_ + "/long_" + std::to_string(frames) + ".trc";
    testing::WriteBackAndForthTrc(Phantom01() + "/trials/lateral_bending.trc", frames, trc);
    const std::string out = dir_ + "/ik_long_" + std::to_string(frames);
    int exit_code = -1;
    peak_MB[k] = PeakRssOfSpineIk(
        {dir_ + "/avatar/avatar.json", "--markers", trc, "--out", out, "--snapshot", "--quiet"},
        out + "_stderr.txt", &exit_code);
    ASSERT_EQ(exit_code, 0) << testing::Slurp(out + "_stderr.txt");
    const json r = ReadJson(out + "/result.json");
    EXPECT_EQ(r["frames"], frames);
    EXPECT_EQ(r["frames_converged"], frames);
    std::ifstream sto(out + "/poses.sto");
    std::string line;
    for (int i = 0; i < 3; ++i) std::getline(sto, line);
    EXPECT_EQ(line, "nRows=" + std::to_string(frames));
    for (const char* f : {"marker_rms.png", "marker_rms.svg", "angles.png", "angles.svg",
                          "apex_lateral_bending.png", "apex_axial_rotation.png", "filmstrip.png"})
      EXPECT_TRUE(fs::exists(out + "/" + f)) << f;
    const RgbaImage strip = ReadPng(out + "/filmstrip.png");
    EXPECT_EQ(strip.width, 6 * 256);
    EXPECT_EQ(strip.height, 512);
    std::cerr << frames << " frames: peak RSS " << peak_MB[k] << " MB, "
              << r["frames_per_second"].get<double>() << " frames/s\n";
    fs::remove_all(out);
    fs::remove(trc);
  }
  RecordProperty("peak_rss_N_MB", std::to_string(peak_MB[0]));
  RecordProperty("peak_rss_4N_MB", std::to_string(peak_MB[1]));
  EXPECT_LT(peak_MB[1] - peak_MB[0], kMaxGrowth_MB)
      << "peak RSS " << peak_MB[0] << " MB at " << kN << " frames, " << peak_MB[1] << " MB at "
      << 4 * kN;
}

TEST_F(AvatarTools, SpineAvatarMissingPatientIsBadInput) {
  const ToolRun run =
      RunTool(LIBSPINE_SPINE_AVATAR, dir_ + "/no_such_patient --out " + dir_ + "/avatar_bad",
              dir_ + "/missing_stderr.txt");
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir_ + "/avatar_bad"));
}

}  // namespace
}  // namespace spine
