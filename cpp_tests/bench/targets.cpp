#include "cases.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <map>

namespace bench {

namespace {

const Row* find(const Results& res, const std::string& group, const std::string& op, const std::string& tool,
                const std::string& kind = "", uint32_t spp = 0) {
  for (const Row& r : res.rows) {
    if (r.group == group && r.op == op && r.tool == tool && r.run && (kind.empty() || r.kind == kind) &&
        (spp == 0 || r.spp == spp)) {
      return &r;
    }
  }
  return nullptr;
}

std::string text(const char* f, double a, double b = 0, double c = 0) {
  char buf[256];
  std::snprintf(buf, sizeof buf, f, a, b, c);
  return buf;
}

void at_least(Results& res, const std::string& what, const Row* r, double goal) {
  Target t{what, "≥ " + text("%g", goal) + "×", NAN, false, "not measured"};
  if (r && !std::isnan(r->speedup)) {
    t.measured = r->speedup;
    t.met = r->speedup >= goal;
    t.detail = text("%.1f×", r->speedup) +
               (t.met ? "" : text(" (short by %.1f×, %.0f%% of the goal)", goal / r->speedup, 100 * r->speedup / goal));
    if (r->pixels < uint64_t(r->width) * r->height) t.detail += text(" on a crop of %.0f pixels", double(r->pixels));
  }
  res.targets.push_back(t);
}

}  // namespace

void check_targets(Results& res) {
  at_least(res, "LowRes merge+flatten: deepcut (symmetric) vs OpenImageIO deep_merge×2 + flatten",
           find(res, "LowRes", "merge+flatten", "OpenImageIO"), 10);
  at_least(res, "LowRes merge+flatten: deepcut (ordered) vs OpenEXR CompositeDeepScanLine (uncompressed, in memory)",
           find(res, "LowRes", "merge+flatten", "OpenEXR"), 3);
  at_least(res, "deep merge at 64 overlapping volume samples per input: deepcut_merge vs OpenImageIO deep_merge",
           find(res, "synthetic", "merge (deep)", "OpenImageIO", "overlapping volumes", 64), 1000);

  // Growth of deepcut's time per pixel with n, at the first resolution: the log-log slope
  // between consecutive n against n·log2(2n)'s slope over the same interval.
  {
    Target t{"deepcut time per pixel grows no faster than n log n", "every slope ≤ n log n's + 0.1 (timing noise)",
             NAN, true, ""};
    double worst = -1e9;
    std::string where;
    std::map<std::string, std::vector<const Row*>> series;
    uint32_t first_width = 0;
    for (const Row& r : res.rows) {
      if (r.group == "synthetic" && r.tool == "deepcut" && r.run) {
        if (!first_width) first_width = r.width;
        if (r.width == first_width) series[r.kind + ", " + r.op].push_back(&r);
      }
    }
    for (auto& [name, rows] : series) {
      std::sort(rows.begin(), rows.end(), [](const Row* a, const Row* b) { return a->spp < b->spp; });
      for (std::size_t i = 1; i < rows.size(); ++i) {
        const double n0 = rows[i - 1]->spp, n1 = rows[i]->spp;
        const double slope = std::log(rows[i]->time_s / rows[i - 1]->time_s) / std::log(n1 / n0);
        const double nlogn = std::log(n1 * std::log2(2 * n1) / (n0 * std::log2(2 * n0))) / std::log(n1 / n0);
        if (slope - nlogn > worst) {
          worst = slope - nlogn;
          where = name + text(", n %.0f→%.0f: slope %.2f", n0, n1, slope) + text(" vs n log n %.2f", nlogn);
        }
      }
    }
    t.measured = worst;
    t.met = worst <= 0.1;
    t.detail = series.empty() ? "not measured" : "worst excess over n log n " + text("%+.2f", worst) + " (" + where + ")";
    res.targets.push_back(t);
  }

  // Flatten throughput as a fraction of the triad bandwidth.
  {
    Target t{"deepcut flatten throughput (input samples read + output written) vs memory bandwidth (triad)", "≥ 25%",
             NAN, false, "not measured"};
    const Row* best = nullptr;
    const Row* largest = nullptr;
    for (const Row& r : res.rows) {
      if (r.tool != "deepcut" || r.op != "flatten" || !r.run || std::isnan(r.bandwidth_fraction)) continue;
      if (!best || r.bandwidth_fraction > best->bandwidth_fraction) best = &r;
      if (!largest || r.samples > largest->samples) largest = &r;
    }
    if (best) {
      t.measured = best->bandwidth_fraction;
      t.met = best->bandwidth_fraction >= 0.25;
      t.detail = text("best %.0f%%", 100 * best->bandwidth_fraction) + " (" + best->scene + ")" +
                 text("; largest case %.0f%%", 100 * largest->bandwidth_fraction) + " (" + largest->scene + ")";
      if (!t.met) t.detail += text("; short by %.1f×", 0.25 / best->bandwidth_fraction);
    }
    res.targets.push_back(t);
  }

  // Exact mode: deepcut's own operations (no reductions) against the oracle.
  {
    Target t{"deepcut max error against the oracle, exact operations", "≤ 1e-6", NAN, false, "not measured"};
    double worst = -1;
    std::string where;
    for (const Row& r : res.rows) {
      if (r.group == "sweep" || !r.run || r.tool.rfind("deepcut", 0) != 0 || std::isnan(r.max_error)) continue;
      if (r.max_error > worst) {
        worst = r.max_error;
        where = r.scene + ", " + r.op + ", " + r.tool;
      }
    }
    if (worst >= 0) {
      t.measured = worst;
      t.met = worst <= 1e-6;
      t.detail = text("%.1e", worst) + " (" + where + ")";
      if (!t.met) t.detail += text("; %.1f× over", worst / 1e-6);
    }
    res.targets.push_back(t);
  }
}

}  // namespace bench
