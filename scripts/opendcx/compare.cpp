// deepcut's per-subpixel flatten beside OpenDCX's DeepPixel::flatten (INTERP_AUTO) on the
// cases where OpenDCX's rules are defined: side-by-side surfaces, fog behind them, hard and
// volumetric samples, mattes, additive partial-coverage runs, random masks. Prints each case's
// R, G, B, A from both and their largest difference; built and run by opendcx_compare.sh.
// Three cases are expected to differ, each a place where deepcut keeps to exactness or to
// the flag's meaning: overlapping hard and volumetric volumes (OpenDCX steps through five
// fixed slices; deepcut integrates exactly), an additive run whose alphas pass 1 (OpenDCX
// scales the overshooting sample, so the result depends on sample order; deepcut scales the
// run's sum), a matte with colour (OpenDCX's flattener without overlaps adds its colour).
//
// `compare FILE.exr` instead reads a deep file written by deepcut through OpenEXR and OpenDCX's
// own reader (DeepImageInputTile: the mask and flags channels as OpenDCX finds them) and
// flattens every pixel through both, printing the largest difference and the pixels above
// 1e-5; the exit status says whether every pixel agrees within it.
#include <DcxChannelContext.h>
#include <DcxDeepImageTile.h>
#include <DcxDeepPixel.h>
#include <OpenEXR/ImfDeepImageIO.h>
#include <OpenEXR/ImfHeader.h>
#include <deepcut.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdio>
#include <cstdint>
#include <string>
#include <vector>

namespace {

struct Sample {
  float zf, zb, a, r, g, b;
  uint64_t mask;
  uint32_t flags;
};

struct Case {
  std::string name;
  std::vector<Sample> samples;
  bool expect_same;  // OpenDCX's rule and deepcut's agree (to f32 rounding and its epsilons)
};

std::array<double, 4> opendcx(const Case& c) {
  Dcx::ChannelSet chans(Dcx::Mask_RGBA);
  Dcx::DeepPixel dp(chans);
  for (const Sample& s : c.samples) {
    Dcx::Pixelf px(chans);
    px[Dcx::Chan_R] = s.r;
    px[Dcx::Chan_G] = s.g;
    px[Dcx::Chan_B] = s.b;
    px[Dcx::Chan_A] = s.a;
    Dcx::DeepSegment seg(s.zf, s.zb, -1,
                         Dcx::DeepMetadata(Dcx::SpMask8(s.mask), Dcx::DeepFlags(s.flags)));
    dp.append(seg, px);
  }
  Dcx::Pixelf out(Dcx::Mask_RGBA);
  dp.flatten(Dcx::Mask_RGBA, out, Dcx::DeepPixel::INTERP_AUTO);
  return {out[Dcx::Chan_R], out[Dcx::Chan_G], out[Dcx::Chan_B], out[Dcx::Chan_A]};
}

std::array<double, 4> deepcut_flatten(const Case& c) {
  const std::size_t n = c.samples.size();
  std::vector<float> z(n), zb(n), a(n), r(n), g(n), b(n);
  std::vector<uint32_t> sp1(n), sp2(n), flags(n);
  for (std::size_t i = 0; i < n; ++i) {
    const Sample& s = c.samples[i];
    z[i] = s.zf, zb[i] = s.zb, a[i] = s.a, r[i] = s.r, g[i] = s.g, b[i] = s.b;
    sp1[i] = uint32_t(s.mask), sp2[i] = uint32_t(s.mask >> 32), flags[i] = s.flags;
  }
  std::vector<DeepcutChannel> ch = {
      deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, z.data()),
      deepcut::contiguous_channel("ZBack", DEEPCUT_TYPE_FLOAT, zb.data()),
      deepcut::contiguous_channel("A", DEEPCUT_TYPE_FLOAT, a.data()),
      deepcut::contiguous_channel("R", DEEPCUT_TYPE_FLOAT, r.data()),
      deepcut::contiguous_channel("G", DEEPCUT_TYPE_FLOAT, g.data()),
      deepcut::contiguous_channel("B", DEEPCUT_TYPE_FLOAT, b.data()),
      deepcut::contiguous_channel("deepabuf.sp1", DEEPCUT_TYPE_UINT, sp1.data()),
      deepcut::contiguous_channel("deepabuf.sp2", DEEPCUT_TYPE_UINT, sp2.data()),
      deepcut::contiguous_channel("deepmeta.flags", DEEPCUT_TYPE_UINT, flags.data()),
  };
  uint32_t count = uint32_t(n);
  DeepcutImageDesc d{};
  d.window = DeepcutWindow{0, 0, 0, 0};
  d.counts = &count;
  d.channels = ch.data();
  d.channel_count = ch.size();
  d.value_policy = DEEPCUT_VALUES_REJECT;
  const deepcut::Flat f = deepcut::flatten(deepcut::Image::create(d));
  return {f.read("R")[0], f.read("G")[0], f.read("B")[0], f.read("A")[0]};
}

constexpr uint64_t kLeft = 0x0f0f0f0f0f0f0f0full;
constexpr uint64_t kFull = ~0ull;
constexpr uint32_t kLin = 0x1, kMatte = 0x2, kAdd = 0x4;

uint64_t hash(uint64_t x) {
  x ^= x >> 33;
  x *= 0xff51afd7ed558ccdull;
  x ^= x >> 33;
  x *= 0xc4ceb9fe1a85ec53ull;
  return x ^ (x >> 33);
}

/// Every pixel of the deep file at `path` flattened by OpenDCX (its reader, INTERP_AUTO) and by
/// deepcut (default options); 0 when all agree within 1e-5.
int compare_file(const char* path) {
  Dcx::ChannelContext context;
  Imf::Header header;
  Imf::DeepImage image;
  Imf::loadDeepScanLineImage(path, header, image);
  Dcx::DeepImageInputTile tile(header, image, context, false /* y down, as OpenEXR's rows */);
  DeepcutImage* read = nullptr;
  deepcut::check(deepcut_read_exr(path, nullptr, -1, DEEPCUT_VALUES_REJECT, nullptr, &read));
  const deepcut::Flat flat = deepcut::flatten(deepcut::Image(read));
  const DeepcutWindow w = flat.window();
  const char* names[4] = {"R", "G", "B", "A"};
  std::vector<std::vector<float>> ours;
  for (const char* n : names) ours.push_back(flat.read(n));
  const Dcx::ChannelIdx chans[4] = {Dcx::Chan_R, Dcx::Chan_G, Dcx::Chan_B, Dcx::Chan_A};
  double worst = 0;
  std::size_t pixels = 0, above = 0, masked = 0;
  Dcx::DeepPixel dp(Dcx::Mask_RGBA);
  for (int y = w.y_min; y <= w.y_max; ++y) {
    for (int x = w.x_min; x <= w.x_max; ++x) {
      Dcx::Pixelf out(Dcx::Mask_RGBA);
      out.erase(Dcx::Mask_RGBA);
      if (tile.getDeepPixel(x, y, dp) && dp.size() > 0) {
        dp.flatten(Dcx::Mask_RGBA, out, Dcx::DeepPixel::INTERP_AUTO);
        masked += dp.allFullCoverage() ? 0 : 1;
      }
      const std::size_t i = std::size_t(y - w.y_min) * std::size_t(w.x_max - w.x_min + 1) +
                            std::size_t(x - w.x_min);
      double here = 0;
      for (int c = 0; c < 4; ++c) here = std::max(here, std::fabs(double(out[chans[c]]) - ours[c][i]));
      worst = std::max(worst, here);
      above += here > 1e-5;
      ++pixels;
    }
  }
  std::printf("%s: %zu pixels (%zu with partial masks): largest difference %.2e, %zu above 1e-5\n",
              path, pixels, masked, worst, above);
  return above == 0 ? 0 : 1;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc > 1) return compare_file(argv[1]);
  std::vector<Case> cases = {
      {"two opaque halves side by side",
       {{1, 1, 1, 1, 0, 0, kLeft, kLin}, {2, 2, 1, 0, 1, 0, ~kLeft, kLin}}, true},
      {"fog (log volume) behind two halves",
       {{1, 1, 1, 1, 0, 0, kLeft, kLin}, {2, 2, 0.5f, 0, 0.5f, 0, ~kLeft, kLin},
        {5, 9, 0.5f, 0, 0, 0.5f, kFull, 0}}, true},
      {"hard-surface volume in front of an opaque surface",
       {{1, 3, 0.8f, 0.4f, 0.2f, 0.1f, kFull, kLin}, {4, 4, 1, 0, 0, 1, kLeft, kLin}}, true},
      {"overlapping hard and volumetric volumes (OpenDCX: 5 fixed steps)",
       {{1, 3, 0.8f, 0.4f, 0.2f, 0.1f, kLeft, kLin}, {2, 4, 0.6f, 0.1f, 0.3f, 0.2f, kFull, 0}}, false},
      {"matte half in front of a surface",
       {{1, 1, 1, 0, 0, 0, kLeft, kLin | kMatte}, {2, 2, 1, 0, 1, 0, kFull, kLin}}, true},
      {"saturated additive run (two halves of weight 1/2) over a surface",
       {{1, 1, 0.5f, 0.5f, 0, 0, kFull, kAdd | 0x8000}, {1, 1, 0.5f, 0, 0.5f, 0, kFull, kAdd | 0x8000},
        {2, 2, 1, 0, 0, 1, kFull, kLin}}, true},
      {"unsaturated additive sample (weight 1/4) over a surface",
       {{1, 1, 0.25f, 0.25f, 0, 0, kFull, kAdd | 0x4000}, {2, 2, 1, 0, 0, 1, kFull, kLin}}, true},
      // Alpha 0.8 + 0.8 passes 1: OpenDCX scales the sample that overshoots so that alpha
      // lands on 1 (the first kept whole, the second at a quarter); deepcut scales the run's
      // sum by 1/1.6, the same for either order.
      {"overshooting additive run (two of weight 1/2, alpha 0.8 each)",
       {{1, 1, 0.8f, 0.8f, 0, 0, kFull, kAdd | 0x8000}, {1, 1, 0.8f, 0, 0.8f, 0, kFull, kAdd | 0x8000},
        {2, 2, 1, 0, 0, 1, kFull, kLin}}, false},
      {"black matte volume (log) over half of a surface",
       {{1, 3, 0.6f, 0, 0, 0, kLeft, kMatte}, {4, 4, 1, 0, 1, 0, kFull, kLin}}, true},
      // OpenDCX's flattener without overlaps adds a matte's colour (its overlapping one
      // blackens it); deepcut's matte is a holdout and shows no colour either way.
      {"coloured matte volume (log) over half of a surface",
       {{1, 3, 0.6f, 0.3f, 0.3f, 0.3f, kLeft, kMatte}, {4, 4, 1, 0, 1, 0, kFull, kLin}}, false},
  };
  // Random samples with random masks: points, and hard-surface (linear) and volumetric (log)
  // volumes in depth ranges that do not overlap, some of them mattes (black, as renderers
  // write holdouts).
  for (int k = 0; k < 8; ++k) {
    Case c{"random masks, points and volumes, seed " + std::to_string(k), {}, true};
    for (int i = 0; i < 8; ++i) {
      const uint64_t h = hash(uint64_t(1000 + k * 100 + i));
      const float a = float(h % 1000) / 1000.0f * 0.9f;
      const float zf = float(2 * i + 1);
      const float zb = (h >> 12) % 2 ? zf + 1.5f : zf;
      const uint32_t flags = ((h >> 16) % 2 ? kLin : 0) | ((h >> 20) % 5 == 0 ? kMatte : 0);
      const float k = flags & kMatte ? 0.0f : a;
      c.samples.push_back({zf, zb, a, k * 0.3f, k * 0.6f, k * 0.9f, hash(h) | 1, flags});
    }
    cases.push_back(c);
  }
  // Random point samples at distinct depths with random masks.
  for (int k = 0; k < 4; ++k) {
    Case c{"random masks, points, seed " + std::to_string(k), {}, true};
    for (int i = 0; i < 6; ++i) {
      const uint64_t h = hash(uint64_t(k * 100 + i));
      const float a = float(h % 1000) / 1000.0f * 0.9f;
      c.samples.push_back({float(i + 1), float(i + 1), a, a * 0.7f, a * 0.2f, a * 0.4f, hash(h) | 1, kLin});
    }
    cases.push_back(c);
  }
  int unexpected = 0, agree = 0;
  double worst_agreeing = 0;
  for (const Case& c : cases) {
    const auto o = opendcx(c), d = deepcut_flatten(c);
    double worst = 0;
    for (int i = 0; i < 4; ++i) worst = std::max(worst, std::fabs(o[i] - d[i]));
    // OpenDCX composites in float and stops at its epsilon (1e-6 of alpha); within 1e-5 is
    // agreement, a larger difference is a difference of rules.
    const bool same = worst <= 1e-5;
    std::printf("%-66s OpenDCX %.6f %.6f %.6f %.6f | deepcut %.6f %.6f %.6f %.6f | %s %.2e\n",
                c.name.c_str(), o[0], o[1], o[2], o[3], d[0], d[1], d[2], d[3],
                same ? "same" : "differs", worst);
    unexpected += same != c.expect_same;
    if (same) agree += 1, worst_agreeing = std::max(worst_agreeing, worst);
  }
  std::printf("%zu cases: %d agree (largest difference %.2e), %zu differ by rule, %d unexpected\n",
              cases.size(), agree, worst_agreeing, cases.size() - agree, unexpected);
  return unexpected == 0 ? 0 : 1;
}
