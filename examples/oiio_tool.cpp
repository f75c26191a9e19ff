// deep_tool: an oiiotool-style command on deepcut/oiio.hpp. Each operation reads deep files
// into OIIO::ImageBufs, calls a deepcut::oiio drop-in (same arguments and conventions as
// ImageBufAlgo: a bool result, the message in dst.geterror()) and writes the result.
//
//   deep_tool flatten IN -o OUT                 deep -> flat (IN's channels and format)
//   deep_tool merge IN... -o OUT [--flat]       N inputs merged exactly (deep, or flat)
//   deep_tool holdout IN --by HOLDOUT... -o OUT what of IN the holdouts leave seen (deep)
//
// Porting a program from ImageBufAlgo is a change of namespace:
//   OIIO::ImageBufAlgo::deep_merge(dst, a, b)  ->  deepcut::oiio::deep_merge(dst, a, b)
#include <deepcut/oiio.hpp>

#include <cstdio>
#include <memory>
#include <string>
#include <vector>

namespace {

int usage() {
  std::fprintf(stderr,
               "usage: deep_tool flatten IN -o OUT\n"
               "       deep_tool merge IN... -o OUT [--flat]\n"
               "       deep_tool holdout IN --by HOLDOUT... -o OUT\n");
  return 2;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return usage();
  const std::string op = argv[1];
  std::vector<std::string> inputs, holdouts;
  std::string out;
  bool flat = false;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "-o" && i + 1 < argc) out = argv[++i];
    else if (a == "--by" && i + 1 < argc) holdouts.push_back(argv[++i]);
    else if (a == "--flat") flat = true;
    else inputs.push_back(a);
  }
  if (inputs.empty() || out.empty()) return usage();

  // ImageBufs read lazily; deepcut::oiio reads the deep pixels when it first needs them.
  std::vector<std::unique_ptr<OIIO::ImageBuf>> bufs, hold;
  std::vector<const OIIO::ImageBuf*> in, by;
  for (const std::string& p : inputs) {
    bufs.push_back(std::make_unique<OIIO::ImageBuf>(p));
    in.push_back(bufs.back().get());
  }
  for (const std::string& p : holdouts) {
    hold.push_back(std::make_unique<OIIO::ImageBuf>(p));
    by.push_back(hold.back().get());
  }

  OIIO::ImageBuf result;
  bool ok = false;
  if (op == "flatten" && in.size() == 1) {
    ok = deepcut::oiio::flatten(result, *in[0]);
  } else if (op == "merge") {
    ok = flat ? deepcut::oiio::merge_flat(result, in) : deepcut::oiio::merge(result, in);
  } else if (op == "holdout" && in.size() == 1 && !by.empty()) {
    ok = deepcut::oiio::cutout_deep(result, *in[0], by);
  } else {
    return usage();
  }
  if (!ok) {
    std::fprintf(stderr, "deep_tool: %s\n", result.geterror().c_str());
    return 1;
  }
  if (!result.write(out)) {
    std::fprintf(stderr, "deep_tool: cannot write %s: %s\n", out.c_str(), result.geterror().c_str());
    return 1;
  }
  std::printf("deep_tool %s: %s (%dx%d, %d channels%s)\n", op.c_str(), out.c_str(), result.spec().width,
              result.spec().height, result.nchannels(), result.deep() ? ", deep" : "");
  return 0;
}
