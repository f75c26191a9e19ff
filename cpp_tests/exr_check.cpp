// OpenEXR's own validator over files: checkOpenEXRFile (libOpenEXRUtil) with its core checks
// (the OpenEXRCore reader too), full memory and time, as OpenEXR's exrcheck runs it.
//
//   deepcut_exr_check FILE...     prints "FILE: ok" or "FILE: rejected" for each; exit status
//                                 the number rejected (at most 100), 101 for a usage error.
// python/tests/test_readers.py runs it over every kind of file deepcut writes.
#include <OpenEXR/ImfCheckFile.h>
#include <OpenEXR/OpenEXRConfig.h>

#include <cstdio>

int main(int argc, char** argv) {
  if (argc < 2) {
    std::fprintf(stderr, "usage: %s FILE...\n", argv[0]);
    return 101;
  }
  std::printf("checkOpenEXRFile of OpenEXR %s\n", OPENEXR_VERSION_STRING);
  int rejected = 0;
  for (int i = 1; i < argc; ++i) {
    // true when the file has problems; reduceMemory and reduceTime off, core checks on.
    const bool problems = Imf::checkOpenEXRFile(argv[i], false, false, true);
    std::printf("%s: %s\n", argv[i], problems ? "rejected" : "ok");
    rejected += problems ? 1 : 0;
  }
  return rejected > 100 ? 100 : rejected;
}
