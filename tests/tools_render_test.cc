// spine-render as a user runs it: on the result of spine-bend, headless.
#include <gtest/gtest.h>

#include <sys/wait.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <regex>
#include <utility>
#include <vector>

#include "core/units.h"
#include "io/bend_result_poses.h"
#include "io/patient_json.h"
#include "rendering/png_reader.h"
#include "test_support.h"

namespace spine {
namespace {

namespace fs = std::filesystem;
using testing::ToolRun;

ToolRun RunCommand(const std::string& tool, const std::string& args, const std::string& dir) {
  const std::string err = dir + "/stderr.txt";
  // No display: the renderer must not need one.
  const std::string cmd =
      "env -u DISPLAY -u WAYLAND_DISPLAY " + tool + " " + args + " 2> " + err + " > /dev/null";
  const int status = std::system(cmd.c_str());
  std::ifstream in(err);
  return {WEXITSTATUS(status), std::string(std::istreambuf_iterator<char>(in), {})};
}

ToolRun Render(const std::string& args, const std::string& dir) {
  return RunCommand(LIBSPINE_SPINE_RENDER, args, dir);
}

std::string Read(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// One spine-bend result per side, shared by the tests.
class SpineRender : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    work_ = testing::MakeTempDir("render-tool");
    for (const std::string side : {"left", "right"}) {
      const ToolRun run = RunCommand(
          LIBSPINE_SPINE_BEND,
          testing::ExamplePatientDir() + " --side " + side + " --out " + work_ + "/" + side, work_);
      ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(work_); }
  static std::string Result(const std::string& side) { return work_ + "/" + side + "/result.json"; }
  static std::string work_;
};
std::string SpineRender::work_;

// Centroid column of the non-background pixels in rows [y0, y1).
double InkCentroidX(const RgbaImage& image, int y0, int y1) {
  double sum = 0.0;
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < image.width; ++x) {
      if (image.At(x, y) == Rgba8{255, 255, 255, 255}) continue;
      sum += x + 0.5;
      ++n;
    }
  }
  return n > 0 ? sum / n : -1.0;
}

TEST_F(SpineRender, EveryViewWritesAPngOfTheRequestedSize) {
  for (const std::string view : {"coronal", "sagittal", "axial", "perspective"}) {
    const std::string out = work_ + "/" + view + ".png";
    const ToolRun run = Render(
        Result("left") + " --view " + view + " --out " + out + " --width 240 --height 320", work_);
    ASSERT_EQ(run.exit_code, 0) << view << ": " << run.stderr_text;
    const RgbaImage image = ReadPng(out);
    EXPECT_EQ(image.width, 240) << view;
    EXPECT_EQ(image.height, 320) << view;
    EXPECT_GT(InkCentroidX(image, 0, 320), 0.0) << view << ": blank image";
  }
}

// Centroid column of the bone-coloured pixels (the bent spine and the
// pelvis; not the blue standing spine, the black text or the white page) in
// rows [y0, y1) and columns [0, x1).
double BoneCentroidX(const RgbaImage& image, int y0, int y1, int x1) {
  double sum = 0.0;
  int n = 0;
  for (int y = y0; y < y1; ++y) {
    for (int x = 0; x < x1; ++x) {
      const Rgba8 c = image.At(x, y);
      if (c.r < c.b + 40 || c.r < 100) continue;
      sum += x + 0.5;
      ++n;
    }
  }
  return n > 0 ? sum / n : -1.0;
}

TEST_F(SpineRender, BendingTowardTheLeftShowsT1OnTheImageLeft) {
  // Below the title band, the upper rows hold T1 (bent and, translucent,
  // standing; the legend at the right is left out); rows at two thirds of
  // the height L5 and the pelvis, which do not move. A left bending moves T1
  // toward the patient's left: the image left in the PA coronal view.
  double shift[2];
  int k = 0;
  for (const std::string side : {"left", "right"}) {
    const std::string out = work_ + "/" + side + "-coronal.png";
    const ToolRun run =
        Render(Result(side) + " --out " + out + " --no-labels --width 300 --height 400", work_);
    ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
    const RgbaImage image = ReadPng(out);
    shift[k++] = BoneCentroidX(image, 30, 120, 200) - BoneCentroidX(image, 250, 290, 300);
  }
  // At ~300 px/m an 18-degree bending moves T1 by ~100 mm, ~30 px; 10 px is
  // far outside the rasterisation noise yet far below the expected shift.
  EXPECT_LT(shift[0], -10.0) << "left bending";
  EXPECT_GT(shift[1], shift[0] + 10.0) << "right bending";
}

TEST_F(SpineRender, BendResultIsDrawnAsSpineBendSnapshotDrawsIt) {
  // spine-bend --snapshot draws from the live model; spine-render from the
  // files it wrote (poses at 10 significant digits): the same scene.
  const std::string dir = testing::MakeTempDir("render-snapshot");
  ToolRun run = RunCommand(
      LIBSPINE_SPINE_BEND,
      testing::ExamplePatientDir() + " --side left --snapshot --out " + dir + "/bend", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  run = Render(dir + "/bend --width 768 --height 1084 --out " + dir + "/coronal.png", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const RgbaImage snapshot = ReadPng(dir + "/bend/coronal.png");
  const RgbaImage rendered = ReadPng(dir + "/coronal.png");
  ASSERT_EQ(snapshot.width, rendered.width);
  ASSERT_EQ(snapshot.height, rendered.height);
  int differ = 0;
  for (int y = 0; y < snapshot.height; ++y) {
    for (int x = 0; x < snapshot.width; ++x) differ += snapshot.At(x, y) != rendered.At(x, y);
  }
  // The pelvis saved is the patient's (result.json keeps 0.1 um).
  const BendResultPoses poses = ReadBendResultPoses(dir + "/bend/result.json");
  const Patient patient = ReadPatient(testing::ExamplePatientDir() + "/patient.json");
  ASSERT_TRUE(poses.pelvis.has_value());
  EXPECT_LT((poses.pelvis->iliac_crest_left - patient.pelvis.iliac_crest_left).norm(), 1e-7);
  EXPECT_LT((poses.pelvis->acetabulum_right - patient.pelvis.acetabulum_right).norm(), 1e-7);
  EXPECT_NEAR(units::RadToDeg(poses.amplitude_rad), units::RadToDeg(poses.target_amplitude_rad),
              1e-6);
  ASSERT_TRUE(poses.segments[0].has_value() && poses.bent_ferguson_rad[0].has_value());
  // Read-back rounding moves a few edge pixels at most.
  EXPECT_LT(differ, snapshot.width * snapshot.height / 1000) << differ << " pixels differ";
  // The title is there: ink centred in the band above the render.
  EXPECT_NEAR(InkCentroidX(rendered, 0, 60), 384.0, 40.0);

  // A result without the pelvis (written before it was saved) is drawn
  // without it; a malformed pelvis is refused naming the field.
  const std::string json_path = dir + "/bend/result.json";
  const std::string text = Read(json_path);
  const std::string no_pelvis = std::regex_replace(text, std::regex("\"pelvis\": \\{[^}]*\\},"), "",
                                                   std::regex_constants::format_first_only);
  ASSERT_NE(no_pelvis, text);
  std::ofstream(json_path) << no_pelvis;
  run = Render(dir + "/bend --width 768 --height 1084 --out " + dir + "/no_pelvis.png", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const RgbaImage without = ReadPng(dir + "/no_pelvis.png");
  differ = 0;
  for (int y = 0; y < snapshot.height; ++y) {
    for (int x = 0; x < snapshot.width; ++x) differ += without.At(x, y) != rendered.At(x, y);
  }
  // No pelvis mesh, and the spine framed alone.
  EXPECT_GT(differ, snapshot.width * snapshot.height / 20);
  std::ofstream(json_path) << std::regex_replace(
      text, std::regex("\"iliac_crest_left_G_mm\": \\[[^\\]]*\\]"),
      "\"iliac_crest_left_G_mm\": [1, \"x\", 3]", std::regex_constants::format_first_only);
  run = Render(dir + "/bend --out " + dir + "/bad.png", dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("model.pelvis.iliac_crest_left_G_mm"), std::string::npos)
      << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir + "/bad.png"));
  fs::remove_all(dir);
}

TEST_F(SpineRender, SameInputSameBytes) {
  const std::string a = work_ + "/a.png", b = work_ + "/b.png";
  ASSERT_EQ(
      Render(Result("left") + " --view perspective --out " + a + " --width 200 --height 200", work_)
          .exit_code,
      0);
  ASSERT_EQ(
      Render(Result("left") + " --view perspective --out " + b + " --width 200 --height 200", work_)
          .exit_code,
      0);
  EXPECT_EQ(Read(a), Read(b));
  EXPECT_EQ(Read(a).substr(1, 3), "PNG");
}

TEST_F(SpineRender, BadInputExitsTwoNamingTheProblemAndWritesNothing) {
  const std::string dir = testing::MakeTempDir("render-bad");
  fs::copy(work_ + "/left", dir + "/result", fs::copy_options::recursive);
  const std::string out = dir + "/out.png";
  std::ofstream(out) << "previous";

  ToolRun run = Render(dir + "/missing.json --out " + out, dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("missing.json"), std::string::npos) << run.stderr_text;

  run = Render(dir + "/result/result.json --view frontal --out " + out, dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("frontal"), std::string::npos) << run.stderr_text;

  run = Render(dir + "/result/result.json --width 0 --out " + out, dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;

  const std::string csv = dir + "/result/poses.csv";
  const std::string text = Read(csv);
  std::ofstream(csv) << std::regex_replace(text, std::regex("T4,bent,[-0-9.e]+"), "T4,bent,nan?",
                                           std::regex_constants::format_first_only);
  run = Render(dir + "/result/result.json --out " + out, dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("poses.csv"), std::string::npos) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("x_mm"), std::string::npos) << run.stderr_text;
  EXPECT_EQ(Read(out), "previous");  // untouched

  std::ofstream(csv) << text;
  run = Render(dir + "/result/result.json --out " + dir + "/no/such/folder/out.png", dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("no/such/folder/out.png"), std::string::npos) << run.stderr_text;
  EXPECT_FALSE(fs::exists(dir + "/no"));

  // An existing file is replaced only with --overwrite.
  run = Render(dir + "/result/result.json --out " + out, dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("--overwrite"), std::string::npos) << run.stderr_text;
  EXPECT_EQ(Read(out), "previous");
  run = Render(dir + "/result/result.json --out " + out + " --overwrite", dir);
  EXPECT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_EQ(Read(out).substr(1, 3), "PNG");
  // Only the finished file: no temporary left beside it.
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir))
    entries += e.path().filename().string()[0] == '.';
  EXPECT_EQ(entries, 0);
  fs::remove_all(dir);
}

// Every other result kind: a spine-ik output (one frame, a filmstrip), a
// spine-avatar output and a spine-score output of the bundled phantom.
class SpineRenderKinds : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    work_ = testing::MakeTempDir("render-kinds");
    const std::string patient = testing::SourceDir() + "/share/examples/phantom01";
    for (const auto& [tool, args] : std::vector<std::pair<std::string, std::string>>{
             {LIBSPINE_SPINE_AVATAR, patient + " --out " + work_ + "/avatar"},
             {LIBSPINE_SPINE_IK, work_ + "/avatar/avatar.json --markers " + patient +
                                     "/trials/lateral_bending.trc --out " + work_ + "/ik"},
             {LIBSPINE_SPINE_SCORE, work_ + "/ik --reference " + patient +
                                        "/bending/left_reconstruction.csv --no-shape --out " +
                                        work_ + "/score"},
             {LIBSPINE_SPINE_PERSONALIZE, patient + " --out " + work_ + "/personalize"}}) {
      const ToolRun run = RunCommand(tool, args, work_);
      ASSERT_EQ(run.exit_code, 0) << tool << ": " << run.stderr_text;
    }
  }
  static void TearDownTestSuite() { fs::remove_all(work_); }
  static std::string work_;
};
std::string SpineRenderKinds::work_;

// Pixels of `image` in columns [x0, x1) that are not the white background.
int Ink(const RgbaImage& image, int x0, int x1) {
  int n = 0;
  for (int y = 0; y < image.height; ++y) {
    for (int x = x0; x < x1; ++x) n += !(image.At(x, y) == Rgba8{255, 255, 255, 255});
  }
  return n;
}

TEST_F(SpineRenderKinds, IkFrameFilmstripAvatarAndScoreAreDrawn) {
  const std::string dir = testing::MakeTempDir("render-kinds-out");
  // One IK frame: by default the frame of largest bending amplitude.
  ToolRun run = Render(work_ + "/ik --out " + dir + "/ik.png", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("(ik-frame): frame "), std::string::npos) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("largest bending amplitude"), std::string::npos);
  run = Render(work_ + "/ik --frame 1 --out " + dir + "/ik1.png", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_NE(Read(dir + "/ik.png"), Read(dir + "/ik1.png"));  // another pose
  EXPECT_EQ(Render(work_ + "/ik --frame 99999 --out " + dir + "/no.png", dir).exit_code, 2);
  EXPECT_FALSE(fs::exists(dir + "/no.png"));

  // A filmstrip of 4 frames at one scale: 4 panels of 256 px, each inked,
  // the bent ones unlike the first.
  run =
      Render(work_ + "/ik --filmstrip 4 --width 1024 --height 512 --out " + dir + "/film.png", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const RgbaImage film = ReadPng(dir + "/film.png");
  ASSERT_EQ(film.width, 1024);
  ASSERT_EQ(film.height, 512);
  for (int k = 0; k < 4; ++k) EXPECT_GT(Ink(film, 256 * k, 256 * (k + 1)), 2000) << "panel " << k;
  int differing = 0;
  for (int y = 0; y < 512; ++y) {
    for (int x = 0; x < 256; ++x) differing += !(film.At(x, y) == film.At(256 + x, y));
  }
  EXPECT_GT(differing, 1000);

  // A sequence of 3 frames: numbered whole images in a folder of its own,
  // each inked, the last bent unlike the first; a second --sequence with
  // --filmstrip is refused.
  run = Render(work_ + "/ik --sequence 3 --width 256 --height 384 --out " + dir + "/seq", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("(ik-sequence)"), std::string::npos) << run.stderr_text;
  std::vector<RgbaImage> seq;
  for (const char* f : {"frame_0001.png", "frame_0002.png", "frame_0003.png"}) {
    seq.push_back(ReadPng(dir + "/seq/" + f));
    ASSERT_EQ(seq.back().width, 256) << f;
    ASSERT_EQ(seq.back().height, 384) << f;
    EXPECT_GT(Ink(seq.back(), 0, 256), 1000) << f;
  }
  EXPECT_FALSE(fs::exists(dir + "/seq/frame_0004.png"));
  EXPECT_NE(seq[0].pixels, seq[2].pixels);
  EXPECT_EQ(Render(work_ + "/ik --sequence 3 --filmstrip 2 --out " + dir + "/seq2", dir).exit_code,
            2);
  EXPECT_FALSE(fs::exists(dir + "/seq2"));

  // The avatar: vertebra meshes and skin fill much of the image.
  run = Render(work_ + "/avatar --out " + dir + "/avatar.png", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  const RgbaImage avatar = ReadPng(dir + "/avatar.png");
  EXPECT_GT(Ink(avatar, 0, avatar.width), avatar.width * avatar.height / 4);

  // A score: predicted over reference; the same bytes twice.
  run = Render(work_ + "/score --out " + dir + "/score.png", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("(score)"), std::string::npos) << run.stderr_text;
  run = Render(work_ + "/score/score.json --out " + dir + "/score2.png", dir);
  ASSERT_EQ(run.exit_code, 0) << run.stderr_text;
  EXPECT_EQ(Read(dir + "/score.png"), Read(dir + "/score2.png"));

  // A result it does not draw: exit 2 naming the format, nothing written.
  run = Render(work_ + "/personalize --out " + dir + "/p.png", dir);
  EXPECT_EQ(run.exit_code, 2) << run.stderr_text;
  EXPECT_NE(run.stderr_text.find("libspine-personalize-result"), std::string::npos);
  EXPECT_FALSE(fs::exists(dir + "/p.png"));
  fs::remove_all(dir);
}

TEST_F(SpineRender, HelpAndVersion) {
  EXPECT_EQ(Render("--help", work_).exit_code, 0);
  EXPECT_EQ(Render("--version", work_).exit_code, 0);
  EXPECT_EQ(Render("", work_).exit_code, 2);
}

}  // namespace
}  // namespace spine
