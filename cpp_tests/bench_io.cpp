// EXR I/O speed, OpenEXR (the one it is built against: Debian's 3.1 through CMake, a newer one
// through scripts/bench_openexr_newer.sh) against deepcut, in one process with the same
// thread count:
//   read:       Imf::DeepScanLineInputFile into a DeepFrameBuffer  vs  deepcut_read_exr
//   write ZIPS: Imf::DeepScanLineOutputFile (ZIPS)                 vs  deepcut_write_exr (ZIPS)
//   write flat: Imf::OutputFile (ZIP, HALF channels)               vs  deepcut_write_flat_exr
//               (half) of deepcut's flatten of the file. OpenEXR's writer takes the values
//               already converted to half (it cannot convert on output), untimed; deepcut's
//               converts its floats inside the timing.
//   composite:  with --composite A.exr B.exr ...: Imf::CompositeDeepScanLine over the files
//               into FLOAT R, G, B, A  vs  deepcut_read_exr of each and deepcut_merge_flat,
//               both from the files on disk; the largest difference of the two results.
//               CompositeDeepScanLine reads every source over the union of their data
//               windows, which OpenEXR refuses for a file whose own window is smaller, so the
//               inputs are first written (untimed, ZIPS, by deepcut) over that union, and both
//               libraries read those copies.
// The two libraries alternate within each repetition (who goes first alternates too); median
// times of N repetitions (default 5), MB/s of the file's size (1 MB = 1e6 bytes) and millions
// of samples per second (deep samples; pixels for flat writes), and the median of the
// repetitions' time ratios. Prints a markdown table.
//
//   bench_io [--threads N] [--reps N] [--tmp DIR] [--composite A.exr B.exr ... --] file.exr...
//
// Threads: OpenEXR's global pool (Imf::setGlobalThreadCount(N)) and deepcut_write_exr's
// `threads` argument are both N. deepcut_read_exr and deepcut_write_flat_exr have no thread
// argument: they work on every core, so N should be the core count for a fair comparison
// (the default).
#include <deepcut.hpp>

#include <Imath/half.h>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfFrameBuffer.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfOutputFile.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenEXR/OpenEXRConfig.h>

#include <unistd.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <memory>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace fs = std::filesystem;

namespace {

std::size_t type_size(Imf::PixelType t) { return t == Imf::HALF ? 2 : 4; }

// A deep scanline file in OpenEXR's frame buffer form: counts and per-pixel pointers into one
// allocation per channel.
struct ExrDeep {
  Imf::Header header;
  std::vector<unsigned int> counts;
  struct Channel {
    std::string name;
    Imf::PixelType type;
    std::vector<char> data;
    std::vector<char*> pointers;
  };
  std::vector<Channel> channels;
  uint64_t total = 0;
};

ExrDeep read_openexr(const std::string& path) {
  Imf::DeepScanLineInputFile file(path.c_str());
  ExrDeep d;
  d.header = file.header();
  const Imath::Box2i dw = d.header.dataWindow();
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::size_t pixels = width * std::size_t(dw.max.y - dw.min.y + 1);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  d.counts.assign(pixels, 0);
  for (auto it = d.header.channels().begin(); it != d.header.channels().end(); ++it) {
    d.channels.push_back({it.name(), it.channel().type, {}, std::vector<char*>(pixels, nullptr)});
  }
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(Imf::UINT,
                                       reinterpret_cast<char*>(d.counts.data()) - origin * 4, 4, 4 * width));
  for (ExrDeep::Channel& c : d.channels) {
    fb.insert(c.name, Imf::DeepSlice(c.type,
                                     reinterpret_cast<char*>(c.pointers.data()) -
                                         origin * std::ptrdiff_t(sizeof(char*)),
                                     sizeof(char*), sizeof(char*) * width, type_size(c.type)));
  }
  file.setFrameBuffer(fb);
  file.readPixelSampleCounts(dw.min.y, dw.max.y);
  for (unsigned int n : d.counts) d.total += n;
  for (ExrDeep::Channel& c : d.channels) {
    const std::size_t ts = type_size(c.type);
    c.data.resize(std::size_t(d.total) * ts);
    std::size_t at = 0;
    for (std::size_t p = 0; p < pixels; ++p) {
      c.pointers[p] = d.counts[p] ? c.data.data() + at * ts : nullptr;
      at += d.counts[p];
    }
  }
  file.readPixels(dw.min.y, dw.max.y);
  return d;
}

void write_openexr(const ExrDeep& d, const std::string& path) {
  Imf::Header h(d.header.displayWindow(), d.header.dataWindow());
  h.setType(Imf::DEEPSCANLINE);
  h.compression() = Imf::ZIPS_COMPRESSION;
  for (const ExrDeep::Channel& c : d.channels) h.channels().insert(c.name, Imf::Channel(c.type));
  const Imath::Box2i dw = h.dataWindow();
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  Imf::DeepScanLineOutputFile file(path.c_str(), h);
  Imf::DeepFrameBuffer fb;
  fb.insertSampleCountSlice(Imf::Slice(
      Imf::UINT, reinterpret_cast<char*>(const_cast<unsigned int*>(d.counts.data())) - origin * 4, 4, 4 * width));
  for (const ExrDeep::Channel& c : d.channels) {
    fb.insert(c.name, Imf::DeepSlice(c.type,
                                     reinterpret_cast<char*>(const_cast<char**>(c.pointers.data())) -
                                         origin * std::ptrdiff_t(sizeof(char*)),
                                     sizeof(char*), sizeof(char*) * width, type_size(c.type)));
  }
  file.setFrameBuffer(fb);
  file.writePixels(dw.max.y - dw.min.y + 1);
}

deepcut::Image read_deepcut(const std::string& path) {
  DeepcutImage* out = nullptr;
  deepcut::check(deepcut_read_exr(path.c_str(), nullptr, -1, DEEPCUT_VALUES_REJECT, nullptr, &out));
  return deepcut::Image(out);
}

// A flat image as interleaved halves (deepcut's channel order), the input of OpenEXR's writer.
struct FlatData {
  DeepcutWindow window{};
  std::vector<std::string> names;
  std::vector<half> values;
};

FlatData flat_data(const deepcut::Flat& flat) {
  FlatData d;
  d.window = flat.window();
  d.names = flat.channel_names();
  const std::size_t n = d.names.size();
  d.values.assign(deepcut::pixel_count(d.window) * n, half(0.0f));
  for (std::size_t c = 0; c < n; ++c) {
    const std::vector<float> v = flat.read(d.names[c]);
    for (std::size_t p = 0; p < v.size(); ++p) d.values[p * n + c] = half(v[p]);
  }
  return d;
}

// OpenEXR's flat writer with deepcut's choices: ZIP, HALF channels, display window = data window.
void write_openexr_flat(const FlatData& d, const std::string& path) {
  const Imath::Box2i dw(Imath::V2i(d.window.x_min, d.window.y_min), Imath::V2i(d.window.x_max, d.window.y_max));
  Imf::Header h(dw, dw);
  h.compression() = Imf::ZIP_COMPRESSION;
  const std::size_t n = d.names.size();
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  Imf::FrameBuffer fb;
  for (std::size_t c = 0; c < n; ++c) {
    h.channels().insert(d.names[c], Imf::Channel(Imf::HALF));
    char* base = reinterpret_cast<char*>(const_cast<half*>(d.values.data() + c)) -
                 origin * std::ptrdiff_t(n * sizeof(half));
    fb.insert(d.names[c], Imf::Slice(Imf::HALF, base, n * sizeof(half), n * sizeof(half) * width));
  }
  Imf::OutputFile file(path.c_str(), h);
  file.setFrameBuffer(fb);
  file.writePixels(dw.max.y - dw.min.y + 1);
}

// R, G, B, A over a window, one plane each.
struct Rgba {
  DeepcutWindow window{};
  std::array<std::vector<float>, 4> c;
};

const char* const kRgba[4] = {"R", "G", "B", "A"};

// OpenEXR's own deep compositing: every file opened, added as a source, read into FLOAT
// R, G, B, A over the union of their data windows.
Rgba composite_openexr(const std::vector<std::string>& paths, unsigned threads) {
  std::vector<std::unique_ptr<Imf::DeepScanLineInputFile>> files;
  Imf::CompositeDeepScanLine comp;
  for (const std::string& p : paths) {
    files.push_back(std::make_unique<Imf::DeepScanLineInputFile>(p.c_str(), int(threads)));
    comp.addSource(files.back().get());
  }
  const Imath::Box2i dw = comp.dataWindow();
  Rgba out;
  out.window = {dw.min.x, dw.min.y, dw.max.x, dw.max.y};
  const std::size_t width = std::size_t(dw.max.x - dw.min.x + 1);
  const std::ptrdiff_t origin = std::ptrdiff_t(dw.min.x) + std::ptrdiff_t(dw.min.y) * std::ptrdiff_t(width);
  Imf::FrameBuffer fb;
  for (int k = 0; k < 4; ++k) {
    out.c[k].assign(deepcut::pixel_count(out.window), 0.0f);
    fb.insert(kRgba[k], Imf::Slice(Imf::FLOAT, reinterpret_cast<char*>(out.c[k].data() - origin), sizeof(float),
                                   sizeof(float) * width));
  }
  comp.setFrameBuffer(fb);
  comp.readPixels(dw.min.y, dw.max.y);
  return out;
}

// deepcut's: every file read, merged to flat.
deepcut::Flat composite_deepcut(const std::vector<std::string>& paths) {
  std::vector<deepcut::Image> images;
  for (const std::string& p : paths) images.push_back(read_deepcut(p));
  deepcut::Images refs(images.begin(), images.end());
  return deepcut::merge_flat(refs);
}

// The largest |difference| of the two over R, G, B, A, a pixel outside either window being 0.
double largest_difference(const Rgba& exr, const deepcut::Flat& dc) {
  const DeepcutWindow w = dc.window();
  const std::size_t ew = std::size_t(exr.window.x_max - exr.window.x_min + 1);
  const std::size_t dw = std::size_t(w.x_max - w.x_min + 1);
  auto value = [](const std::vector<float>& v, const DeepcutWindow& win, std::size_t width, int x, int y) {
    if (x < win.x_min || x > win.x_max || y < win.y_min || y > win.y_max) return 0.0f;
    return v[std::size_t(y - win.y_min) * width + std::size_t(x - win.x_min)];
  };
  const int x0 = std::min(w.x_min, exr.window.x_min), x1 = std::max(w.x_max, exr.window.x_max);
  const int y0 = std::min(w.y_min, exr.window.y_min), y1 = std::max(w.y_max, exr.window.y_max);
  double worst = 0.0;
  for (int k = 0; k < 4; ++k) {
    const std::vector<float> d = dc.read(kRgba[k]);
    for (int y = y0; y <= y1; ++y)
      for (int x = x0; x <= x1; ++x)
        worst = std::max(worst, std::fabs(double(value(exr.c[k], exr.window, ew, x, y)) -
                                          double(value(d, w, dw, x, y))));
  }
  return worst;
}

using Clock = std::chrono::steady_clock;

double seconds_of(const std::function<void()>& f) {
  const auto start = Clock::now();
  f();
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double median(std::vector<double> t) {
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

// `exr` and `dc` run alternately, `reps` times each: the median time of each, and the median
// of the ratios of the two runs of each repetition (each pair close in time, so load from
// elsewhere that changes between repetitions cancels out of the ratio).
struct Timing {
  double exr_s, dc_s, ratio;
};

Timing alternating(int reps, const std::function<void()>& exr, const std::function<void()>& dc) {
  std::vector<double> te, td, ratios;
  for (int i = 0; i < reps; ++i) {
    if (i % 2 == 0) {
      te.push_back(seconds_of(exr));
      td.push_back(seconds_of(dc));
    } else {
      td.push_back(seconds_of(dc));
      te.push_back(seconds_of(exr));
    }
    ratios.push_back(te.back() / td.back());
  }
  return {median(te), median(td), median(ratios)};
}

struct Row {
  std::string file;
  std::string op;
  uint64_t bytes_exr, bytes_dc, samples;
  Timing t;
  std::string difference = "";
};

void print_row(const Row& r) {
  auto mbs = [](uint64_t bytes, double s) { return double(bytes) / 1e6 / s; };
  auto msps = [&](double s) { return double(r.samples) / 1e6 / s; };
  std::printf("| %s | %s | %.3f | %.1f | %.1f | %.3f | %.1f | %.1f | %.2f | %s |\n", r.file.c_str(), r.op.c_str(),
              r.t.exr_s * 1e3, mbs(r.bytes_exr, r.t.exr_s), msps(r.t.exr_s), r.t.dc_s * 1e3,
              mbs(r.bytes_dc, r.t.dc_s), msps(r.t.dc_s), r.t.ratio, r.difference.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  int reps = 5;
  fs::path tmp = fs::temp_directory_path() / ("deepcut_bench_io_" + std::to_string(::getpid()));
  std::vector<std::string> files, composite;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) {
      threads = unsigned(std::max(1, std::atoi(argv[++i])));
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--tmp" && i + 1 < argc) {
      tmp = argv[++i];
    } else if (a == "--composite") {
      while (i + 1 < argc && std::string(argv[i + 1]) != "--") composite.push_back(argv[++i]);
      ++i;  // the "--"
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "usage: bench_io [--threads N] [--reps N] [--tmp DIR] [--composite A.exr B.exr ... --] file.exr...\n";
      return 2;
    } else {
      files.push_back(a);
    }
  }
  if (files.empty() && composite.empty()) {
    std::cerr << "usage: bench_io [--threads N] [--reps N] [--tmp DIR] [--composite A.exr B.exr ... --] file.exr...\n";
    return 2;
  }
  Imf::setGlobalThreadCount(int(threads));
  fs::create_directories(tmp);

  std::vector<Row> rows;
  try {
    for (const std::string& path : files) {
      const std::string name = fs::path(path).filename().string();
      const uint64_t size = fs::file_size(path);
      // Warm the page cache and both libraries once, untimed.
      ExrDeep exr = read_openexr(path);
      deepcut::Image image = read_deepcut(path);
      if (image.total_samples() != exr.total) throw std::runtime_error(name + ": sample totals differ");
      const Timing read =
          alternating(reps, [&] { exr = read_openexr(path); }, [&] { image = read_deepcut(path); });
      rows.push_back({name, "read", size, size, exr.total, read});

      const std::string out_exr = (tmp / ("openexr_" + name)).string();
      const std::string out_dc = (tmp / ("deepcut_" + name)).string();
      const Timing write = alternating(
          reps, [&] { write_openexr(exr, out_exr); },
          [&] { deepcut::check(deepcut_write_exr(image.get(), out_dc.c_str(), DEEPCUT_COMPRESSION_ZIPS, threads)); });
      rows.push_back({name, "write ZIPS", fs::file_size(out_exr), fs::file_size(out_dc), exr.total, write});

      const deepcut::Flat flat = deepcut::flatten(image);
      const FlatData flat_values = flat_data(flat);
      const std::string flat_exr = (tmp / ("openexr_flat_" + name)).string();
      const std::string flat_dc = (tmp / ("deepcut_flat_" + name)).string();
      const Timing flat_write = alternating(
          reps, [&] { write_openexr_flat(flat_values, flat_exr); },
          [&] { deepcut::check(deepcut_write_flat_exr(flat.get(), flat_dc.c_str(), 1)); });
      rows.push_back({name, "write flat ZIP", fs::file_size(flat_exr), fs::file_size(flat_dc),
                      deepcut::pixel_count(flat_values.window), flat_write});
      std::cerr << name << " done\n";
    }
    if (!composite.empty()) {
      uint64_t bytes = 0, samples = 0;
      std::string names;
      DeepcutWindow all{};
      for (std::size_t i = 0; i < composite.size(); ++i) {
        const DeepcutWindow w = read_deepcut(composite[i]).window();
        all = i == 0 ? w
                     : DeepcutWindow{std::min(all.x_min, w.x_min), std::min(all.y_min, w.y_min),
                                     std::max(all.x_max, w.x_max), std::max(all.y_max, w.y_max)};
      }
      for (std::string& p : composite) {
        names += (names.empty() ? "" : " + ") + fs::path(p).filename().string();
        const std::string padded = (tmp / ("union_" + fs::path(p).filename().string())).string();
        const deepcut::Image image = deepcut::crop(read_deepcut(p), all);
        deepcut::check(deepcut_write_exr(image.get(), padded.c_str(), DEEPCUT_COMPRESSION_ZIPS, threads));
        p = padded;
      }
      for (const std::string& p : composite) {
        bytes += fs::file_size(p);
        samples += read_deepcut(p).total_samples();
      }
      Rgba exr = composite_openexr(composite, threads);
      deepcut::Flat dc = composite_deepcut(composite);
      const double diff = largest_difference(exr, dc);
      const Timing t = alternating(
          reps, [&] { exr = composite_openexr(composite, threads); }, [&] { dc = composite_deepcut(composite); });
      char text[64];
      std::snprintf(text, sizeof text, "%.3g", diff);
      rows.push_back({names, "read + composite to flat", bytes, bytes, samples, t, text});
      std::cerr << "composite done\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_io: " << e.what() << "\n";
    fs::remove_all(tmp);
    return 1;
  }
  fs::remove_all(tmp);

  std::printf("OpenEXR %s against deepcut. ", OPENEXR_VERSION_STRING);
  std::printf("Median of %d alternating runs, %u threads (Imf::setGlobalThreadCount(%u); deepcut_write_exr "
              "threads=%u; deepcut_read_exr and deepcut_write_flat_exr work on every core, %u here). MB/s of file "
              "size (1e6 bytes: the input for reads, each library's own output for writes), Msamples/s of deep "
              "samples (of pixels for flat writes); ratio = median over repetitions of OpenEXR time / deepcut "
              "time (> 1: deepcut faster); max |diff|: the largest difference of the two flat results over R, G, B, "
              "A (composites only).\n\n",
              reps, threads, threads, threads, std::max(1u, std::thread::hardware_concurrency()));
  std::printf("| file | op | OpenEXR ms | OpenEXR MB/s | OpenEXR Msamples/s | deepcut ms | deepcut MB/s | "
              "deepcut Msamples/s | ratio | max \\|diff\\| |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) print_row(r);
  return 0;
}
