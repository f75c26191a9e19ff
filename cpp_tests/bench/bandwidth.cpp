#include "measure.hpp"

#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <fstream>
#include <memory>
#include <sstream>
#include <thread>
#include <vector>

namespace bench {

namespace {

/// Runs body(begin, end) over [0, n) split into `threads` contiguous chunks; returns seconds.
template <class Body>
double parallel(unsigned threads, std::size_t n, Body body) {
  const auto start = std::chrono::steady_clock::now();
  std::vector<std::thread> pool;
  for (unsigned t = 0; t < threads; ++t) pool.emplace_back(body, n * t / threads, n * (t + 1) / threads);
  for (std::thread& t : pool) t.join();
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

}  // namespace

Bandwidth stream_bandwidth(unsigned threads, std::size_t n, int reps) {
  threads = std::max(1u, threads);
  // Uninitialised storage, first touched by the thread that will use each chunk.
  std::unique_ptr<double[]> a(new double[n]), b(new double[n]), c(new double[n]);
  double* pa = a.get();
  double* pb = b.get();
  double* pc = c.get();
  parallel(threads, n, [=](std::size_t i0, std::size_t i1) {
    for (std::size_t i = i0; i < i1; ++i) {
      pa[i] = 0;
      pb[i] = 1;
      pc[i] = 2;
    }
  });
  double copy = 1e30, triad = 1e30;
  for (int r = 0; r < reps; ++r) {
    copy = std::min(copy, parallel(threads, n, [=](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i) pa[i] = pb[i];
    }));
    triad = std::min(triad, parallel(threads, n, [=](std::size_t i0, std::size_t i1) {
      for (std::size_t i = i0; i < i1; ++i) pa[i] = pb[i] + 3.0 * pc[i];
    }));
  }
  // Keep the stores observable.
  volatile double sink = pa[n / 2];
  (void)sink;
  Bandwidth bw;
  bw.array_bytes = n * sizeof(double);
  bw.copy_bytes_per_s = 2.0 * double(bw.array_bytes) / copy;
  bw.triad_bytes_per_s = 3.0 * double(bw.array_bytes) / triad;
  return bw;
}

Machine machine() {
  Machine m;
  std::ifstream cpuinfo("/proc/cpuinfo");
  for (std::string line; std::getline(cpuinfo, line);) {
    if (line.rfind("model name", 0) == 0) {
      m.cpu = line.substr(line.find(':') + 2);
      break;
    }
  }
  m.cores = unsigned(std::max(1L, sysconf(_SC_NPROCESSORS_ONLN)));
  std::ifstream meminfo("/proc/meminfo");
  for (std::string line; std::getline(meminfo, line);) {
    if (line.rfind("MemTotal:", 0) == 0) {
      std::istringstream s(line.substr(9));
      double kb = 0;
      s >> kb;
      m.memory_bytes = kb * 1024;
      break;
    }
  }
  m.load_start = load_average();
  return m;
}

std::string load_average() {
  std::ifstream in("/proc/loadavg");
  std::string a, b, c;
  in >> a >> b >> c;
  return a + " " + b + " " + c;
}

}  // namespace bench
