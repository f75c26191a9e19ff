// The conformance vectors through the peers: OpenEXR's CompositeDeepScanLine and OpenImageIO's
// flatten / deep_merge / deep_holdout, each case's inputs written as one-pixel deep scanline
// files, and each peer's error against the oracle's answer beside deepcut's. This measures: it
// fails only if a peer cannot be run on the basic cases (so that it never measures nothing).
#include "vectors.hpp"

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfPartType.h>
// OpenImageIO: imageio.h before deepdata.h.
#include <OpenImageIO/imageio.h>
#include <OpenImageIO/deepdata.h>
#include <OpenImageIO/imagebuf.h>
#include <OpenImageIO/imagebufalgo.h>

#include <gtest/gtest.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <set>
#include <stdexcept>
#include <string>
#include <vector>

namespace {

namespace fs = std::filesystem;

const char* const kRgba[4] = {"R", "G", "B", "A"};

/// A temporary directory, removed with everything in it.
struct TempDir {
  fs::path path;
  TempDir() {
    path = fs::temp_directory_path() / ("deepcut_conformance_peers_" + std::to_string(::getpid()));
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() {
    std::error_code ignored;
    fs::remove_all(path, ignored);
  }
};

bool coloured(const std::string& name) { return name == "AR" || name == "AG" || name == "AB"; }

/// The channels every input of the case is written with: R, G, B, A, then AR, AG, AB if any
/// input has them, then Z, and ZBack if any input has it.
std::vector<std::string> file_channels(const vectors::Case& c) {
  std::set<std::string> present;
  for (const vectors::Input& in : c.inputs) present.insert(in.channels.begin(), in.channels.end());
  std::vector<std::string> out{"R", "G", "B", "A"};
  if (present.count("AR") || present.count("AG") || present.count("AB")) {
    out.insert(out.end(), {"AR", "AG", "AB"});
  }
  out.push_back("Z");
  if (present.count("ZBack")) out.push_back("ZBack");
  return out;
}

/// Why the inputs cannot be written with one channel set, or "".
std::string unwritable(const vectors::Case& c) {
  if (c.sliced) return "a depth slice: the peers are handed whole inputs";
  for (const vectors::Input& in : c.inputs) {
    if (!in.column("A") && in.count > 0) return "an input has coloured alpha but no A";
    if (!in.column("Z") && in.count > 0) return "an input has no Z";
  }
  return "";
}

/// Input `in` over `names`: colours missing are 0, a missing ZBack is Z (a point), a missing
/// AR/AG/AB is A (grey alpha); the same samples in the same stored order.
std::vector<std::vector<float>> columns_for(const vectors::Input& in, const std::vector<std::string>& names) {
  std::vector<std::vector<float>> out;
  for (const std::string& n : names) {
    if (const std::vector<float>* col = in.column(n)) {
      out.push_back(*col);
    } else if (n == "ZBack") {
      out.push_back(*in.column("Z"));
    } else if (coloured(n)) {
      out.push_back(*in.column("A"));
    } else {
      out.push_back(std::vector<float>(in.count, 0.0f));
    }
  }
  return out;
}

/// Writes a one-pixel deep scanline file of FLOAT channels.
void write_deep_exr(const std::string& path, const vectors::Input& in, const std::vector<std::string>& names) {
  std::vector<std::vector<float>> cols = columns_for(in, names);
  Imf::Header header(1, 1);
  header.setType(Imf::DEEPSCANLINE);
  header.compression() = Imf::NO_COMPRESSION;
  for (const std::string& n : names) header.channels().insert(n, Imf::Channel(Imf::FLOAT));
  Imf::DeepScanLineOutputFile file(path.c_str(), header);
  Imf::DeepFrameBuffer fb;
  unsigned int count = in.count;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT, reinterpret_cast<char*>(&count), 0, 0));
  std::vector<float*> pointers(names.size());
  for (std::size_t c = 0; c < names.size(); ++c) {
    pointers[c] = cols[c].data();
    fb.insert(names[c], Imf::DeepSlice(Imf::FLOAT, reinterpret_cast<char*>(&pointers[c]), 0, 0, sizeof(float)));
  }
  file.setFrameBuffer(fb);
  file.writePixels(1);
}

using Rgba = std::map<std::string, double>;

/// Imf::CompositeDeepScanLine over every file, into a FLOAT frame buffer.
Rgba openexr_composite(const std::vector<std::string>& paths) {
  std::vector<std::unique_ptr<Imf::DeepScanLineInputFile>> files;
  Imf::CompositeDeepScanLine comp;
  for (const std::string& p : paths) {
    files.push_back(std::make_unique<Imf::DeepScanLineInputFile>(p.c_str()));
    comp.addSource(files.back().get());
  }
  float values[4] = {0, 0, 0, 0};
  Imf::FrameBuffer fb;
  for (int c = 0; c < 4; ++c) fb.insert(kRgba[c], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(&values[c]), 0, 0));
  comp.setFrameBuffer(fb);
  comp.readPixels(0, 0);
  Rgba out;
  for (int c = 0; c < 4; ++c) out[kRgba[c]] = values[c];
  return out;
}

OIIO::ImageBuf oiio_read(const std::string& path) {
  OIIO::ImageBuf buf(path);
  if (!buf.read(0, 0, true)) throw std::runtime_error("OpenImageIO cannot read " + path + ": " + buf.geterror());
  if (!buf.deep()) throw std::runtime_error(path + " is not deep");
  return buf;
}

OIIO::ImageBuf checked(OIIO::ImageBuf buf, const char* what) {
  if (buf.has_error()) throw std::runtime_error(std::string(what) + ": " + buf.geterror());
  return buf;
}

/// deep_merge pairwise, left to right (one input: itself).
OIIO::ImageBuf oiio_merge_all(const std::vector<OIIO::ImageBuf>& bufs) {
  OIIO::ImageBuf merged = bufs.front().copy(OIIO::TypeUnknown);
  for (std::size_t i = 1; i < bufs.size(); ++i) {
    merged = checked(OIIO::ImageBufAlgo::deep_merge(merged, bufs[i]), "deep_merge");
  }
  return merged;
}

Rgba oiio_flat_values(const OIIO::ImageBuf& deep) {
  const OIIO::ImageBuf flat = checked(OIIO::ImageBufAlgo::flatten(deep), "flatten");
  Rgba out;
  for (const char* n : kRgba) {
    const int index = flat.spec().channelindex(n);
    if (index < 0) throw std::runtime_error(std::string("the flattened image has no channel ") + n);
    out[n] = flat.getchannel(0, 0, 0, index);
  }
  return out;
}

/// OIIO on the case: flatten (one element), deep_merge then flatten (several), and with
/// holdouts deep_holdout(merged elements, merged holdouts) then flatten.
Rgba oiio_composite(const std::vector<std::string>& element_paths, const std::vector<std::string>& holdout_paths) {
  std::vector<OIIO::ImageBuf> elements, holdouts;
  for (const std::string& p : element_paths) elements.push_back(oiio_read(p));
  for (const std::string& p : holdout_paths) holdouts.push_back(oiio_read(p));
  OIIO::ImageBuf merged = oiio_merge_all(elements);
  if (!holdouts.empty()) {
    merged = checked(OIIO::ImageBufAlgo::deep_holdout(merged, oiio_merge_all(holdouts)), "deep_holdout");
  }
  return oiio_flat_values(merged);
}

/// A peer's (or deepcut's) error on a case: max |got - want| over the expected R, G, B, A.
struct Score {
  std::optional<double> error;  // nullopt: n/a
  std::string note;             // why n/a
};

double rgba_error(const vectors::Case& c, const Rgba& got) {
  double err = 0;
  for (const vectors::Expected& e : c.expected) {
    const auto it = got.find(e.channel);
    if (it == got.end()) continue;
    const double d = std::fabs(it->second - e.value);
    err = std::isnan(d) ? INFINITY : std::fmax(err, d);
  }
  return err;
}

std::string show(const std::optional<double>& e) {
  if (!e) return "n/a";
  char text[32];
  std::snprintf(text, sizeof text, "%.2e", *e);
  return text;
}

struct Row {
  std::string name, setting, inputs, op;
  bool holdouts = false;
  double deepcut_rel = 0;
  std::optional<double> deepcut_f32, openexr, oiio;
  std::vector<std::string> notes;
};

struct Tally {
  int within = 0, ran = 0;
  void add(const std::optional<double>& e) {
    if (!e) return;
    ++ran;
    if (*e <= 1e-6) ++within;
  }
  std::string show() const { return std::to_string(within) + "/" + std::to_string(ran); }
};

TEST(ConformancePeers, OpenExrAndOpenImageIoAgainstTheOracle) {
  const std::vector<vectors::Case> cases = vectors::load();
  ASSERT_FALSE(cases.empty());
  TempDir tmp;
  const std::set<std::string> basic{"single_point", "alpha_one_point", "unsorted_points"};
  std::set<std::string> exr_ran, oiio_ran;
  std::map<std::string, double> basic_exr, basic_oiio;
  std::vector<Row> rows;
  int file_index = 0;
  for (const vectors::Case& c : cases) {
    Row row;
    row.name = c.name;
    row.setting = c.model + "/" + c.coincidence;
    row.holdouts = c.has_holdout();
    int n_elements = 0, n_holdouts = 0;
    for (const vectors::Input& in : c.inputs) (in.part == DEEPCUT_PART_HOLDOUT ? n_holdouts : n_elements)++;
    row.inputs = std::to_string(n_elements) + "E" + (n_holdouts ? "+" + std::to_string(n_holdouts) + "H" : "");

    // deepcut: relative error of the double path over every expected channel, and |error| of
    // the float path over R, G, B, A (the figure comparable with the peers', which are float).
    const vectors::Answers a = vectors::run_deepcut(c);
    Rgba deepcut_f32;
    bool complete = a.refused.empty();
    for (std::size_t i = 0; i < c.expected.size(); ++i) {
      const double want = c.expected[i].value;
      if (a.has_f64[i] && want != 0) {
        row.deepcut_rel = std::fmax(row.deepcut_rel, std::fabs(a.f64[i] - want) / std::fabs(want));
      }
      complete = complete && a.has_f64[i] && a.has_f32[i];
      if (a.has_f32[i]) deepcut_f32[c.expected[i].channel] = a.f32[i];
    }
    if (complete) {
      row.deepcut_f32 = rgba_error(c, deepcut_f32);
    } else {
      row.notes.push_back("deepcut refused: " + a.refused);
    }

    // The files, shared by both peers.
    const std::string why_not = unwritable(c);
    std::vector<std::string> element_paths, holdout_paths, all_paths;
    bool has_coloured = false;
    if (why_not.empty()) {
      const std::vector<std::string> names = file_channels(c);
      has_coloured = std::find(names.begin(), names.end(), "AR") != names.end();
      for (const vectors::Input& in : c.inputs) {
        const std::string path = (tmp.path / ("input" + std::to_string(file_index++) + ".exr")).string();
        write_deep_exr(path, in, names);
        (in.part == DEEPCUT_PART_HOLDOUT ? holdout_paths : element_paths).push_back(path);
        all_paths.push_back(path);
      }
    } else {
      row.notes.push_back("peers n/a: " + why_not);
    }

    // OpenEXR: merges and flattens of elements only, grey alpha only.
    if (!why_not.empty()) {
    } else if (n_holdouts > 0) {
      row.notes.push_back("OpenEXR n/a: no holdouts");
    } else if (has_coloured) {
      row.notes.push_back("OpenEXR n/a: coloured alpha (needs channels named exactly Z and A)");
    } else {
      try {
        row.openexr = rgba_error(c, openexr_composite(all_paths));
        exr_ran.insert(c.name);
        if (basic.count(c.name)) basic_exr[c.name] = *row.openexr;
      } catch (const std::exception& e) {
        row.notes.push_back(std::string("OpenEXR threw: ") + e.what());
      }
    }

    // OpenImageIO.
    if (why_not.empty() && n_elements > 0) {
      row.op = n_holdouts ? "deep_holdout" : n_elements > 1 ? "deep_merge" : "flatten";
      try {
        row.oiio = rgba_error(c, oiio_composite(element_paths, holdout_paths));
        oiio_ran.insert(c.name);
        if (basic.count(c.name)) basic_oiio[c.name] = *row.oiio;
      } catch (const std::exception& e) {
        row.notes.push_back(std::string("OpenImageIO threw: ") + e.what());
      }
    }
    rows.push_back(std::move(row));
  }

  // The table, then the summary.
  std::cout << "[figures] Conformance vectors through the peers: deepcut's largest relative error (f64 "
               "path, every expected channel) and each one's largest |error| over R, G, B, A (deepcut's "
               "f32 path, OpenEXR CompositeDeepScanLine, OpenImageIO flatten / deep_merge+flatten / "
               "deep_holdout+flatten) against the 50-digit oracle"
            << std::endl;
  std::cout << "[figures] | case | model/coincidence | inputs | deepcut rel (f64) | deepcut abs (f32) | OpenEXR abs "
               "| OIIO abs | OIIO op | notes |"
            << std::endl;
  std::cout << "[figures] |---|---|---|---|---|---|---|---|---|" << std::endl;
  Tally t_deepcut_merge, t_exr, t_oiio_merge, t_deepcut_holdout, t_oiio_holdout, t_deepcut_all;
  for (const Row& r : rows) {
    std::string notes;
    for (const std::string& n : r.notes) notes += (notes.empty() ? "" : "; ") + n;
    char rel[32];
    std::snprintf(rel, sizeof rel, "%.2e", r.deepcut_rel);
    std::cout << "[figures] | " << r.name << " | " << r.setting << " | " << r.inputs << " | " << rel << " | "
              << show(r.deepcut_f32) << " | " << show(r.openexr) << " | " << show(r.oiio) << " | "
              << (r.op.empty() ? "n/a" : r.op) << " | " << notes << " |" << std::endl;
    t_deepcut_all.add(r.deepcut_f32);
    if (r.holdouts) {
      t_deepcut_holdout.add(r.deepcut_f32);
      t_oiio_holdout.add(r.oiio);
    } else {
      t_deepcut_merge.add(r.deepcut_f32);
      t_oiio_merge.add(r.oiio);
    }
    t_exr.add(r.openexr);
  }
  std::cout << "[figures] peers summary (within 1e-6 of the oracle, max |error| over R,G,B,A; within/ran): "
            << "elements only (merge/flatten, " << t_deepcut_merge.ran << " cases): deepcut f32 "
            << t_deepcut_merge.show() << ", OpenEXR CompositeDeepScanLine " << t_exr.show()
            << ", OpenImageIO flatten/deep_merge " << t_oiio_merge.show() << std::endl;
  std::cout << "[figures] peers summary: with holdouts (" << t_deepcut_holdout.ran << " cases): deepcut f32 "
            << t_deepcut_holdout.show() << ", OpenImageIO deep_holdout (not a cutout) " << t_oiio_holdout.show()
            << ", OpenEXR n/a; all cases: deepcut f32 " << t_deepcut_all.show() << std::endl;

  // Fail only if a peer could not be run on the basic cases, where any correct compositor is
  // exact to float rounding (a wrong answer there means this harness is broken).
  for (const std::string& name : basic) {
    ASSERT_TRUE(exr_ran.count(name)) << "OpenEXR could not be run on " << name;
    ASSERT_TRUE(oiio_ran.count(name)) << "OpenImageIO could not be run on " << name;
  }
  EXPECT_LE(basic_exr["single_point"], 1e-6) << "OpenEXR on one point: the harness is broken";
  EXPECT_LE(basic_oiio["single_point"], 1e-6) << "OpenImageIO on one point: the harness is broken";
  EXPECT_LE(basic_exr["alpha_one_point"], 1e-6) << "OpenEXR on sorted points: the harness is broken";
}

}  // namespace
