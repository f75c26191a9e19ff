// One operation of one tool on one set of inputs: build the tool's own copy of the inputs
// (untimed), time the operation, and score its result against the oracle.
#pragma once

#include "deep.hpp"
#include "measure.hpp"
#include "reference.hpp"

#include <string>
#include <vector>

namespace bench {

enum class Op { Flatten, MergeFlat, Merge };
enum class Tool { Deepcut, Oiio, OpenExr };

const char* name(Op op);
const char* name(Tool tool);
/// False where the tool has no such operation (OpenEXR has no deep merge).
bool has(Tool tool, Op op);

/// Inputs of a case (or of a crop of it) with the oracle's answers on a pixel subset,
/// computed when first asked for (or given by expect()).
struct Inputs {
  std::vector<Deep> owned;  // a crop's copies; empty when `deep` points at the full scene
  std::vector<const Deep*> deep;
  std::vector<reference::Pixel> pixels;

  const std::vector<reference::Rgba>& want(Op op);
  /// Scores `op` against `want` instead of the oracle of `deep` (a derived input, such as a
  /// merge of other files, scored against the oracle of those files).
  void expect(Op op, std::vector<reference::Rgba> want);
  uint64_t samples(Op op) const;
  double bytes(Op op) const;

 private:
  std::vector<reference::Rgba> merged_, first_;
  bool has_merged_ = false, has_first_ = false;
};

struct Outcome {
  Timing timing;
  reference::Error error;
  double out_bytes = 0;
};

/// Times `op` with `reps` repetitions after a warm-up (reps 0: the warm-up alone, as a
/// probe) and, when `score`, measures its error on in.pixels. Inputs hold two images (one
/// for Flatten, which uses the first).
Outcome run(Tool tool, Op op, Inputs& in, const Config& config, int reps, bool score);

/// The samples of a deepcut image at `pixels` only (every other pixel empty).
Deep sparse_from_deepcut(const deepcut::Image& image, const std::vector<reference::Pixel>& pixels);

}  // namespace bench
