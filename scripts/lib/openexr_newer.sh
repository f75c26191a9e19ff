# Builds OpenEXR's static libraries (no tools, tests, examples or Python) from an OpenEXR
# source tree, with Debian's Imath and libdeflate, for the scripts that compare with a newer
# OpenEXR than Debian's. Sourced; defines openexr_newer SRC OUT, which builds in OUT (kept:
# a second call only relinks), lays the headers out under OUT/include/OpenEXR as an install
# would, and sets OPENEXR_NEWER_CFLAGS and OPENEXR_NEWER_LIBS for linking against them.
openexr_newer() {
  local src="$1" out="$2" jobs="${DEEPCUT_JOBS:-2}"
  mkdir -p "$out"
  # OpenEXR's top level also compiles its website's examples: not needed for the libraries.
  [ -f "$src/website/src/CMakeLists.txt" ] || { mkdir -p "$src/website/src" && : >"$src/website/src/CMakeLists.txt"; }
  cmake -S "$src" -B "$out" -DCMAKE_BUILD_TYPE=Release -DBUILD_SHARED_LIBS=OFF -DBUILD_TESTING=OFF \
    -DOPENEXR_BUILD_TOOLS=OFF -DOPENEXR_BUILD_EXAMPLES=OFF -DOPENEXR_BUILD_PYTHON=OFF \
    -DOPENEXR_INSTALL=OFF -DOPENEXR_INSTALL_PKG_CONFIG=OFF >"$out.configure.log"
  cmake --build "$out" -j "$jobs" --target OpenEXRUtil
  local inc="$out/include/OpenEXR" l="$out/src/lib"
  mkdir -p "$inc"
  cp "$src"/src/lib/{OpenEXRUtil,OpenEXR,Iex,IlmThread,OpenEXRCore}/*.h "$out"/cmake/*.h "$inc"/
  OPENEXR_NEWER_CFLAGS="-I$out/include -I$inc -I/usr/include/Imath"
  OPENEXR_NEWER_LIBS="$(echo "$l"/OpenEXRUtil/libOpenEXRUtil-*.a "$l"/OpenEXR/libOpenEXR-*.a \
    "$l"/IlmThread/libIlmThread-*.a "$l"/Iex/libIex-*.a "$l"/OpenEXRCore/libOpenEXRCore-*.a) \
    -lImath-3_1 -ldeflate -lpthread"
}
