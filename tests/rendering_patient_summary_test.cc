// The patient summary page: its size, its text, its vector PDF and its caveats.
#include "rendering/patient_summary.h"

#include <gtest/gtest.h>

#include <cmath>

#include "personalisation/flexibility.h"

namespace spine {
namespace {

PatientSummary Summary() {
  PatientSummary s;
  s.patient_id = "P-017";
  s.software = "libspine test";
  s.bend_coronal[0] = RgbaImage(192, 256, Rgba8{200, 180, 150, 255});
  s.bend_caption[0] = "left bend, personalised model";
  PersonalisationResult r;
  for (int k = 0; k < 3; ++k) {
    SegmentFit& f = r.segments[k];
    f.kind = static_cast<SegmentKind>(k);
    f.fitted = true;
    f.alpha = k == 0 ? 10.0 : 0.5;
    f.alpha_low = k == 0 ? 0.0 : 0.4;
    f.alpha_high = k == 0 ? std::numeric_limits<double>::infinity() : 0.62;
    f.at_bound = k == 0;
    f.flexibility = k == 0 ? Flexibility::kUndetermined : Flexibility::kFlexible;
  }
  s.personalisation = r;
  s.avatar_marker_before_m = 3.6e-3;
  s.avatar_marker_after_m = 1.0e-3;
  s.ik_error_m[0] = std::vector<double>(kNumVertebrae, 2.5e-3);
  s.ik_trial = "lateral_bending.trc";
  s.ik_frames = 401;
  s.ik_frames_solved = 399;
  s.named_effects = "none";
  return s;
}

double InkIn(const RgbaImage& image, int x0, int y0, int x1, int y1) {
  double ink = 0.0;
  for (int y = y0; y < y1; ++y) {
    for (int x = x0; x < x1; ++x) ink += 1.0 - image.At(x, y).g / 255.0;
  }
  return ink;
}

TEST(PatientSummary, CaveatsSayWhatTheDataLeaveOpen) {
  const std::vector<std::string> c = SummaryCaveats(Summary());
  ASSERT_EQ(c.size(), 4u);
  EXPECT_NE(c[0].find("LT: the films do not decide"), std::string::npos);
  EXPECT_NE(c[1].find("LT: α = 10 sits at a bound"), std::string::npos);
  EXPECT_NE(c[2].find("2 of 401 frames were not solved"), std::string::npos);
  EXPECT_NE(c[3].find("not scored against the right film"), std::string::npos);
  PatientSummary bare;
  bare.patient_id = "P-018";
  const std::vector<std::string> b = SummaryCaveats(bare);
  EXPECT_NE(b[0].find("personalisation was not run"), std::string::npos);
  EXPECT_EQ(b.size(), 4u);  // stiffness, IK, avatar, discovery
}

TEST(PatientSummary, APageOfA4WithTitleChartsAndSnapshot) {
  const Figure page = DrawPatientSummary(Summary());
  EXPECT_EQ(page.width_px(), 842);
  EXPECT_EQ(page.height_px(), 595);
  const RgbaImage png = page.Rasterise(kSummaryPngScale);
  EXPECT_EQ(png.width, 1684);
  EXPECT_EQ(png.height, 1190);
  // The title's ink sits top left; the snapshot's colour where it was placed.
  const PixelRect title =
      TextRect("Patient summary: P-017", 20.0, 16.0, {17.0, true}, TextAnchor::kTopLeft);
  EXPECT_GT(InkIn(png, 2 * title.x0, 2 * title.y0, 2 * title.x1, 2 * title.y1),
            0.1 * 4.0 * title.width() * title.height());
  EXPECT_EQ(png.At(2 * 60, 2 * 100), (Rgba8{200, 180, 150, 255}));
  // The right snapshot is missing: its place says so instead of the image.
  EXPECT_EQ(png.At(2 * 230, 2 * 100), (Rgba8{255, 255, 255, 255}));
  // The alpha chart and the IK profile are on the page (column 2 is inked).
  EXPECT_GT(InkIn(png, 2 * 330, 2 * 60, 2 * 610, 2 * 240), 2000.0);
  EXPECT_GT(InkIn(png, 2 * 330, 2 * 260, 2 * 610, 2 * 440), 2000.0);
}

TEST(PatientSummary, PdfIsOneVectorPageAndDeterministic) {
  const std::string pdf = DrawPatientSummary(Summary()).EncodePdf();
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 842 595 ]"), std::string::npos);
  size_t pages = 0;
  for (size_t i = pdf.find("/Type /Page"); i != std::string::npos;
       i = pdf.find("/Type /Page", i + 1)) {
    pages += pdf.compare(i, 12, "/Type /Pages") != 0;
  }
  EXPECT_EQ(pages, 1u);
  EXPECT_NE(pdf.find("/Font"), std::string::npos);  // text as text, not pixels
  EXPECT_EQ(DrawPatientSummary(Summary()).EncodePdf(), pdf);
}

}  // namespace
}  // namespace spine
