// Deep EXR I/O speed, OpenEXR 3.1 against deepcut, in one process with the same thread count:
//   read:  Imf::DeepScanLineInputFile into a DeepFrameBuffer  vs  deepcut_read_exr
//   write: Imf::DeepScanLineOutputFile (ZIPS)                 vs  deepcut_write_exr (ZIPS)
// Median of N repetitions (default 5); MB/s of the file's size (1 MB = 1e6 bytes) and
// millions of samples per second. Prints a markdown table.
//
//   bench_io [--threads N] [--reps N] [--tmp DIR] file.exr...
//
// Threads: OpenEXR's global pool (Imf::setGlobalThreadCount(N)) and deepcut_write_exr's
// `threads` argument are both N. deepcut_read_exr has no thread argument: it decodes on every
// core, so N should be the core count for a fair read comparison (the default).
#include <deepcut.hpp>

#include <OpenEXR/ImfChannelList.h>
#include <OpenEXR/ImfDeepFrameBuffer.h>
#include <OpenEXR/ImfDeepScanLineInputFile.h>
#include <OpenEXR/ImfDeepScanLineOutputFile.h>
#include <OpenEXR/ImfHeader.h>
#include <OpenEXR/ImfPartType.h>
#include <OpenEXR/ImfThreading.h>

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <iostream>
#include <stdexcept>
#include <string>
#include <thread>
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

double median_seconds(int reps, const std::function<void()>& f) {
  std::vector<double> t;
  for (int i = 0; i < reps; ++i) {
    const auto start = std::chrono::steady_clock::now();
    f();
    t.push_back(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count());
  }
  std::sort(t.begin(), t.end());
  return t[t.size() / 2];
}

struct Row {
  std::string file;
  std::string op;
  uint64_t bytes_exr, bytes_dc, samples;
  double exr_s, dc_s;
};

void print_row(const Row& r) {
  auto mbs = [](uint64_t bytes, double s) { return double(bytes) / 1e6 / s; };
  auto msps = [&](double s) { return double(r.samples) / 1e6 / s; };
  std::printf("| %s | %s | %.3f | %.1f | %.1f | %.3f | %.1f | %.1f | %.2f |\n", r.file.c_str(), r.op.c_str(),
              r.exr_s * 1e3, mbs(r.bytes_exr, r.exr_s), msps(r.exr_s), r.dc_s * 1e3, mbs(r.bytes_dc, r.dc_s),
              msps(r.dc_s), r.exr_s / r.dc_s);
}

}  // namespace

int main(int argc, char** argv) {
  unsigned threads = std::max(1u, std::thread::hardware_concurrency());
  int reps = 5;
  fs::path tmp = fs::temp_directory_path() / ("deepcut_bench_io_" + std::to_string(::getpid()));
  std::vector<std::string> files;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    if (a == "--threads" && i + 1 < argc) {
      threads = unsigned(std::max(1, std::atoi(argv[++i])));
    } else if (a == "--reps" && i + 1 < argc) {
      reps = std::max(1, std::atoi(argv[++i]));
    } else if (a == "--tmp" && i + 1 < argc) {
      tmp = argv[++i];
    } else if (!a.empty() && a[0] == '-') {
      std::cerr << "usage: bench_io [--threads N] [--reps N] [--tmp DIR] file.exr...\n";
      return 2;
    } else {
      files.push_back(a);
    }
  }
  if (files.empty()) {
    std::cerr << "usage: bench_io [--threads N] [--reps N] [--tmp DIR] file.exr...\n";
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
      const double exr_read = median_seconds(reps, [&] { exr = read_openexr(path); });
      const double dc_read = median_seconds(reps, [&] { image = read_deepcut(path); });
      rows.push_back({name, "read", size, size, exr.total, exr_read, dc_read});

      const std::string out_exr = (tmp / ("openexr_" + name)).string();
      const std::string out_dc = (tmp / ("deepcut_" + name)).string();
      const double exr_write = median_seconds(reps, [&] { write_openexr(exr, out_exr); });
      const double dc_write = median_seconds(reps, [&] {
        deepcut::check(deepcut_write_exr(image.get(), out_dc.c_str(), DEEPCUT_COMPRESSION_ZIPS, threads));
      });
      rows.push_back({name, "write ZIPS", fs::file_size(out_exr), fs::file_size(out_dc), exr.total, exr_write,
                      dc_write});
      std::cerr << name << " done\n";
    }
  } catch (const std::exception& e) {
    std::cerr << "bench_io: " << e.what() << "\n";
    fs::remove_all(tmp);
    return 1;
  }
  fs::remove_all(tmp);

  std::printf("Median of %d runs, %u threads (Imf::setGlobalThreadCount(%u); deepcut_write_exr threads=%u; "
              "deepcut_read_exr decodes on every core, %u here). MB/s of file size (1e6 bytes: the input for "
              "reads, each library's own output for writes), Msamples/s of deep samples; ratio = OpenEXR time / "
              "deepcut time (> 1: deepcut faster).\n\n",
              reps, threads, threads, threads, std::max(1u, std::thread::hardware_concurrency()));
  std::printf("| file | op | OpenEXR ms | OpenEXR MB/s | OpenEXR Msamples/s | deepcut ms | deepcut MB/s | "
              "deepcut Msamples/s | ratio |\n");
  std::printf("|---|---|---:|---:|---:|---:|---:|---:|---:|\n");
  for (const Row& r : rows) print_row(r);
  return 0;
}
