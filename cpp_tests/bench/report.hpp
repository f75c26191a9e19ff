// One measured row per (case, operation, tool), and the results written as markdown, CSV
// and JSON.
#pragma once

#include "measure.hpp"

#include <cmath>
#include <cstdint>
#include <string>
#include <vector>

namespace bench {

struct Row {
  std::string group;  // "LowRes", "synthetic", "sweep"
  std::string scene;  // "LowRes", "overlapping volumes 512x512 n=64", ...
  std::string kind;   // synthetic kind, or the file set
  uint32_t spp = 0;   // samples per pixel per input (synthetic)
  uint32_t width = 0, height = 0;
  uint64_t pixels = 0;  // pixels timed (a crop when < width × height)
  std::string op;     // "flatten", "merge+flatten", "merge (deep)", "cutout", ...
  std::string tool;   // "deepcut", "OpenImageIO", "OpenEXR"
  std::string note;
  std::string command;  // whole-process rows: the command line
  bool run = true;
  uint64_t samples = 0;      // input samples processed by one timed run
  double time_s = NAN;       // median wall time
  double cpu_s = NAN;        // median process CPU time
  int reps = 0;
  double speedup = NAN;      // peer rows: peer time / deepcut time on the same rows
  double max_error = NAN, rms_error = NAN;
  double peak_bytes = NAN, in_bytes = NAN, out_bytes = NAN;
  double bandwidth_fraction = NAN;  // (in + out bytes)/time over the triad bandwidth
  // Sweeps: the reduction's parameter, samples kept, and its own time.
  double parameter = NAN;
  uint64_t samples_kept = 0;
  double reduce_s = NAN;
  double baseline_s = NAN;  // sweeps: deepcut's exact flatten of the unreduced input
};

struct Target {
  std::string what;
  std::string goal;
  double measured = NAN;
  bool met = false;
  std::string detail;
};

struct Results {
  Machine machine;
  Config config;
  Bandwidth bandwidth;
  std::vector<Row> rows;
  std::vector<Target> targets;
  std::vector<std::string> notes;
};

/// results.md, results.csv and results.json under `dir`; returns the markdown.
std::string write_results(const Results& results, const std::string& dir);

}  // namespace bench
