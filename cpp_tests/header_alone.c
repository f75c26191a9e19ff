/* The installed deepcut.h on its own, compiled as C99 and as C++17 with warnings as errors. */
#include <deepcut.h>

int main(void) {
  DeepcutOptions o;
  DeepcutStatus s = deepcut_options_default(&o);
  return (int)s + (int)o.model;
}
