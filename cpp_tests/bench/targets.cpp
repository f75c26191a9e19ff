#include "cases.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <functional>
#include <map>

namespace bench {

namespace {

const Row* find(const Results& res, const std::string& group, const std::string& op, const std::string& tool,
                const std::string& kind = "", uint32_t spp = 0) {
  // A tool ending in a dot names a family: "oiiotool 3." matches "oiiotool 3.2.3.0".
  const auto named = [&](const std::string& t) {
    return t == tool || (!tool.empty() && tool.back() == '.' && t.rfind(tool, 0) == 0);
  };
  for (const Row& r : res.rows) {
    if (r.group == group && r.op == op && named(r.tool) && r.run && (kind.empty() || r.kind == kind) &&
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

std::string crop_of(const Row& r) {
  return r.pixels < uint64_t(r.width) * r.height ? text(" on a crop of %.0f pixels", double(r.pixels)) : "";
}

void at_least(Results& res, const std::string& what, const Row* r, double goal) {
  Target t{what, "≥ " + text("%g", goal) + "×", NAN, false, "not measured"};
  if (r && !std::isnan(r->speedup)) {
    t.measured = r->speedup;
    t.met = r->speedup >= goal;
    t.detail = text("%.1f×", r->speedup) +
               (t.met ? "" : text(" (short by %.1f×, %.0f%% of the goal)", goal / r->speedup, 100 * r->speedup / goal)) +
               crop_of(*r);
  }
  res.targets.push_back(t);
}

/// The smallest speed-up over every row `pick` accepts, and where it is.
void at_least_everywhere(Results& res, const std::string& what, const std::function<bool(const Row&)>& pick,
                         double goal) {
  Target t{what, "≥ " + text("%g", goal) + "× in every case", NAN, false, "not measured"};
  const Row* worst = nullptr;
  int cases = 0;
  for (const Row& r : res.rows) {
    if (!r.run || std::isnan(r.speedup) || !pick(r)) continue;
    ++cases;
    if (!worst || r.speedup < worst->speedup) worst = &r;
  }
  if (worst) {
    t.measured = worst->speedup;
    t.met = worst->speedup >= goal;
    t.detail = text("worst %.2f×", worst->speedup) + " (" + worst->scene + crop_of(*worst) + ") of " +
               std::to_string(cases) + " cases";
  }
  res.targets.push_back(t);
}

}  // namespace

void check_targets(Results& res) {
  at_least(res, "whole process, LowRes merge with deep and flat outputs: `deepcut merge` vs oiiotool 2.4 --deepmerge ×2, "
           "-o, --flatten, -o", find(res, "whole process", "merge, deep + flat outputs", "oiiotool 2."), 8);
  at_least(res, "whole process, LowRes Balls: `deepcut flatten` vs `oiiotool --flatten` 2.4",
           find(res, "whole process", "flatten", "oiiotool 2."), 12);
  at_least(res, "whole process, LowRes merge with deep and flat outputs: vs oiiotool 3.x",
           find(res, "whole process", "merge, deep + flat outputs", "oiiotool 3."), 10);
  at_least(res, "whole process, LowRes Balls flatten: vs oiiotool 3.x",
           find(res, "whole process", "flatten", "oiiotool 3."), 10);
  at_least(res, "whole process, flatten of a sparse 1920×1080 frame: vs oiiotool 3.x",
           find(res, "whole process", "flatten, sparse 1920x1080 frame", "oiiotool 3."), 10);
  at_least(res, "in process, LowRes merge+flatten: deepcut (symmetric) vs OpenImageIO deep_merge×2 + flatten",
           find(res, "LowRes", "merge+flatten", "OpenImageIO"), 100);
  at_least(res, "in process, LowRes merge+flatten: deepcut (ordered) vs OpenEXR CompositeDeepScanLine "
           "(uncompressed, in memory)", find(res, "LowRes", "merge+flatten", "OpenEXR"), 10);
  at_least(res, "in process, flatten of a sparse 1920×1080 image (Balls in the frame): deepcut vs OpenImageIO flatten",
           find(res, "sparse", "flatten", "OpenImageIO"), 10);

  // Flatten throughput as a fraction of the triad bandwidth, on 64 points per pixel: the
  // largest frame that ran decides, the others are shown.
  {
    Target t{"deepcut flatten throughput (input samples read + output written) vs memory bandwidth (triad), "
             "points, 64 per pixel", "≥ 25%", NAN, false, "not measured"};
    const Row* largest = nullptr;
    std::string all;
    for (const Row& r : res.rows) {
      if (r.group != "synthetic" || r.tool != "deepcut" || r.op != "flatten" || r.kind != "points" || r.spp != 64 ||
          !r.run || std::isnan(r.bandwidth_fraction)) {
        continue;
      }
      all += (all.empty() ? "" : ", ") + text("%.0f%%", 100 * r.bandwidth_fraction) +
             text(" at %.0fx%.0f", r.width, r.height);
      if (!largest || r.pixels > largest->pixels) largest = &r;
    }
    if (largest) {
      t.measured = largest->bandwidth_fraction;
      t.met = largest->bandwidth_fraction >= 0.25;
      t.detail = text("%.0f%%", 100 * largest->bandwidth_fraction) + " (" + largest->scene + "; every size: " + all +
                 ")";
      if (!t.met) t.detail += text("; short by %.1f×", 0.25 / largest->bandwidth_fraction);
    }
    res.targets.push_back(t);
  }

  // Overlapping exponential volumes: deepcut must not be slower than either peer anywhere.
  for (const char* op : {"flatten", "merge+flatten"}) {
    for (const char* peer : {"OpenImageIO", "OpenEXR"}) {
      at_least_everywhere(res, std::string("overlapping exponential volumes, ") + op + ": deepcut vs " + peer,
                          [&](const Row& r) {
                            return r.group == "synthetic" && r.kind == "overlapping volumes" && r.op == op &&
                                   r.tool == peer;
                          },
                          1);
    }
  }

  // Exact operations: every deepcut result that is not a reduction's, against the oracle, with
  // the bound of its output type. A flat f32 value is the f64 result rounded once: within half
  // an ulp of 1, 2^-25, plus the f64 summation bound (n-1)·2^-53·Σ|x| ≤ 2^-41 (n ≤ 4096, the
  // fast paths' limit; compensated beyond). A deep result stores every sample's alpha and colour
  // as f32 (relative error 2^-24 each); flattened, C = Σ c_i T_i with |∂C/∂a_j| ≤ T_j and
  // |∂C/∂c_j| = T_j for premultiplied colour, so its error is at most 2^-24 · (C + A) ≤ 2^-23,
  // plus the same 2^-41.
  for (const bool deep : {false, true}) {
    const double goal = deep ? std::ldexp(1.0, -23) + std::ldexp(1.0, -41) : std::ldexp(1.0, -25) + std::ldexp(1.0, -41);
    Target t{std::string("deepcut max error against the oracle, every ") + (deep ? "deep" : "flat") +
                 " result (exact operations; not the reductions)",
             "≤ " + text("%.3g", goal) + (deep ? " (2^-24 · (C + A))" : " (half an f32 ulp at 1)"), NAN, false,
             "not measured"};
    double worst = -1;
    std::string where;
    int cases = 0;
    for (const Row& r : res.rows) {
      // The toolkit's errors are of identities between deepcut's own results, not the oracle's.
      if (r.group == "whole process" || r.group == "toolkit" || !std::isnan(r.reduce_s) || !r.run ||
          r.tool.rfind("deepcut", 0) != 0 ||
          std::isnan(r.max_error) || (r.op == "merge (deep)") != deep) {
        continue;
      }
      ++cases;
      if (r.max_error > worst) {
        worst = r.max_error;
        where = r.scene + ", " + r.op + ", " + r.tool;
      }
    }
    if (worst >= 0) {
      t.measured = worst;
      t.met = worst <= goal;
      t.detail = text("%.3g", worst) + " (" + where + ") over " + std::to_string(cases) + " rows";
      if (!t.met) t.detail += text("; %.2f× over", worst / goal);
    }
    res.targets.push_back(t);
  }

  // Kept from earlier goals.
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
}

}  // namespace bench
