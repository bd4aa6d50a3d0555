/* Shows the leak scripts/lsan.supp suppresses in libOSMesa, without
 * libspine: five contexts created, made current, cleared and destroyed.
 * LeakSanitizer reports the same three allocations whatever the number of
 * contexts (one-time state of Mesa's first context creation), and 160
 * bytes per make-current.
 *
 *   gcc -g -fsanitize=address scripts/osmesa_leak.c -lOSMesa -o /tmp/osmesa_leak
 *   LSAN_OPTIONS=fast_unwind_on_malloc=0 /tmp/osmesa_leak
 */
#include <GL/gl.h>
#include <GL/osmesa.h>
#include <stddef.h>

int main(void) {
  static unsigned char buffer[64 * 64 * 4];
  for (int i = 0; i < 5; ++i) {
    OSMesaContext context = OSMesaCreateContextExt(OSMESA_RGBA, 24, 0, 0, NULL);
    if (context == NULL) return 1;
    if (!OSMesaMakeCurrent(context, buffer, GL_UNSIGNED_BYTE, 64, 64)) return 1;
    glClear(GL_COLOR_BUFFER_BIT);
    OSMesaDestroyContext(context);
  }
  return 0;
}
