// The bench's outputs: convergence.csv, convergence.png (through the plotting
// script), throughput.csv, scene_sizes.csv, baseline.csv and summary.md.
#pragma once

#include "baseline.h"
#include "convergence.h"
#include "reference.h"
#include "scene_sizes.h"
#include "throughput.h"

#include <optional>
#include <string>
#include <vector>

namespace pv::bench {

// A part that failed as it ran: its name, the one-line reason, and the
// bench's exit status for it (2: the input, a file; 1: this build).
struct PartFailure {
  std::string part;
  std::string message;
  int status = 1;
};

// Everything one bench run measured; parts that did not run are empty.
struct BenchResults {
  std::string scene_path;
  std::string label;  // the scene's name in titles and tables (--label, else the file's stem)
  bool scene_has_lights = true;  // emitters or an environment light (map, sky); false: nee and mis ran as bsdf
  std::string command_line;
  std::string machine;  // e.g. "2 hardware threads, load average 1.9 at start"
  RenderSettings base;
  CameraSpec camera;
  std::optional<Reference> reference;
  std::vector<ConvergenceRun> convergence;
  std::optional<double> target_relmse;  // --target-relmse; else the brute-force run's final relMSE
  std::optional<ThroughputResult> throughput;
  std::vector<SceneSizeRow> scene_sizes;
  std::optional<BaselineResult> baseline;
  std::string plot_note;  // how the plot went ("written", or why it was skipped)
  std::vector<PartFailure> failures;  // in the order the parts ran
};

// Each throws ImageError (write_file_atomic) with the path on failure.
void write_convergence_csv(const std::string& path, const std::vector<ConvergenceRun>& runs);
void write_throughput_csv(const std::string& path, const ThroughputResult& t);
void write_scene_sizes_csv(const std::string& path, const std::vector<SceneSizeRow>& rows);
// One row per round per build (this, baseline).
void write_baseline_csv(const std::string& path, const BaselineResult& b);
void write_summary(const std::string& path, const BenchResults& r);

// The convergence columns, in order (the smoke test checks them).
const std::vector<std::string>& convergence_columns();

// Runs the plotting script on the CSV; returns a one-line note: the PNG's path,
// or why the plot was skipped (no python3, no matplotlib, script failed).
std::string plot_convergence(const std::string& csv_path, const std::string& png_path);

// The markdown summary's per-configuration table (also printed to stdout).
std::string convergence_table(const BenchResults& r);
// The equal-time efficiency table, one row per configuration with the scene's
// label in the first column, so that the rows of runs on several scenes
// paste under one header.
std::string efficiency_table(const BenchResults& r);

// The throughput part's integrator / Embree ratios in one row, with the
// scene's label in the first column, so that the rows of runs on several
// scenes paste under one header. Empty when the part did not run.
std::string throughput_ratio_table(const BenchResults& r);

// The brute-force baseline the "vs" columns divide by: the bsdf configuration
// with the base's roulette and bounce limit (plain "bsdf"), else the first
// bsdf configuration, else the first. Null without runs.
const ConvergenceRun* baseline(const BenchResults& r);

}  // namespace pv::bench
