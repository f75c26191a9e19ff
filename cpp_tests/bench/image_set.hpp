// A set of deep images (the LowRes files, or the same samples placed elsewhere) held the way
// each tool takes them, and the rows every tool gets on it: flatten of one image and
// merge+flatten of all, each scored against the oracle.
#pragma once

#include "peer_calls.hpp"
#include "report.hpp"

#include <string>
#include <vector>

namespace bench {

struct ImageSet {
  std::string group, scene;        // of the rows made from it
  std::vector<std::string> names;  // one per image: "Balls.exr", ...
  std::vector<deepcut::Image> images;
  std::vector<Deep> deep;  // the samples the oracle reads
  std::vector<OIIO::ImageBuf> oiio;
  /// In-memory OpenEXR files of every image over `window` (CompositeDeepScanLine reads the
  /// union of its sources' windows): uncompressed, and ZIPS.
  std::vector<std::string> raw, zips;
  DeepcutWindow window{0, 0, -1, -1};   // the union of the data windows
  DeepcutWindow display{0, 0, -1, -1};  // the files' display window
  std::vector<reference::Pixel> pixels;  // where the oracle checks

  std::vector<const Deep*> view() const;
};

/// Balls, Leaves and Trunks of LowResLeftView (in config.data_dir) as each tool reads a file:
/// deepcut through the OpenEXR loader (channel types kept), OpenImageIO through
/// ImageBuf::read; in-memory OpenEXR files (encode_exr) with the files' display window. False
/// when a file is missing (a "not run" row of set.group says so).
bool load_lowres(ImageSet& set, const Config& config, Results& res);

/// `deep` (images over any windows) handed to deepcut and OpenImageIO as copies in the same
/// channel types (half colours stay half).
void adopt(ImageSet& set, std::vector<Deep> deep);

/// Sets `window` and `display` and fills `raw` and `zips`, every file padded to `window`.
void encode_exr(ImageSet& set, const DeepcutWindow& display);

/// deepcut's times in the rows just made: symmetric and ordered coincidence policy.
struct DeepcutTimes {
  double symmetric = 0, ordered = 0;
};

/// Flatten of images[which]: deepcut with either coincidence policy, OpenImageIO flatten,
/// OpenEXR CompositeDeepScanLine of that image alone as an uncompressed in-memory file over
/// its own data window; timed alternately (measure_alternating).
DeepcutTimes flatten_rows(Results& res, const Config& config, ImageSet& set, std::size_t which);

/// Merge+flatten of every image: deepcut merge_flat with either policy, OpenImageIO
/// deep_merge of each next image into the merge so far then flatten, OpenEXR
/// CompositeDeepScanLine over the uncompressed in-memory files (and over the ZIPS ones when
/// `zips`); timed alternately.
DeepcutTimes merge_flatten_rows(Results& res, const Config& config, ImageSet& set, bool zips);

/// A row of `set` for `op` by `tool`, its inputs the images at `inputs` (every one if empty).
Row set_row(const ImageSet& set, const std::string& op, const std::string& tool,
            const std::vector<std::size_t>& inputs = {});

/// The timing, error and output size of a measured row.
void fill(Row& r, const Timing& t, const reference::Error& e, double out_bytes);

}  // namespace bench
