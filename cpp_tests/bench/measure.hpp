// How the benchmark measures: run settings, median timing with a memory-sampled warm-up run,
// streaming memory bandwidth, and the machine it ran on.
#pragma once

#include <cstdint>
#include <functional>
#include <string>
#include <vector>

namespace bench {

struct Config {
  unsigned threads = 1;
  int reps = 5;
  bool quick = false;
  /// Wall time one peer measurement (warm-up + repetitions) may take before it runs on a crop.
  double budget_s = 4;
  /// Cases with more input samples (all inputs together) are not run.
  uint64_t max_samples = 40'000'000;
  /// Pixels the oracle checks per case.
  std::size_t oracle_pixels = 4096;
  std::string data_dir;
  /// Run the peers too (off: deepcut alone, for quick looks).
  bool peers = true;
};

struct Timing {
  double median_s = 0;  // median of the repetitions (the warm-up when there are none)
  double first_s = 0;   // the warm-up run
  double cpu_s = 0;     // median process CPU time (all threads) of the repetitions: less
                        // sensitive than wall time to other processes on a shared machine
  int reps = 0;
  double peak_bytes = 0;  // heap above the level before the warm-up run, at its highest
};

/// Runs `f` once as a warm-up while sampling the heap, then `reps` more times (fewer when
/// they would not fit in `budget_s`; none when the warm-up alone exceeds it, which is then
/// the time), and takes the median.
Timing measure(const std::function<void()>& f, int reps, double budget_s);

/// measure() for several functions compared with each other: each runs once as a warm-up
/// (heap sampled, one at a time), then up to `reps` rounds run each once, the order rotated
/// every round, so that a slow spell of a shared machine falls on every function alike. The
/// rounds fit in `budget_s` per function; none when the warm-ups alone exceed it.
std::vector<Timing> measure_alternating(const std::vector<std::function<void()>>& fs, int reps, double budget_s);

/// The heap in use (glibc mallinfo2: arena bytes in use + mmapped blocks), sampled every
/// millisecond on a separate thread while running.
class PeakHeap {
 public:
  PeakHeap();
  ~PeakHeap();
  /// The highest heap seen since construction minus the heap at construction.
  double stop();

 private:
  struct State;
  State* state_;
};

struct Bandwidth {
  double copy_bytes_per_s = 0, triad_bytes_per_s = 0;
  std::size_t array_bytes = 0;
};

/// STREAM-style copy (a[i] = b[i]) and triad (a[i] = b[i] + s·c[i]) over double arrays of
/// `elements` each on `threads` threads, best of `reps`; bytes counted as read + written.
Bandwidth stream_bandwidth(unsigned threads, std::size_t elements, int reps);

struct Machine {
  std::string cpu;
  unsigned cores = 0;
  double memory_bytes = 0;
  std::string load_start, load_end;  // /proc/loadavg: other processes share the machine
};

Machine machine();
/// The first three fields of /proc/loadavg.
std::string load_average();

}  // namespace bench
