#include "rendering/figure.h"

#include <cairo-ft.h>
#include <cairo-pdf.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <ft2build.h>
#include FT_FREETYPE_H

#include <algorithm>
#include <cmath>
#include <map>
#include <mutex>
#include <regex>
#include <stdexcept>

#include "core/font_files.h"
#include "rendering/png_writer.h"

namespace spine {
namespace {

constexpr double kPi = 3.14159265358979323846;
/// Sub- and superscripts: size and baseline shift as fractions of the size.
constexpr double kScriptScale = 0.7;
constexpr double kSubscriptDrop = 0.2;
constexpr double kSuperscriptRise = 0.35;
constexpr int kMaxFigureSize_px = 16384;

// The DejaVu faces, loaded once for the process (never unloaded: cairo font
// faces are shared by every figure).
struct Fonts {
  FT_Library library = nullptr;
  cairo_font_face_t* face[2] = {nullptr, nullptr};  // regular, bold
  cairo_font_options_t* options = nullptr;
};

const Fonts& LoadFonts() {
  static Fonts fonts;
  static std::once_flag once;
  std::call_once(once, [] {
    const char* files[2] = {DejaVuSansPath(false), DejaVuSansPath(true)};
    FT_Library library = nullptr;
    if (FT_Init_FreeType(&library) != 0)
      throw std::runtime_error("figure: FreeType failed to start");
    Fonts loaded;
    loaded.library = library;
    for (int k = 0; k < 2; ++k) {
      FT_Face face = nullptr;
      if (FT_New_Face(library, files[k], 0, &face) != 0) {
        throw std::runtime_error(std::string("figure: cannot load the font ") + files[k] +
                                 " (Debian package fonts-dejavu-core)");
      }
      loaded.face[k] = cairo_ft_font_face_create_for_ft_face(face, 0);
    }
    // Unhinted outlines and metrics: glyph positions scale exactly with the
    // size and do not depend on the output's resolution.
    loaded.options = cairo_font_options_create();
    cairo_font_options_set_hint_style(loaded.options, CAIRO_HINT_STYLE_NONE);
    cairo_font_options_set_hint_metrics(loaded.options, CAIRO_HINT_METRICS_OFF);
    cairo_font_options_set_antialias(loaded.options, CAIRO_ANTIALIAS_GRAY);
    fonts = loaded;
  });
  return fonts;
}

void SetFont(cairo_t* cr, const Font& font, double size_px) {
  const Fonts& fonts = LoadFonts();
  cairo_set_font_face(cr, fonts.face[font.bold ? 1 : 0]);
  cairo_set_font_options(cr, fonts.options);
  cairo_set_font_size(cr, size_px);
}

// One run of text at one size and baseline shift (positive: down).
struct Run {
  std::string text;
  double scale = 1.0;
  double shift = 0.0;
};

std::vector<Run> ParseMarkup(std::string_view text) {
  std::vector<Run> runs(1);
  size_t i = 0;
  while (i < text.size()) {
    const char c = text[i];
    if ((c == '_' || c == '^') && i + 1 < text.size() && text[i + 1] == '{') {
      const size_t close = text.find('}', i + 2);
      if (close != std::string_view::npos) {
        Run script;
        script.text = std::string(text.substr(i + 2, close - i - 2));
        script.scale = kScriptScale;
        script.shift = c == '_' ? kSubscriptDrop : -kSuperscriptRise;
        runs.push_back(script);
        runs.emplace_back();
        i = close + 1;
        continue;
      }
    }
    runs.back().text += c;
    ++i;
  }
  runs.erase(std::remove_if(runs.begin(), runs.end(), [](const Run& r) { return r.text.empty(); }),
             runs.end());
  return runs;
}

// A context on a 1 x 1 image for measuring text (one per thread).
cairo_t* MeasuringContext() {
  thread_local struct Holder {
    cairo_surface_t* surface = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, 1, 1);
    cairo_t* cr = cairo_create(surface);
    ~Holder() {
      cairo_destroy(cr);
      cairo_surface_destroy(surface);
    }
  } holder;
  return holder.cr;
}

struct Layout {
  TextBox box;
  double ascent_px = 0.0;
  std::vector<Run> runs;
  std::vector<double> run_x_px;
};

Layout LayOut(cairo_t* cr, std::string_view text, const Font& font) {
  Layout layout;
  layout.runs = ParseMarkup(text);
  SetFont(cr, font, font.size_px);
  cairo_font_extents_t fe;
  cairo_font_extents(cr, &fe);
  layout.ascent_px = fe.ascent;
  layout.box.height_px = fe.ascent + fe.descent;
  double x = 0.0;
  for (const Run& run : layout.runs) {
    SetFont(cr, font, font.size_px * run.scale);
    cairo_text_extents_t te;
    cairo_text_extents(cr, run.text.c_str(), &te);
    layout.run_x_px.push_back(x);
    x += te.x_advance;
  }
  layout.box.width_px = text.empty() ? 0.0 : x;
  return layout;
}

// Offset of the anchor inside a w x h box from its top-left corner.
Eigen::Vector2d AnchorOffset(TextAnchor anchor, double w, double h) {
  switch (anchor) {
    case TextAnchor::kTopLeft:
      return {0.0, 0.0};
    case TextAnchor::kTopCentre:
      return {0.5 * w, 0.0};
    case TextAnchor::kTopRight:
      return {w, 0.0};
    case TextAnchor::kCentreLeft:
      return {0.0, 0.5 * h};
    case TextAnchor::kCentre:
      return {0.5 * w, 0.5 * h};
    case TextAnchor::kCentreRight:
      return {w, 0.5 * h};
    case TextAnchor::kBottomLeft:
      return {0.0, h};
    case TextAnchor::kBottomCentre:
      return {0.5 * w, h};
    case TextAnchor::kBottomRight:
      return {w, h};
  }
  return {0.0, 0.0};
}

PixelRect ScreenBox(const TextBox& box, double x, double y, TextAnchor anchor,
                    TextDirection direction) {
  const bool upward = direction == TextDirection::kUpward;
  const double w = upward ? box.height_px : box.width_px;
  const double h = upward ? box.width_px : box.height_px;
  const Eigen::Vector2d a = AnchorOffset(anchor, w, h);
  return {x - a.x(), y - a.y(), x - a.x() + w, y - a.y() + h};
}

// Each channel is rounded to 8 bits first (as ToRgba8 does), so an opaque
// shape's pixels are exactly ToRgba8(colour): cairo keeps 16 bits, k / 255
// of which is k * 257 / 65535, truncated back to k.
void SetColour(cairo_t* cr, const Rgba& c) {
  auto q = [](double v) { return ToByte(v) / 255.0; };
  cairo_set_source_rgba(cr, q(c.r), q(c.g), q(c.b), q(c.a));
}

cairo_status_t AppendToString(void* closure, const unsigned char* data, unsigned int length) {
  static_cast<std::string*>(closure)->append(reinterpret_cast<const char*>(data), length);
  return CAIRO_STATUS_SUCCESS;
}

// An image surface holding `image` (premultiplied ARGB, native byte order).
cairo_surface_t* ToSurface(const RgbaImage& image) {
  cairo_surface_t* s = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, image.width, image.height);
  cairo_surface_flush(s);
  unsigned char* data = cairo_image_surface_get_data(s);
  const int stride = cairo_image_surface_get_stride(s);
  for (int y = 0; y < image.height; ++y) {
    auto* row = reinterpret_cast<std::uint32_t*>(data + y * stride);
    for (int x = 0; x < image.width; ++x) {
      const Rgba8 p = image.At(x, y);
      auto pre = [&](std::uint8_t c) { return static_cast<std::uint32_t>((c * p.a + 127) / 255); };
      row[x] =
          (static_cast<std::uint32_t>(p.a) << 24) | (pre(p.r) << 16) | (pre(p.g) << 8) | pre(p.b);
    }
  }
  cairo_surface_mark_dirty(s);
  return s;
}

void Check(cairo_t* cr, const char* what) {
  const cairo_status_t status = cairo_status(cr);
  if (status != CAIRO_STATUS_SUCCESS) {
    throw std::runtime_error(std::string("figure: ") + what + ": " +
                             cairo_status_to_string(status));
  }
}

// Cairo numbers an SVG's surfaces, glyphs, patterns and clips with counters
// of the process: renumber each kind from 1 in order of first appearance.
std::string RenumberSvgIds(const std::string& svg) {
  static const std::regex id(R"((surface|glyph|pattern|clip|image|mask|source)(\d+)(-\d+)?)");
  std::map<std::string, int> numbers[7];
  static const char* kinds[7] = {"surface", "glyph", "pattern", "clip", "image", "mask", "source"};
  std::string out;
  out.reserve(svg.size());
  auto last = svg.cbegin();
  for (std::sregex_iterator it(svg.begin(), svg.end(), id), end; it != end; ++it) {
    const std::smatch& m = *it;
    out.append(last, m[0].first);
    int k = 0;
    while (m[1].str() != kinds[k]) ++k;
    auto [entry, added] = numbers[k].emplace(m[2].str(), static_cast<int>(numbers[k].size()) + 1);
    out += m[1].str() + std::to_string(entry->second) + m[3].str();
    last = m[0].second;
  }
  out.append(last, svg.cend());
  return out;
}

}  // namespace

struct Figure::Impl {
  cairo_surface_t* recording = nullptr;
  cairo_t* cr = nullptr;
  ~Impl() {
    if (cr) cairo_destroy(cr);
    if (recording) cairo_surface_destroy(recording);
  }
  // Plays the drawing onto `target` (whose origin is the figure's), scaled.
  void Replay(cairo_surface_t* target, double scale = 1.0) const {
    cairo_surface_flush(recording);
    cairo_t* out = cairo_create(target);
    cairo_scale(out, scale, scale);
    cairo_set_source_surface(out, recording, 0.0, 0.0);
    cairo_paint(out);
    Check(out, "replaying the drawing");
    cairo_destroy(out);
  }
};

TextBox MeasureText(std::string_view text, const Font& font) {
  return LayOut(MeasuringContext(), text, font).box;
}

PixelRect TextRect(std::string_view text, double x, double y, const Font& font, TextAnchor anchor,
                   TextDirection direction) {
  return ScreenBox(MeasureText(text, font), x, y, anchor, direction);
}

Figure::Figure(int width_px, int height_px, const Rgba& background)
    : impl_(std::make_unique<Impl>()), width_px_(width_px), height_px_(height_px) {
  if (width_px < 1 || height_px < 1 || width_px > kMaxFigureSize_px ||
      height_px > kMaxFigureSize_px) {
    throw std::invalid_argument("Figure: size " + std::to_string(width_px) + " x " +
                                std::to_string(height_px) + " px outside [1, 16384]");
  }
  const cairo_rectangle_t extents{0.0, 0.0, static_cast<double>(width_px),
                                  static_cast<double>(height_px)};
  impl_->recording = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, &extents);
  impl_->cr = cairo_create(impl_->recording);
  Check(impl_->cr, "creating the drawing");
  SetColour(impl_->cr, background);
  cairo_paint(impl_->cr);
}

Figure::Figure(const RgbaImage& image) : Figure(image.width, image.height, {0.0, 0.0, 0.0, 0.0}) {
  DrawImage(image, 0.0, 0.0);
}

Figure::~Figure() = default;
Figure::Figure(Figure&&) noexcept = default;
Figure& Figure::operator=(Figure&&) noexcept = default;

void Figure::FillRect(const PixelRect& rect, const Rgba& colour) {
  cairo_t* cr = impl_->cr;
  SetColour(cr, colour);
  cairo_rectangle(cr, std::min(rect.x0, rect.x1), std::min(rect.y0, rect.y1),
                  std::abs(rect.width()), std::abs(rect.height()));
  cairo_fill(cr);
}

void Figure::StrokeRect(const PixelRect& rect, double width_px, const Rgba& colour) {
  const double x0 = std::min(rect.x0, rect.x1), x1 = std::max(rect.x0, rect.x1);
  const double y0 = std::min(rect.y0, rect.y1), y1 = std::max(rect.y0, rect.y1);
  const double w = std::min({width_px, 0.5 * (x1 - x0), 0.5 * (y1 - y0)});
  FillRect({x0, y0, x1, y0 + w}, colour);
  FillRect({x0, y1 - w, x1, y1}, colour);
  FillRect({x0, y0 + w, x0 + w, y1 - w}, colour);
  FillRect({x1 - w, y0 + w, x1, y1 - w}, colour);
}

void Figure::DrawLine(const Eigen::Vector2d& a, const Eigen::Vector2d& b, double width_px,
                      const Rgba& colour) {
  DrawPolyline({a, b}, width_px, colour);
}

void Figure::DrawPolyline(const std::vector<Eigen::Vector2d>& points, double width_px,
                          const Rgba& colour) {
  DrawDashedPolyline(points, width_px, 0.0, colour);
}

void Figure::DrawDashedPolyline(const std::vector<Eigen::Vector2d>& points, double width_px,
                                double dash_px, const Rgba& colour) {
  cairo_t* cr = impl_->cr;
  cairo_save(cr);
  SetColour(cr, colour);
  cairo_set_line_width(cr, width_px);
  cairo_set_line_cap(cr, CAIRO_LINE_CAP_ROUND);
  cairo_set_line_join(cr, CAIRO_LINE_JOIN_ROUND);
  if (dash_px > 0.0) {
    const double dashes[2] = {dash_px, dash_px};
    cairo_set_dash(cr, dashes, 2, 0.0);
    cairo_set_line_cap(cr, CAIRO_LINE_CAP_BUTT);
  }
  bool open = false;
  for (const Eigen::Vector2d& p : points) {
    if (!p.allFinite()) {
      open = false;
      continue;
    }
    if (open) {
      cairo_line_to(cr, p.x(), p.y());
    } else {
      cairo_move_to(cr, p.x(), p.y());
      // A lone point still shows as a dot (round caps on a zero-length line).
      cairo_line_to(cr, p.x(), p.y());
      open = true;
    }
  }
  cairo_stroke(cr);
  cairo_restore(cr);
}

void Figure::FillDisc(const Eigen::Vector2d& centre, double radius_px, const Rgba& colour) {
  cairo_t* cr = impl_->cr;
  SetColour(cr, colour);
  cairo_new_sub_path(cr);
  cairo_arc(cr, centre.x(), centre.y(), radius_px, 0.0, 2.0 * kPi);
  cairo_fill(cr);
}

void Figure::FillPolygon(const std::vector<Eigen::Vector2d>& points, const Rgba& colour) {
  if (points.size() < 3) return;
  cairo_t* cr = impl_->cr;
  SetColour(cr, colour);
  cairo_new_path(cr);
  cairo_move_to(cr, points[0].x(), points[0].y());
  for (size_t i = 1; i < points.size(); ++i) cairo_line_to(cr, points[i].x(), points[i].y());
  cairo_close_path(cr);
  cairo_fill(cr);
}

void Figure::DrawCross(const Eigen::Vector2d& centre, double half_px, double width_px,
                       const Rgba& colour) {
  const double w = 0.5 * width_px;
  FillRect({centre.x() - half_px, centre.y() - w, centre.x() + half_px, centre.y() + w}, colour);
  FillRect({centre.x() - w, centre.y() - half_px, centre.x() + w, centre.y() - w}, colour);
  FillRect({centre.x() - w, centre.y() + w, centre.x() + w, centre.y() + half_px}, colour);
}

void Figure::DrawText(std::string_view text, double x, double y, const Font& font,
                      const Rgba& colour, TextAnchor anchor, TextDirection direction) {
  if (text.empty()) return;
  cairo_t* cr = impl_->cr;
  const Layout layout = LayOut(cr, text, font);
  const PixelRect box = ScreenBox(layout.box, x, y, anchor, direction);
  cairo_save(cr);
  if (direction == TextDirection::kUpward) {
    // The text's top-left corner is the box's bottom-left; its x axis up.
    cairo_translate(cr, box.x0, box.y1);
    cairo_rotate(cr, -0.5 * kPi);
  } else {
    cairo_translate(cr, box.x0, box.y0);
  }
  SetColour(cr, colour);
  for (size_t i = 0; i < layout.runs.size(); ++i) {
    const Run& run = layout.runs[i];
    SetFont(cr, font, font.size_px * run.scale);
    cairo_move_to(cr, layout.run_x_px[i], layout.ascent_px + run.shift * font.size_px);
    cairo_show_text(cr, run.text.c_str());
  }
  cairo_restore(cr);
  Check(cr, "drawing text");
}

void Figure::DrawImage(const RgbaImage& image, double x, double y, double scale) {
  if (image.width == 0 || image.height == 0) return;
  cairo_t* cr = impl_->cr;
  cairo_surface_t* source = ToSurface(image);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_scale(cr, scale, scale);
  cairo_set_source_surface(cr, source, 0.0, 0.0);
  cairo_pattern_set_filter(cairo_get_source(cr),
                           scale == 1.0 ? CAIRO_FILTER_NEAREST : CAIRO_FILTER_GOOD);
  cairo_paint(cr);
  cairo_restore(cr);
  cairo_surface_destroy(source);
  Check(cr, "drawing an image");
}

void Figure::DrawFigure(const Figure& other, double x, double y, double scale) {
  cairo_t* cr = impl_->cr;
  cairo_surface_flush(other.impl_->recording);
  cairo_save(cr);
  cairo_translate(cr, x, y);
  cairo_scale(cr, scale, scale);
  cairo_set_source_surface(cr, other.impl_->recording, 0.0, 0.0);
  cairo_rectangle(cr, 0.0, 0.0, other.width_px_, other.height_px_);
  cairo_fill(cr);
  cairo_restore(cr);
  Check(cr, "drawing a figure");
}

RgbaImage Figure::Rasterise(double scale) const {
  if (!(scale > 0.0 && scale <= 16.0))
    throw std::invalid_argument("Figure::Rasterise: scale " + std::to_string(scale));
  const int w = std::max(1, static_cast<int>(std::lround(width_px_ * scale)));
  const int h = std::max(1, static_cast<int>(std::lround(height_px_ * scale)));
  cairo_surface_t* target = cairo_image_surface_create(CAIRO_FORMAT_ARGB32, w, h);
  impl_->Replay(target, scale);
  cairo_surface_flush(target);
  const unsigned char* data = cairo_image_surface_get_data(target);
  const int stride = cairo_image_surface_get_stride(target);
  RgbaImage image(w, h, Rgba8{0, 0, 0, 0});
  for (int y = 0; y < h; ++y) {
    const auto* row = reinterpret_cast<const std::uint32_t*>(data + y * stride);
    for (int x = 0; x < w; ++x) {
      const std::uint32_t p = row[x];
      const std::uint32_t a = p >> 24;
      auto un = [&](std::uint32_t c) {
        return static_cast<std::uint8_t>(
            a == 0 ? 0 : std::min<std::uint32_t>(255, (c * 255 + a / 2) / a));
      };
      image.Set(
          x, y,
          {un((p >> 16) & 0xff), un((p >> 8) & 0xff), un(p & 0xff), static_cast<std::uint8_t>(a)});
    }
  }
  cairo_surface_destroy(target);
  return image;
}

std::string Figure::EncodePng(double scale) const { return spine::EncodePng(Rasterise(scale)); }

std::string Figure::EncodeSvg() const {
  std::string svg;
  cairo_surface_t* target =
      cairo_svg_surface_create_for_stream(AppendToString, &svg, width_px_, height_px_);
  impl_->Replay(target);
  cairo_surface_finish(target);
  const cairo_status_t status = cairo_surface_status(target);
  cairo_surface_destroy(target);
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(std::string("figure: SVG: ") + cairo_status_to_string(status));
  return RenumberSvgIds(svg);
}

std::string Figure::EncodePdf() const { return spine::EncodePdf({this}); }

std::string EncodePdf(const std::vector<const Figure*>& pages) {
  if (pages.empty()) throw std::invalid_argument("EncodePdf: no pages");
  std::string pdf;
  cairo_surface_t* target = cairo_pdf_surface_create_for_stream(
      AppendToString, &pdf, pages.front()->width_px(), pages.front()->height_px());
  // No creation date: the bytes depend on the drawing alone.
  cairo_pdf_surface_set_metadata(target, CAIRO_PDF_METADATA_CREATE_DATE, "");
  for (const Figure* page : pages) {
    cairo_pdf_surface_set_size(target, page->width_px(), page->height_px());
    page->impl_->Replay(target);
    cairo_surface_show_page(target);
  }
  cairo_surface_finish(target);
  const cairo_status_t status = cairo_surface_status(target);
  cairo_surface_destroy(target);
  if (status != CAIRO_STATUS_SUCCESS)
    throw std::runtime_error(std::string("figure: PDF: ") + cairo_status_to_string(status));
  return pdf;
}

}  // namespace spine
