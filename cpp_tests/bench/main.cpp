// bench_composite: deepcut against OpenImageIO and OpenEXR, speed against error, in one
// process with one thread count. Every tool gets the same inputs; every result is scored
// against the long-double oracle (reference.cpp) on a fixed random subset of pixels.
//
//   bench_composite [--threads N] [--reps N] [--quick] [--data DIR] [--out DIR]
//                   [--max-samples N] [--budget SECONDS] [--only lowres|sparse|synthetic|sweeps|toolkit]
//                   [--no-peers] [--whole-process FILE]
//
// --whole-process FILE: scripts/whole_process.py's timings of the deepcut command and
// oiiotool, reported beside the in-process cases and checked against their targets.
// Writes results.md, results.csv and results.json to --out (default bench/results) and
// prints the markdown.
#include "cases.hpp"

#include <OpenEXR/ImfCompositeDeepScanLine.h>
#include <OpenEXR/ImfThreading.h>
#include <OpenImageIO/imageio.h>

#include <cstdio>
#include <cstdlib>
#include <iostream>
#include <string>
#include <thread>

int main(int argc, char** argv) {
  bench::Config config;
  config.threads = std::max(1u, std::thread::hardware_concurrency());
  std::string out = "bench/results", only, whole_process;
  bool budget_given = false;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << "bench_composite: " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--threads") {
      config.threads = unsigned(std::max(1, std::atoi(value().c_str())));
    } else if (a == "--reps") {
      config.reps = std::max(1, std::atoi(value().c_str()));
    } else if (a == "--quick") {
      config.quick = true;
    } else if (a == "--data") {
      config.data_dir = value();
    } else if (a == "--out") {
      out = value();
    } else if (a == "--max-samples") {
      config.max_samples = std::strtoull(value().c_str(), nullptr, 10);
    } else if (a == "--budget") {
      config.budget_s = std::atof(value().c_str());
      budget_given = true;
    } else if (a == "--no-peers") {
      config.peers = false;
    } else if (a == "--only") {
      only = value();
    } else if (a == "--whole-process") {
      whole_process = value();
    } else {
      std::cerr << "usage: bench_composite [--threads N] [--reps N] [--quick] [--data DIR] [--out DIR] "
                   "[--max-samples N] [--budget SECONDS] [--only lowres|sparse|synthetic|sweeps|toolkit] [--no-peers] "
                   "[--whole-process FILE]\n";
      return 2;
    }
  }
  // A quick run gives each peer measurement half the time, so that it stays a few minutes.
  if (config.quick && !budget_given) config.budget_s = 2;
  if (config.data_dir.empty()) {
    const char* env = std::getenv("DEEPCUT_DATA");
    config.data_dir = env && *env ? env : "../shared/data";
  }

  // One thread count for every tool.
  OIIO::attribute("threads", int(config.threads));
  OIIO::attribute("exr_threads", int(config.threads));
  Imf::setGlobalThreadCount(int(config.threads));
  // CompositeDeepScanLine refuses scanlines above a sample count by default; the dense
  // synthetic cases exceed it.
  Imf::CompositeDeepScanLine::setMaximumSampleCount(-1);

  bench::Results res;
  res.config = config;
  res.machine = bench::machine();
  std::cerr << "memory bandwidth...\n";
  res.bandwidth = bench::stream_bandwidth(config.threads, config.quick ? (std::size_t(1) << 23) : (std::size_t(1) << 25), 5);
  res.notes = {
      "Times are medians of the repetitions after one warm-up run (reps 0: the warm-up alone took longer than "
      "the budget, " + std::to_string(int(config.budget_s)) + " s, and is the time); the warm-up run is also the memory run: the heap "
      "(glibc mallinfo2 arena bytes in use + mmapped blocks, which also sees deepcut's Rust allocations) sampled "
      "every 1 ms on a separate thread, peak minus the level before the call.",
      "Errors: max and RMS of |result − oracle| over R, G, B, A on a fixed random subset of " +
          std::to_string(config.oracle_pixels) +
          " pixels; the oracle is a long-double composite from the formulas (split at every boundary, per span "
          "Σσ, α = 1 − e^{−Σσ·w}); deep results are scored by the oracle's flatten of them.",
          "Coincident samples: the symmetric policy (deepcut's default; OpenEXR's merge formula) is compared with "
          "the symmetric oracle; OpenEXR's CompositeDeepScanLine (over in input, then stored, order) with "
          "deepcut's DEEPCUT_COINCIDENCE_ORDERED and the ordered oracle. Synthetic depths are random floats: "
          "no coincident samples there, so the policy does not matter.",
      "Samples/s counts the input samples of the timed run (both inputs for merges); in MB is those samples at "
      "4 bytes per channel, out MB the result (flat: pixels × channels × 4 bytes).",
      "Speed-up = peer time / deepcut time on the same pixels. A peer whose full case (warm-up + repetitions) "
      "would exceed " + std::to_string(int(config.budget_s)) +
          " s runs on a crop of the first pixels (whole rows, or part of the first row), sized from probe runs; "
          "deepcut is then timed on the same crop.",
      "OpenImageIO deep_merge is called with its default occlusion_cull = true."};
  try {
    if (!whole_process.empty()) bench::whole_process_rows(res, whole_process);
    if (only.empty() || only == "lowres") bench::lowres_cases(res, config);
    if (only.empty() || only == "sparse") bench::sparse_cases(res, config);
    if (only.empty() || only == "synthetic") bench::synthetic_cases(res, config);
    if (only.empty() || only == "sweeps") bench::sweep_cases(res, config);
    if (only.empty() || only == "toolkit") bench::toolkit_cases(res, config);
  } catch (const std::exception& e) {
    std::cerr << "bench_composite: " << e.what() << "\n";
    res.notes.push_back(std::string("stopped early: ") + e.what());
  }
  res.machine.load_end = bench::load_average();
  bench::check_targets(res);
  std::cout << bench::write_results(res, out);
  return 0;
}
