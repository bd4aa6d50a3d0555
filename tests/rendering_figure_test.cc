// Figure: Cairo drawing, real text, and its PNG, SVG and PDF outputs.
#include "rendering/figure.h"

#include <gtest/gtest.h>

#include <cmath>
#include <string>
#include <vector>

namespace spine {
namespace {

constexpr double kPi = 3.14159265358979323846;
const Rgba kWhite{1, 1, 1, 1};
const Rgba kBlack{0, 0, 0, 1};

// Ink of a pixel on white: 0 (white) to 1 (black), from the red channel.
double Ink(const RgbaImage& image, int x, int y) { return 1.0 - image.At(x, y).r / 255.0; }

double InkIn(const RgbaImage& image, const PixelRect& r) {
  double ink = 0.0;
  for (int y = std::max(0, static_cast<int>(std::floor(r.y0)));
       y < std::min(image.height, static_cast<int>(std::ceil(r.y1))); ++y) {
    for (int x = std::max(0, static_cast<int>(std::floor(r.x0)));
         x < std::min(image.width, static_cast<int>(std::ceil(r.x1))); ++x) {
      ink += Ink(image, x, y);
    }
  }
  return ink;
}

double TotalInk(const RgbaImage& image) {
  return InkIn(image,
               {0.0, 0.0, static_cast<double>(image.width), static_cast<double>(image.height)});
}

TEST(Figure, AlignedRectanglesPaintExactlyTheirPixels) {
  Figure fig(20, 20, kWhite);
  fig.FillRect({2.0, 3.0, 7.0, 5.0}, kBlack);
  const RgbaImage image = fig.Rasterise();
  EXPECT_EQ(image.At(2, 3), (Rgba8{0, 0, 0, 255}));
  EXPECT_EQ(image.At(6, 4), (Rgba8{0, 0, 0, 255}));
  EXPECT_EQ(image.At(7, 3), (Rgba8{255, 255, 255, 255}));
  EXPECT_EQ(image.At(2, 5), (Rgba8{255, 255, 255, 255}));
  EXPECT_NEAR(TotalInk(image), 10.0, 1e-9);
}

TEST(Figure, AntialiasedShapesCoverTheirArea) {
  // Coverage is anti-aliased: the summed ink equals the shape's area.
  Figure disc(100, 100, kWhite);
  disc.FillDisc({50.3, 49.6}, 10.0, kBlack);
  EXPECT_NEAR(TotalInk(disc.Rasterise()), kPi * 100.0, 0.01 * kPi * 100.0);
  Figure line(100, 100, kWhite);
  line.DrawLine({10.0, 50.0}, {90.0, 50.0}, 3.0, kBlack);  // 80 x 3 plus two half discs
  EXPECT_NEAR(TotalInk(line.Rasterise()), 80.0 * 3.0 + kPi * 1.5 * 1.5, 0.02 * 247.0);
  Figure gap(100, 100, kWhite);
  const double nan = std::nan("");
  gap.DrawPolyline({{10.0, 50.0}, {40.0, 50.0}, {nan, nan}, {60.0, 50.0}, {90.0, 50.0}}, 2.0,
                   kBlack);
  const RgbaImage g = gap.Rasterise();
  EXPECT_EQ(Ink(g, 50, 50), 0.0);  // the NaN breaks the line
  EXPECT_GT(Ink(g, 30, 50), 0.9);
  EXPECT_GT(Ink(g, 70, 50), 0.9);
}

TEST(Figure, TextInksItsBoxAndNothingElse) {
  const Font font{20.0, false};
  const std::string text = "Ferguson angle (°) α χ² T_{1}";
  Figure fig(400, 100, kWhite);
  fig.DrawText(text, 200.0, 50.0, font, kBlack, TextAnchor::kCentre);
  const RgbaImage image = fig.Rasterise();
  const PixelRect box = TextRect(text, 200.0, 50.0, font, TextAnchor::kCentre);
  EXPECT_NEAR(box.x0 + box.x1, 400.0, 1e-9);  // centred
  EXPECT_NEAR(box.y0 + box.y1, 100.0, 1e-9);
  // DejaVu Sans: ascent + descent is 1.164 em.
  EXPECT_NEAR(box.height(), 1.164 * 20.0, 0.05 * 20.0);
  const double inside = InkIn(image, box);
  EXPECT_GT(inside, 0.08 * box.width() * box.height());  // glyphs, not an empty box
  EXPECT_NEAR(TotalInk(image), inside, 0.01 * inside);   // nothing outside the box
}

TEST(Figure, TextMeasuresLikeTheFontAndMarkupShrinksScripts) {
  const Font font{16.0, false};
  EXPECT_GT(MeasureText("W", font).width_px, 2.0 * MeasureText("i", font).width_px);
  EXPECT_NEAR(MeasureText("x", {32.0, false}).width_px, 2.0 * MeasureText("x", font).width_px,
              1e-6);
  // "T_{1}" sets the 1 at 0.7 of the size: narrower than "T1".
  const double plain = MeasureText("T1", font).width_px;
  const double script = MeasureText("T_{1}", font).width_px;
  EXPECT_NEAR(plain - script, 0.3 * MeasureText("1", font).width_px, 1e-6);
  // A '_' without a brace is literal.
  EXPECT_GT(MeasureText("a_b", font).width_px, MeasureText("ab", font).width_px);
  EXPECT_GT(MeasureText("Bold", {16.0, true}).width_px, MeasureText("Bold", font).width_px);
}

TEST(Figure, UpwardTextSwapsItsBox) {
  const Font font{18.0, false};
  Figure fig(100, 300, kWhite);
  fig.DrawText("Z (mm)", 20.0, 150.0, font, kBlack, TextAnchor::kCentreLeft,
               TextDirection::kUpward);
  const PixelRect box =
      TextRect("Z (mm)", 20.0, 150.0, font, TextAnchor::kCentreLeft, TextDirection::kUpward);
  EXPECT_NEAR(box.width(), MeasureText("Z (mm)", font).height_px, 1e-9);
  EXPECT_NEAR(box.height(), MeasureText("Z (mm)", font).width_px, 1e-9);
  EXPECT_NEAR(box.x0, 20.0, 1e-9);
  const RgbaImage image = fig.Rasterise();
  const double inside = InkIn(image, box);
  EXPECT_GT(inside, 20.0);
  EXPECT_NEAR(TotalInk(image), inside, 0.01 * inside);
}

TEST(Figure, DrawnOverAnImageKeepsItsPixels) {
  RgbaImage background(30, 30, Rgba8{10, 200, 30, 255});
  Figure fig(background);
  fig.FillRect({0.0, 0.0, 10.0, 10.0}, kBlack);
  const RgbaImage image = fig.Rasterise();
  EXPECT_EQ(image.At(20, 20), (Rgba8{10, 200, 30, 255}));
  EXPECT_EQ(image.At(5, 5), (Rgba8{0, 0, 0, 255}));
}

Figure Sample() {
  Figure fig(300, 200, kWhite);
  fig.FillRect({10, 10, 100, 60}, {0.0, 0.45, 0.70, 1.0});
  fig.DrawLine({10, 150}, {290, 120}, 2.0, kBlack);
  fig.DrawText("α = 0.24 (0.19–0.32)", 150, 100, {14.0, false}, kBlack, TextAnchor::kCentre);
  return fig;
}

// A minimal well-formedness check: every start tag closed in order, no
// stray '<'. Enough to catch broken output; not a validating parser.
bool WellFormedXml(const std::string& xml, std::string* error) {
  std::vector<std::string> open;
  size_t i = 0;
  while ((i = xml.find('<', i)) != std::string::npos) {
    const size_t end = xml.find('>', i);
    if (end == std::string::npos) {
      *error = "unclosed tag at " + std::to_string(i);
      return false;
    }
    const std::string tag = xml.substr(i + 1, end - i - 1);
    i = end + 1;
    if (tag.empty()) {
      *error = "empty tag";
      return false;
    }
    if (tag[0] == '?' || tag[0] == '!') continue;
    if (tag[0] == '/') {
      if (open.empty() || open.back() != tag.substr(1)) {
        *error = "</" + tag.substr(1) + "> closes " + (open.empty() ? "nothing" : open.back());
        return false;
      }
      open.pop_back();
      continue;
    }
    if (tag.back() == '/') continue;
    open.push_back(tag.substr(0, tag.find_first_of(" \t\n")));
  }
  if (!open.empty()) {
    *error = "<" + open.back() + "> never closed";
    return false;
  }
  return true;
}

size_t Count(const std::string& s, const std::string& what) {
  size_t n = 0;
  for (size_t i = s.find(what); i != std::string::npos; i = s.find(what, i + 1)) ++n;
  return n;
}

TEST(Figure, SvgIsWellFormedVectorAndDeterministic) {
  const std::string svg = Sample().EncodeSvg();
  std::string error;
  EXPECT_TRUE(WellFormedXml(svg, &error)) << error;
  EXPECT_NE(svg.find("<svg"), std::string::npos);
  EXPECT_NE(svg.find("width=\"300"), std::string::npos);
  EXPECT_EQ(svg.find("<image"), std::string::npos);  // vectors, not an embedded raster
  EXPECT_GT(Count(svg, "<path"), 3u);
  // The same drawing gives the same bytes, though cairo's ids count per process.
  EXPECT_EQ(Sample().EncodeSvg(), svg);
}

TEST(Figure, PdfHasItsPagesAndNoDate) {
  const Figure a = Sample();
  const Figure b(400, 300, kWhite);
  const std::string pdf = EncodePdf({&a, &b});
  EXPECT_EQ(pdf.rfind("%PDF-", 0), 0u);
  EXPECT_NE(pdf.find("%%EOF"), std::string::npos);
  EXPECT_EQ(Count(pdf, "/Type /Page") - Count(pdf, "/Type /Pages"), 2u);
  EXPECT_NE(pdf.find("/MediaBox [ 0 0 400 300 ]"), std::string::npos);
  EXPECT_EQ(pdf.find("/CreationDate"), std::string::npos);
  EXPECT_EQ(EncodePdf({&a, &b}), pdf);
}

TEST(Figure, PngIsDeterministic) {
  EXPECT_EQ(Sample().EncodePng(), Sample().EncodePng());
  EXPECT_EQ(Sample().EncodePng().substr(1, 3), "PNG");
}

}  // namespace
}  // namespace spine
