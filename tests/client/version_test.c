/* SPDX-License-Identifier: MIT */
/* The three places a version lives agree: the header's CT_VERSION_* macros, the loaded
 * library's ct_version() and the CMake project version (passed in as
 * CINETRACK_PROJECT_VERSION, which also names the library file, the CMake package and
 * the pkg-config file). */
#include <stdio.h>
#include <string.h>

#include "cinetrack/cinetrack.h"

int main(void) {
  char header[32];
  const uint32_t library = ct_version();
  int failures = 0;
  snprintf(header, sizeof header, "%d.%d.%d", CT_VERSION_MAJOR, CT_VERSION_MINOR, CT_VERSION_PATCH);
  if (strcmp(header, CINETRACK_PROJECT_VERSION) != 0) {
    fprintf(stderr, "the header says %s, the CMake project %s\n", header,
            CINETRACK_PROJECT_VERSION);
    ++failures;
  }
  if (library != CT_VERSION) {
    fprintf(stderr, "the library says %u.%u.%u, the header %s\n", (unsigned)(library >> 22),
            (unsigned)((library >> 12) & 0x3FF), (unsigned)(library & 0xFFF), header);
    ++failures;
  }
  if (CT_VERSION != CT_MAKE_VERSION(CT_VERSION_MAJOR, CT_VERSION_MINOR, CT_VERSION_PATCH)) {
    fprintf(stderr, "CT_VERSION is not CT_MAKE_VERSION of the parts\n");
    ++failures;
  }
  if (failures == 0) printf("version %s: header, library and CMake project agree\n", header);
  return failures == 0 ? 0 : 1;
}
