/* Shows the leak scripts/lsan.supp suppresses in libcairo, without
 * libspine: two drawings with text in one FreeType font face, each recorded
 * and painted onto its own SVG surface, every cairo object destroyed. With
 * one drawing, or with image surfaces instead of SVG ones, nothing leaks;
 * with two, LeakSanitizer reports the first recording surface and its
 * commands (cairo 1.16.0, Debian bookworm).
 *
 *   gcc -g -fsanitize=address scripts/cairo_svg_leak.c \
 *     $(pkg-config --cflags --libs cairo cairo-ft freetype2) -o /tmp/cairo_svg_leak
 *   /tmp/cairo_svg_leak /usr/share/fonts/truetype/dejavu/DejaVuSans.ttf
 */
#include <cairo-ft.h>
#include <cairo-svg.h>
#include <cairo.h>
#include <ft2build.h>
#include FT_FREETYPE_H

static cairo_status_t Discard(void* closure, const unsigned char* data, unsigned int length) {
  (void)closure;
  (void)data;
  (void)length;
  return CAIRO_STATUS_SUCCESS;
}

static void DrawAndEncode(cairo_font_face_t* font) {
  const cairo_rectangle_t extents = {0, 0, 300, 200};
  cairo_surface_t* recording = cairo_recording_surface_create(CAIRO_CONTENT_COLOR_ALPHA, &extents);
  cairo_t* cr = cairo_create(recording);
  cairo_set_font_face(cr, font);
  cairo_set_font_size(cr, 14);
  cairo_move_to(cr, 50, 100);
  cairo_show_text(cr, "abc");
  cairo_surface_flush(recording);
  cairo_surface_t* svg = cairo_svg_surface_create_for_stream(Discard, NULL, 300, 200);
  cairo_t* out = cairo_create(svg);
  cairo_set_source_surface(out, recording, 0, 0);
  cairo_paint(out);
  cairo_destroy(out);
  cairo_surface_finish(svg);
  cairo_surface_destroy(svg);
  cairo_destroy(cr);
  cairo_surface_destroy(recording);
}

int main(int argc, char** argv) {
  FT_Library library;
  FT_Face face;
  if (argc < 2 || FT_Init_FreeType(&library) != 0 || FT_New_Face(library, argv[1], 0, &face) != 0)
    return 2;
  cairo_font_face_t* font = cairo_ft_font_face_create_for_ft_face(face, 0);
  DrawAndEncode(font);
  DrawAndEncode(font);
  return 0;
}
