// A small hand-made deep image (2x1 pixels: two samples, then one) and its descriptor, for
// tests that need no files.
#pragma once

#include <deepcut.hpp>

#include <array>
#include <vector>

struct TinyImage {
  std::array<uint32_t, 2> counts{2, 1};
  // Premultiplied colour, as in EXR: pixel 0 is red at alpha .5 in front of opaque blue, pixel 1
  // green at alpha .25.
  std::vector<float> R{0.5f, 0, 0}, G{0, 0, 0.25f}, B{0, 1, 0}, A{0.5f, 1, 0.25f}, Z{1, 2, 3};
  std::vector<DeepcutChannel> channels;

  TinyImage() { rebuild(); }

  void rebuild() {
    channels = {
        deepcut::contiguous_channel("R", DEEPCUT_TYPE_FLOAT, R.data()),
        deepcut::contiguous_channel("G", DEEPCUT_TYPE_FLOAT, G.data()),
        deepcut::contiguous_channel("B", DEEPCUT_TYPE_FLOAT, B.data()),
        deepcut::contiguous_channel("A", DEEPCUT_TYPE_FLOAT, A.data()),
        deepcut::contiguous_channel("Z", DEEPCUT_TYPE_FLOAT, Z.data()),
    };
  }

  DeepcutImageDesc desc() const {
    DeepcutImageDesc d{};
    d.window = DeepcutWindow{0, 0, 1, 0};
    d.counts = counts.data();
    d.channels = channels.data();
    d.channel_count = channels.size();
    d.value_policy = DEEPCUT_VALUES_REJECT;
    return d;
  }

  deepcut::Image image() const { return deepcut::Image::create(desc()); }
};
