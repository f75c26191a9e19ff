#include "measure.hpp"

#include <algorithm>
#include <chrono>
#include <ctime>
#include <vector>

namespace bench {

namespace {

double cpu_now() {
  timespec t{};
  clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return double(t.tv_sec) + 1e-9 * double(t.tv_nsec);
}

/// Wall seconds of f(); its process CPU seconds go to `cpu`.
double seconds(const std::function<void()>& f, double& cpu) {
  const double cpu0 = cpu_now();
  const auto start = std::chrono::steady_clock::now();
  f();
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  cpu = cpu_now() - cpu0;
  return wall;
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

}  // namespace

Timing measure(const std::function<void()>& f, int reps, double budget_s) {
  Timing t;
  {
    PeakHeap heap;
    double cpu = 0;
    t.first_s = seconds(f, cpu);
    t.cpu_s = cpu;
    t.peak_bytes = heap.stop();
  }
  // A run longer than the budget is timed once (the warm-up); shorter ones get as many
  // repetitions as fit, at least one.
  if (reps > 0 && t.first_s > budget_s) {
    reps = 0;
  } else if (reps > 0 && t.first_s > 0) {
    reps = std::max(1, std::min(reps, int((budget_s - t.first_s) / t.first_s)));
  }
  std::vector<double> runs, cpus;
  for (int i = 0; i < reps; ++i) {
    double cpu = 0;
    runs.push_back(seconds(f, cpu));
    cpus.push_back(cpu);
  }
  t.reps = int(runs.size());
  t.median_s = runs.empty() ? t.first_s : median(runs);
  if (!cpus.empty()) t.cpu_s = median(cpus);
  return t;
}

std::vector<Timing> measure_alternating(const std::vector<std::function<void()>>& fs, int reps, double budget_s) {
  std::vector<Timing> t(fs.size());
  double round = 0;
  for (std::size_t i = 0; i < fs.size(); ++i) {
    PeakHeap heap;
    double cpu = 0;
    t[i].first_s = seconds(fs[i], cpu);
    t[i].cpu_s = cpu;
    t[i].peak_bytes = heap.stop();
    round += t[i].first_s;
  }
  const double budget = budget_s * double(fs.size());
  if (reps > 0 && round > budget) {
    reps = 0;
  } else if (reps > 0 && round > 0) {
    reps = std::max(1, std::min(reps, int((budget - round) / round)));
  }
  std::vector<std::vector<double>> runs(fs.size()), cpus(fs.size());
  for (int r = 0; r < reps; ++r) {
    for (std::size_t k = 0; k < fs.size(); ++k) {
      const std::size_t i = (k + std::size_t(r)) % fs.size();
      double cpu = 0;
      runs[i].push_back(seconds(fs[i], cpu));
      cpus[i].push_back(cpu);
    }
  }
  for (std::size_t i = 0; i < fs.size(); ++i) {
    t[i].reps = int(runs[i].size());
    t[i].median_s = runs[i].empty() ? t[i].first_s : median(runs[i]);
    if (!cpus[i].empty()) t[i].cpu_s = median(cpus[i]);
  }
  return t;
}

}  // namespace bench
