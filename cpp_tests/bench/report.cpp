#include "report.hpp"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <sstream>

namespace bench {

namespace {

std::string fmt(const char* f, double v) {
  if (std::isnan(v)) return "–";
  char buf[64];
  std::snprintf(buf, sizeof buf, f, v);
  return buf;
}

std::string sci(double v) { return fmt("%.1e", v); }

std::string mb(double bytes) { return fmt("%.1f", bytes / 1e6); }

std::string pixels_of(const Row& r) {
  if (!r.run || r.height == 0) return "";
  const uint64_t all = uint64_t(r.width) * r.height;
  return r.pixels < all ? std::to_string(r.pixels) + " of " + std::to_string(all) : "all";
}

void table(std::ostringstream& md, const std::vector<Row>& rows, const std::string& group) {
  md << "| scene | op | tool | pixels timed | time ms | CPU ms | reps | Msamples/s | deepcut speed-up | max error | "
        "RMS error | peak heap MB | in MB | out MB | note |\n";
  md << "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const Row& r : rows) {
    if (r.group != group) continue;
    if (!r.run) {
      md << "| " << r.scene << " | " << r.op << " | " << r.tool << " | | | | | | | | | | | | " << r.note << " |\n";
      continue;
    }
    md << "| " << r.scene << " | " << r.op << " | " << r.tool << " | " << pixels_of(r) << " | "
       << fmt("%.3f", r.time_s * 1e3) << " | " << fmt("%.3f", r.cpu_s * 1e3) << " | " << r.reps << " | "
       << fmt("%.1f", double(r.samples) / r.time_s / 1e6)
       << " | " << (std::isnan(r.speedup) ? "" : fmt("%.1f×", r.speedup)) << " | " << sci(r.max_error) << " | "
       << sci(r.rms_error) << " | " << mb(r.peak_bytes) << " | " << mb(r.in_bytes) << " | " << mb(r.out_bytes)
       << " | " << r.note << " |\n";
  }
}

void whole_process_table(std::ostringstream& md, const std::vector<Row>& rows) {
  md << "| scene | op | tool | command | wall ms (median) | CPU ms (median) | runs | peak RSS MB | output MB | "
        "oiiotool / deepcut | flat outputs max \\|Δ\\| | note |\n";
  md << "|---|---|---|---|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const Row& r : rows) {
    if (r.group != "whole process") continue;
    md << "| " << r.scene << " | " << r.op << " | " << r.tool << " | `" << r.command << "` | "
       << fmt("%.1f", r.time_s * 1e3) << " | " << fmt("%.1f", r.cpu_s * 1e3) << " | " << r.reps << " | "
       << mb(r.peak_bytes) << " | " << mb(r.out_bytes) << " | " << (std::isnan(r.speedup) ? "" : fmt("%.1f×", r.speedup))
       << " | " << (std::isnan(r.max_error) ? "" : fmt("%.2g", r.max_error)) << " | " << r.note << " |\n";
  }
}

void sweep_table(std::ostringstream& md, const std::vector<Row>& rows) {
  md << "| scene | tool | operation | parameter | samples in | samples kept | reduce ms | flatten ms | "
        "exact flatten ms | cost / flatten | pays back after (flattens) | max error | RMS error | note |\n";
  md << "|---|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---|\n";
  for (const Row& r : rows) {
    if (r.group != "sweep") continue;
    if (!r.run) {
      md << "| " << r.scene << " | " << r.tool << " | " << r.op << " | | | | | | | | | | | " << r.note << " |\n";
      continue;
    }
    const bool reduction = !std::isnan(r.reduce_s);
    // A reduction pays back once the flattens it makes cheaper have saved its own time.
    std::string payback;
    if (reduction) {
      const double saved = r.baseline_s - r.time_s;
      payback = saved > 0 ? fmt("%.1f", r.reduce_s / saved) : "never";
    }
    md << "| " << r.scene << " | " << r.tool << " | " << r.op << " | " << fmt("%g", r.parameter) << " | " << r.samples
       << " | " << (reduction ? std::to_string(r.samples_kept) : "") << " | " << fmt("%.3f", r.reduce_s * 1e3)
       << " | " << fmt("%.3f", r.time_s * 1e3) << " | " << fmt("%.3f", r.baseline_s * 1e3) << " | "
       << (reduction ? fmt("%.2f", r.reduce_s / r.baseline_s) : "") << " | " << payback << " | " << sci(r.max_error)
       << " | " << sci(r.rms_error) << " | " << r.note << " |\n";
  }
}

nlohmann::json number(double v) { return std::isnan(v) ? nlohmann::json(nullptr) : nlohmann::json(v); }

}  // namespace

std::string write_results(const Results& res, const std::string& dir) {
  std::filesystem::create_directories(dir);
  std::ostringstream md;
  md << "# deepcut benchmark\n\n";
  md << "Machine: " << res.machine.cpu << ", " << res.machine.cores << " cores, "
     << fmt("%.1f", res.machine.memory_bytes / (1u << 30)) << " GiB; " << res.config.threads
     << " threads for every tool (DeepcutOptions.threads, OpenImageIO nthreads + attribute \"threads\", "
        "Imf::setGlobalThreadCount). Load average (1, 5, 15 min) at the start "
     << res.machine.load_start << ", at the end " << res.machine.load_end << ".\n";
  md << "Memory bandwidth (STREAM-like, " << mb(double(res.bandwidth.array_bytes)) << " MB arrays, best of 5): copy "
     << fmt("%.2f", res.bandwidth.copy_bytes_per_s / 1e9) << " GB/s, triad "
     << fmt("%.2f", res.bandwidth.triad_bytes_per_s / 1e9) << " GB/s.\n\n";
  for (const std::string& n : res.notes) md << "- " << n << "\n";
  md << "\n## Targets\n\n| target | goal | measured | verdict |\n|---|---|---|---|\n";
  for (const Target& t : res.targets) {
    md << "| " << t.what << " | " << t.goal << " | " << t.detail << " | " << (t.met ? "met" : "missed") << " |\n";
  }
  if (std::any_of(res.rows.begin(), res.rows.end(), [](const Row& r) { return r.group == "whole process"; })) {
    md << "\n## Whole process: the deepcut command against oiiotool\n\n"
          "Each time is a whole process, from spawn to exit: start-up, reading and decompressing the files, "
          "compositing, compressing and writing the outputs (to a temporary folder, `{out}` in the commands, so "
          "to the page cache). "
          "`deepcut merge` reads the three files, merges them (deep result, written ZIPS with half colours), "
          "composites them to flat again from the inputs (merge_flat) and writes that (ZIP, half); oiiotool "
          "reads them, deep-merges Balls with Leaves and the result with Trunks (occlusion cull on: samples "
          "behind an opaque one are dropped), writes the deep merge (ZIPS, as the inputs), flattens it and "
          "writes the flat image (ZIPS, half colours, float Z). `deepcut flatten` reads, flattens and writes "
          "(ZIP, half); `oiiotool --flatten` reads, flattens in stored order and writes (ZIPS). Peak RSS is the "
          "process's maximum resident set (getrusage). The flat outputs are compared on R, G, B, A with "
          "`oiiotool --diff`; the same comparison with deepcut's flat output made with `--coincident ordered` "
          "(run once, untimed) shows how much of the difference is the coincidence policy.\n\n";
    whole_process_table(md, res.rows);
  }
  md << "\n## LowRes set (Balls, Leaves, Trunks)\n\n";
  table(md, res.rows, "LowRes");
  md << "\n## Sparse full-resolution frame (the LowRes set in a 1920×1080 data window)\n\n";
  table(md, res.rows, "sparse");
  md << "\n## Synthetic scenes (two inputs of n samples per pixel each)\n\n";
  table(md, res.rows, "synthetic");
  md << "\n## Toolkit: slice, recolour, resize, sample counts, select (speed against the identity's error)\n\n"
        "Each error is that of the identity defining the operation (see the note of each row), over R, G, B, "
        "A of every pixel. OpenImageIO's deep resample (nearest only) would stand beside resize; its row says why it "
        "does not.\n\n";
  table(md, res.rows, "toolkit");
  md << "\n## Sweeps: reduction, then flatten (speed against error)\n\n"
        "Every row is scored against the oracle of the unreduced input. Reductions: reduce ms is the "
        "reduction's own time, flatten ms deepcut's flatten of its result, exact flatten ms deepcut's flatten of "
        "the unreduced input (the three timed in turns); cost / flatten = reduce ms / exact flatten ms; pays "
        "back after = reduce ms / (exact flatten ms "
        "− flatten ms), the number of flattens of the reduced image after which the reduction has paid for "
        "itself (never: the reduced image does not flatten faster). Rows without a reduction are the tools' "
        "own flatten (and, for the LowRes files, merge+flatten) of the unreduced input.\n\n";
  sweep_table(md, res.rows);

  std::ofstream(dir + "/results.md") << md.str();

  nlohmann::json j;
  j["machine"] = {{"cpu", res.machine.cpu},
                  {"cores", res.machine.cores},
                  {"memory_bytes", res.machine.memory_bytes},
                  {"load_start", res.machine.load_start},
                  {"load_end", res.machine.load_end}};
  j["threads"] = res.config.threads;
  j["bandwidth"] = {{"copy_bytes_per_s", res.bandwidth.copy_bytes_per_s},
                    {"triad_bytes_per_s", res.bandwidth.triad_bytes_per_s},
                    {"array_bytes", res.bandwidth.array_bytes}};
  std::ofstream csv(dir + "/results.csv");
  csv << "group,scene,kind,spp,width,height,pixels,op,tool,run,samples,time_s,cpu_s,reps,speedup,max_error,rms_error,"
         "peak_bytes,in_bytes,out_bytes,bandwidth_fraction,parameter,samples_kept,reduce_s,baseline_s,note,command\n";
  auto c = [](double v) { return std::isnan(v) ? std::string() : fmt("%.9g", v); };
  for (const Row& r : res.rows) {
    j["rows"].push_back({{"group", r.group},
                         {"scene", r.scene},
                         {"kind", r.kind},
                         {"spp", r.spp},
                         {"width", r.width},
                         {"height", r.height},
                         {"pixels", r.pixels},
                         {"op", r.op},
                         {"tool", r.tool},
                         {"run", r.run},
                         {"samples", r.samples},
                         {"time_s", number(r.time_s)},
                         {"cpu_s", number(r.cpu_s)},
                         {"reps", r.reps},
                         {"speedup", number(r.speedup)},
                         {"max_error", number(r.max_error)},
                         {"rms_error", number(r.rms_error)},
                         {"peak_bytes", number(r.peak_bytes)},
                         {"in_bytes", number(r.in_bytes)},
                         {"out_bytes", number(r.out_bytes)},
                         {"bandwidth_fraction", number(r.bandwidth_fraction)},
                         {"parameter", number(r.parameter)},
                         {"samples_kept", r.samples_kept},
                         {"reduce_s", number(r.reduce_s)},
                         {"baseline_s", number(r.baseline_s)},
                         {"note", r.note},
                         {"command", r.command}});
    std::string note = r.note;
    for (char& ch : note) {
      if (ch == '"') ch = '\'';
    }
    csv << r.group << ",\"" << r.scene << "\",\"" << r.kind << "\"," << r.spp << "," << r.width << "," << r.height
        << "," << r.pixels << ",\"" << r.op << "\"," << r.tool << "," << (r.run ? 1 : 0) << "," << r.samples << ","
        << c(r.time_s) << "," << c(r.cpu_s) << "," << r.reps << "," << c(r.speedup) << "," << c(r.max_error) << "," << c(r.rms_error)
        << "," << c(r.peak_bytes) << "," << c(r.in_bytes) << "," << c(r.out_bytes) << "," << c(r.bandwidth_fraction)
        << "," << c(r.parameter) << "," << r.samples_kept << "," << c(r.reduce_s) << "," << c(r.baseline_s) << ",\"" << note
        << "\",\"" << r.command << "\"\n";
  }
  for (const Target& t : res.targets) {
    j["targets"].push_back({{"what", t.what}, {"goal", t.goal}, {"measured", number(t.measured)}, {"met", t.met},
                            {"detail", t.detail}});
  }
  j["notes"] = res.notes;
  std::ofstream(dir + "/results.json") << j.dump(1) << "\n";
  return md.str();
}

}  // namespace bench
