// The whole-process rows: scripts/whole_process.py's runs of the deepcut command and of
// oiiotool on the LowRes files, read from its JSON into rows of the "whole process" group.
#include "cases.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <fstream>
#include <stdexcept>

namespace bench {

namespace {

double median(std::vector<double> v) {
  if (v.empty()) return NAN;
  std::sort(v.begin(), v.end());
  return v[v.size() / 2];
}

std::string difference(const nlohmann::json& d) {
  char buf[96];
  std::snprintf(buf, sizeof buf, "max %.2g, %lld pixels over %.0e", d.at("max").get<double>(),
                d.at("pixels_over").get<long long>(), d.at("threshold").get<double>());
  return buf;
}

}  // namespace

void whole_process_rows(Results& res, const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("cannot read " + path);
  const nlohmann::json j = nlohmann::json::parse(in);
  for (const nlohmann::json& c : j.at("cases")) {
    const nlohmann::json& tools = c.at("tools");
    const std::vector<double> deepcut_wall = tools.at("deepcut").at("wall_s").get<std::vector<double>>();
    for (const auto& [tool, t] : tools.items()) {
      Row r;
      r.group = "whole process";
      r.kind = c.at("inputs").get<std::string>();
      r.scene = "LowRes (" + r.kind + ")";
      r.op = c.at("op").get<std::string>();
      r.tool = tool;
      r.command = t.at("command").get<std::string>();
      const std::vector<double> wall = t.at("wall_s").get<std::vector<double>>();
      r.time_s = median(wall);
      r.cpu_s = median(t.at("cpu_s").get<std::vector<double>>());
      r.peak_bytes = median(t.at("max_rss_bytes").get<std::vector<double>>());
      r.reps = int(wall.size());
      r.out_bytes = 0;
      for (const auto& [name, bytes] : t.at("output_bytes").items()) r.out_bytes += bytes.get<double>();
      if (tool != "deepcut") {
        r.speedup = r.time_s / median(deepcut_wall);
        // Runs alternate, so run i of each tool are neighbours in time: their ratios show the noise.
        std::vector<double> ratios;
        for (std::size_t i = 0; i < wall.size() && i < deepcut_wall.size(); ++i) ratios.push_back(wall[i] / deepcut_wall[i]);
        std::sort(ratios.begin(), ratios.end());
        r.max_error = t.at("flat_difference").at("max").get<double>();
        char note[160];
        std::snprintf(note, sizeof note, "ratio of neighbouring runs %.1f–%.1f×; ", ratios.front(), ratios.back());
        r.note = note;
        r.note += "flat outputs: " + difference(t.at("flat_difference")) +
                  "; with deepcut --coincident ordered: " + difference(t.at("flat_difference_ordered"));
        if (t.contains("deep_difference")) {
          r.note += "; deep outputs, both flattened by oiiotool: " + difference(t.at("deep_difference"));
        }
      }
      res.rows.push_back(r);
    }
  }
  std::string versions;
  for (const nlohmann::json& v : j.value("oiiotool_versions", nlohmann::json::array())) {
    versions += (versions.empty() ? "" : ", ") + v.get<std::string>();
  }
  char note[400];
  std::snprintf(note, sizeof note,
                "Whole process: %d alternating runs of each command (after one warm-up run of each), %d threads, "
                "deepcut built from %s, against %s.",
                j.at("runs").get<int>(), j.at("threads").get<int>(),
                j.value("deepcut_revision", std::string("this checkout")).c_str(), versions.c_str());
  res.notes.push_back(note);
}

}  // namespace bench
