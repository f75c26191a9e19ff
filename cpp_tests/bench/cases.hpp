// The case groups of the benchmark; each appends its rows to the results.
#pragma once

#include "report.hpp"

#include <string>

namespace bench {

/// Balls, Leaves and Trunks of LowResLeftView: flatten of Balls, merge+flatten of the three,
/// and each one's cutout by the other two.
void lowres_cases(Results& results, const Config& config);

/// The LowRes set placed in a 1920×1080 data window, mostly empty: flatten of Balls and
/// merge+flatten of the three.
void sparse_cases(Results& results, const Config& config);

/// The synthetic scenes: samples per pixel × kind × resolution, merge / merge+flatten /
/// flatten, with slow peers run on a crop of rows.
void synthetic_cases(Results& results, const Config& config);

/// Reductions (cull, drop transparent, consolidate, compress) then flatten: samples kept,
/// time and error, on a dense synthetic crop and the LowRes set.
void sweep_cases(Results& results, const Config& config);

/// The toolkit on the real files: slice, recolour, resize (beside OpenImageIO's deep
/// resample), sample counts, select; each with the error of its defining identity.
void toolkit_cases(Results& results, const Config& config);

/// Rows of the "whole process" group from scripts/whole_process.py's JSON at `path`.
void whole_process_rows(Results& results, const std::string& path);

/// The targets, checked from the rows.
void check_targets(Results& results);

}  // namespace bench
