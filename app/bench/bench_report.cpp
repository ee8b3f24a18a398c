#include "bench_report.h"

#include "film/image_io.h"
#include "measure.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <sstream>

#include <sys/wait.h>  // WIFEXITED, WEXITSTATUS of std::system

#ifndef PATHVIEW_BENCH_DIR
#error "PATHVIEW_BENCH_DIR must name app/bench (where plot_convergence.py lives)"
#endif

namespace pv::bench {
namespace {

void write_text(const std::string& path, const std::string& text) { write_file_atomic(path, text.data(), text.size()); }

std::string fmt(const char* format, double v) {
  char buf[64];
  std::snprintf(buf, sizeof buf, format, v);
  return buf;
}
std::string sig(double v) { return fmt("%.4g", v); }
std::string mega(double v) { return fmt("%.3g", v * 1e-6); }

// The light sampling that runs: without emitters, bsdf whatever was asked.
RenderSettings effective(RenderSettings s, bool scene_has_lights) {
  if (!scene_has_lights) s.light_sampling = LightSampling::bsdf;
  return s;
}

std::string describe(const RenderSettings& s) {
  std::ostringstream o;
  o << "light sampling " << to_string(s.light_sampling) << ", RR " << s.rr_alpha;
  if (s.rr_alpha > 0.0f) o << " from bounce " << s.rr_start;
  o << ", max bounces " << (s.unlimited_bounces() ? std::string("unlimited") : std::to_string(s.max_bounces));
  if (s.sampler != RenderSettings{}.sampler) o << ", sampler " << to_string(s.sampler);
  if (s.path_loop != RenderSettings{}.path_loop) o << ", path loop " << to_string(s.path_loop);
  return o.str();
}

// a / b, or "-" when the ratio means nothing (a black reference gives relMSE 0).
std::string ratio(double a, double b) {
  const double q = a / b;
  return b > 0.0 && std::isfinite(q) ? fmt("%.3g", q) : std::string("-");
}

// How the "vs" columns name the baseline.
std::string baseline_label(const ConvergenceRun& base) {
  return base.config.settings.light_sampling == LightSampling::bsdf ? "bsdf" : base.config.name;
}

// The config's name, with its bounce limit when the name does not say it (rr-0 stops at 32).
std::string name_with_limit(const BenchConfig& c) {
  if (c.settings.unlimited_bounces() || c.name.find("bounces-") != std::string::npos) return c.name;
  return c.name + " (" + std::to_string(c.settings.max_bounces) + " bounces)";
}

double equal_time(const std::vector<ConvergenceRun>& runs) {
  double t = -1.0;
  for (const ConvergenceRun& r : runs)
    if (!r.checkpoints.empty() && (t < 0.0 || r.checkpoints.back().seconds < t)) t = r.checkpoints.back().seconds;
  return t;
}

double target_of(const BenchResults& r) {
  if (r.target_relmse) return *r.target_relmse;
  const ConvergenceRun* base = baseline(r);
  return base && !base->checkpoints.empty() ? base->checkpoints.back().errors.relmse : -1.0;
}

}  // namespace

const ConvergenceRun* baseline(const BenchResults& r) {
  // What plain "bsdf" resolves to with these base settings.
  std::string error;
  const auto plain = resolve_configs("bsdf", r.base, error);
  const ConvergenceRun* first_bsdf = nullptr;
  for (const ConvergenceRun& run : r.convergence) {
    const RenderSettings& s = run.config.settings;
    if (s.light_sampling != LightSampling::bsdf) continue;
    if (plain && s.rr_alpha == plain->front().settings.rr_alpha && s.rr_start == plain->front().settings.rr_start &&
        s.max_bounces == plain->front().settings.max_bounces)
      return &run;
    if (!first_bsdf) first_bsdf = &run;
  }
  if (first_bsdf) return first_bsdf;
  return r.convergence.empty() ? nullptr : &r.convergence.front();
}

const std::vector<std::string>& convergence_columns() {
  static const std::vector<std::string> c = {"config",  "light_sampling",   "rr_alpha", "rr_start",       "max_bounces",
                                             "spp",     "seconds", "paths",  "extension_rays", "shadow_rays",
                                             "rmse",    "relmse",  "mae"};
  return c;
}

void write_convergence_csv(const std::string& path, const std::vector<ConvergenceRun>& runs) {
  std::ostringstream o;
  o.precision(9);
  for (size_t i = 0; i < convergence_columns().size(); ++i) o << (i ? "," : "") << convergence_columns()[i];
  o << "\n";
  for (const ConvergenceRun& run : runs) {
    const RenderSettings& s = run.config.settings;
    for (const Checkpoint& c : run.checkpoints) {
      o << '"' << run.config.name << '"' << "," << to_string(s.light_sampling) << "," << s.rr_alpha << "," << s.rr_start
        << "," << s.max_bounces << "," << c.spp << "," << c.seconds << "," << c.paths << "," << c.extension_rays
        << "," << c.shadow_rays << "," << c.errors.rmse << "," << c.errors.relmse << "," << c.errors.mae << "\n";
    }
  }
  write_text(path, o.str());
}

void write_throughput_csv(const std::string& path, const ThroughputResult& t) {
  std::ostringstream o;
  o.precision(9);
  o << "width,height,threads,rounds,paths_per_second,extension_rays_per_second,shadow_rays_per_second,"
       "rays_per_second,embree_rays_per_second,ratio_to_embree,one_thread_paths_per_second,thread_scaling,"
       "rays_per_path,embree_batched_rays_per_second,ratio_to_embree_batched\n"
    << t.width << "," << t.height << "," << t.threads << "," << t.rounds << "," << t.paths_per_second << ","
    << t.extension_rays_per_second << "," << t.shadow_rays_per_second << "," << t.rays_per_second << ","
    << t.embree_rays_per_second << "," << t.ratio_to_embree << "," << t.one_thread_paths_per_second << ","
    << t.thread_scaling << "," << t.rays_per_path << "," << t.embree_batched_rays_per_second << ","
    << t.ratio_to_embree_batched << "\n";
  write_text(path, o.str());
}

void write_scene_sizes_csv(const std::string& path, const std::vector<SceneSizeRow>& rows) {
  // Each OBJ file's columns, under its prefix: obj_ (v and f lines; its first
  // ten columns come where they always did) and usemtl_obj_ (with materials).
  const char* obj_columns[] = {"bytes", "chunks", "read_seconds", "parse_seconds", "materials_seconds",
                               "make_scene_seconds", "build_seconds", "load_peak_bytes", "peak_bytes",
                               "resident_bytes", "triangles", "materials", "material_changes"};
  std::ostringstream o;
  o.precision(9);
  o << "triangles,generate_seconds,build_seconds,memory_bytes,paths_per_second,rays_per_second,ns_per_ray_thread";
  for (const char* prefix : {"obj_", "usemtl_obj_"})
    for (const char* column : obj_columns) o << "," << prefix << column;
  o << ",embree_rays_per_second,ratio_to_embree\n";  // (added last: the columns before keep their places)
  for (const SceneSizeRow& r : rows) {
    o << r.triangles << "," << r.generate_seconds << "," << r.build_seconds << "," << r.memory_bytes << ","
      << r.paths_per_second << "," << r.rays_per_second << "," << r.ns_per_ray_thread;
    for (const ObjLoadRow* f : {&r.obj, &r.obj_usemtl})
      o << "," << f->bytes << "," << f->load.chunks << "," << f->load.read << "," << f->load.parse << ","
        << f->load.materials << "," << f->load.make_scene << "," << f->build_seconds << "," << f->load_peak_bytes
        << "," << f->peak_bytes << "," << f->resident_bytes << "," << f->triangles << "," << f->materials << ","
        << f->material_changes;
    o << "," << r.embree_rays_per_second << "," << r.ratio_to_embree << "\n";
  }
  write_text(path, o.str());
}

void write_baseline_csv(const std::string& path, const BaselineResult& b) {
  std::ostringstream o;
  o.precision(9);
  o << "build,round,paths_per_second,rays_per_second,ratio_to_embree,one_thread_paths_per_second,spp,seconds,relmse,"
       "efficiency\n";
  for (size_t i = 0; i < b.rounds.size(); ++i) {
    const BaselineRound& r = b.rounds[i];
    for (const auto& [build, m] : {std::pair{"this", &r.self}, std::pair{"baseline", &r.baseline}})
      o << build << "," << i << "," << m->paths_per_second << "," << m->rays_per_second << "," << m->ratio_to_embree
        << "," << m->one_thread_paths_per_second << "," << b.spp << "," << m->seconds << "," << m->relmse << ","
        << m->efficiency << "\n";
  }
  write_text(path, o.str());
}

std::string convergence_table(const BenchResults& r) {
  const ConvergenceRun* base = baseline(r);
  const double t_eq = equal_time(r.convergence);
  const double target = target_of(r);
  if (!base || t_eq <= 0.0) return "";
  const double base_rel = relmse_at(*base, t_eq);
  const double base_eff = efficiency(base_rel, t_eq);
  const double base_ttt = time_to_relmse(*base, target);
  const std::string vs = " | vs " + baseline_label(*base);

  std::ostringstream o;
  o << "| config | settings | spp at " << fmt("%.3g", t_eq) << " s | relMSE at " << fmt("%.3g", t_eq) << " s" << vs
    << " | time to relMSE " << sig(target) << vs << " | efficiency 1/(relMSE x s)" << vs
    << " | final RMSE | final MAE |\n"
    << "|---|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
  for (const ConvergenceRun& run : r.convergence) {
    if (run.checkpoints.empty()) continue;
    const double rel = relmse_at(run, t_eq);
    const double eff = efficiency(rel, t_eq);
    const double ttt = time_to_relmse(run, target);
    // spp reached at the equal time: from the run's own rate.
    const Checkpoint& last = run.checkpoints.back();
    const double spp = double(last.spp) * t_eq / last.seconds;
    o << "| " << run.config.name << " | " << describe(run.config.settings) << " | " << fmt("%.0f", spp) << " | "
      << sig(rel) << " | " << ratio(rel, base_rel) << " | "
      << (ttt >= 0.0 ? fmt("%.3g s", ttt) : std::string("not reached")) << " | "
      << (ttt >= 0.0 ? ratio(ttt, base_ttt) : std::string("-")) << " | " << (eff > 0.0 ? sig(eff) : "-") << " | "
      << ratio(eff, base_eff) << " | " << sig(last.errors.rmse) << " | " << sig(last.errors.mae) << " |\n";
  }
  return o.str();
}

std::string efficiency_table(const BenchResults& r) {
  const ConvergenceRun* base = baseline(r);
  const double t_eq = equal_time(r.convergence);
  if (!base || t_eq <= 0.0) return "";
  const double base_eff = efficiency(relmse_at(*base, t_eq), t_eq);
  const std::string t = fmt("%.2g", t_eq);

  std::ostringstream o;
  o << "| scene | config | spp in " << t << " s | relMSE at " << t << " s | efficiency vs " << baseline_label(*base)
    << " |\n|---|---|---:|---:|---:|\n";
  for (const ConvergenceRun& run : r.convergence) {
    if (run.checkpoints.empty()) continue;
    const double rel = relmse_at(run, t_eq);
    const Checkpoint& last = run.checkpoints.back();
    o << "| " << r.label << " | " << name_with_limit(run.config) << " | "
      << fmt("%.0f", double(last.spp) * t_eq / last.seconds) << " | " << sig(rel) << " | "
      << ratio(efficiency(rel, t_eq), base_eff) << " |\n";
  }
  return o.str();
}

std::string throughput_ratio_table(const BenchResults& r) {
  if (!r.throughput) return "";
  const ThroughputResult& t = *r.throughput;
  return "| scene | size | rays/s | Embree alone rays/s | integrator / Embree | integrator / Embree in the batch "
         "loop's calls |\n|---|---|---:|---:|---:|---:|\n| " +
         r.label + " | " + std::to_string(t.width) + "x" + std::to_string(t.height) + " | " +
         mega(t.rays_per_second) + " M | " + mega(t.embree_rays_per_second) + " M | " +
         fmt("%.3f", t.ratio_to_embree) + " | " + fmt("%.3f", t.ratio_to_embree_batched) + " |\n";
}

void write_summary(const std::string& path, const BenchResults& r) {
  const RenderSettings& b = r.base;
  std::ostringstream o;
  o << "# pathview bench: " << r.scene_path << "\n\n"
    << "Command: `" << r.command_line << "`\n\n"
    << "Machine: " << r.machine
    << ". Times are wall-clock; ratios compare runs interleaved side by side in this one bench run: in this "
       "process, except the baseline part's (both builds as child processes, alternating which goes first).\n\n";

  if (!r.failures.empty()) {
    o << "## Parts that failed\n\nThe sections below are the parts that ran; these did not finish:\n\n"
      << "| part | reason |\n|---|---|\n";
    for (const PartFailure& f : r.failures) {
      std::string cell;  // one table cell: no line breaks, no bare column bars
      for (char c : f.message) cell += c == '|' ? std::string("\\|") : std::string(1, c == '\n' ? ' ' : c);
      o << "| " << f.part << " | " << cell << " |\n";
    }
    o << "\n";
  }

  if (!r.convergence.empty()) {
    const ConvergenceRun* base = baseline(r);
    const std::string base_text =
        base->config.settings.light_sampling == LightSampling::bsdf
            ? "bsdf (brute force: light found only by BSDF-sampled rays; the run `" + base->config.name + "`)"
            : "the first configuration `" + base->config.name + "` (no bsdf configuration ran)";
    o << "## Run time against error: " << r.label << " (" << b.width << "x" << b.height << ", seed " << b.seed
      << ")\n\n";
    if (!r.scene_has_lights)
      o << "The scene has no emitters and no environment light: nee and mis have nothing to sample and run as bsdf "
           "(merged with it).\n\n";
    if (r.reference) {
      o << "Reference: `" << r.reference->source << "`";
      if (r.reference->spp > 0)
        o << ", " << r.reference->spp << " spp, " << describe(effective(r.reference->settings, r.scene_has_lights))
          << ", seed " << r.reference->settings.seed << (r.reference->cached ? " (cached from an earlier run)" : "");
      o << ".\n\n";
    }
    o << "relMSE = mean over pixels of (x - ref)^2 / (ref^2 + " << kRelMseEpsilon
      << ") on luminance (what `render` and the viewer estimate without a reference). Equal time = the shortest configuration's total render time; relMSE there is interpolated log-log "
         "between checkpoints. Time to target: first time relMSE falls to the target (the brute-force run's final "
         "relMSE unless --target-relmse is given). Efficiency = 1 / (relMSE x time) at equal time; \"vs\" columns "
         "divide by "
      << base_text
      << ". Configurations with a bounce limit are biased: their error levels off at the missing energy.\n\n"
      << convergence_table(r) << "\n"
      << "Equal-time efficiency, one row per configuration (rows of runs on other scenes paste under the same "
         "header):\n\n"
      << efficiency_table(r) << "\n"
      << "Data: `convergence.csv`. Plot: " << r.plot_note << "\n\n";
  }

  if (r.throughput) {
    const ThroughputResult& t = *r.throughput;
    o << "## Throughput against its limit: " << r.label << " (" << t.width << "x" << t.height << ", "
      << describe(effective(b, r.scene_has_lights)) << ")\n\n"
      << "Medians of " << t.rounds << " interleaved rounds; each round renders one pass with all " << t.threads
      << " threads, records one pass's rays and casts exactly those again through Embree alone "
         "(rtcIntersect1 / rtcOccluded1, same threads, same tiles), and renders one pass on one thread.\n\n"
      << "| measure | value |\n|---|---:|\n"
      << "| paths/s (" << t.threads << " threads) | " << mega(t.paths_per_second) << " M |\n"
      << "| rays/s, extension + shadow | " << mega(t.rays_per_second) << " M |\n"
      << "| extension rays/s | " << mega(t.extension_rays_per_second) << " M |\n"
      << "| shadow rays/s | " << mega(t.shadow_rays_per_second) << " M |\n"
      << "| rays per path | " << fmt("%.3g", t.rays_per_path) << " |\n"
      << "| Embree alone, same rays: rays/s | " << mega(t.embree_rays_per_second) << " M |\n"
      << "| integrator / Embree rays/s (goal >= 0.9) | " << fmt("%.3f", t.ratio_to_embree) << " |\n"
      << "| Embree alone, same rays in the batch loop's calls (packets of a step's rays of one kind): rays/s | "
      << mega(t.embree_batched_rays_per_second) << " M |\n"
      << "| integrator / Embree in those calls | " << fmt("%.3f", t.ratio_to_embree_batched) << " |\n"
      << "| paths/s, 1 thread | " << mega(t.one_thread_paths_per_second) << " M |\n"
      << "| thread scaling, " << t.threads << " threads / 1 thread | " << fmt("%.2f", t.thread_scaling) << " |\n\n"
      << "The integrator against Embree alone in one row (rows of runs on other scenes paste under the same "
         "header):\n\n"
      << throughput_ratio_table(r) << "\n"
      << "Data: `throughput.csv`.\n\n";
  }

  if (r.baseline) {
    const BaselineResult& bl = *r.baseline;
    o << "## Against the baseline build\n\n"
      << "This build (`" << bl.this_exe << "`) against the baseline `" << bl.baseline_exe << "`, in " << bl.rounds.size()
      << (bl.rounds.size() == 1 ? " round" : " interleaved rounds") << ". Each round runs both as child processes with the same options, alternating which "
         "goes first: `bench --parts throughput --rounds 1` at "
      << bl.throughput_width << "x" << bl.throughput_height << ", then `render` of the same image (" << bl.width << "x"
      << bl.height << ", " << bl.spp << " spp, the round's seed) against the reference"
      << (r.reference ? " `" + r.reference->source + "`" : std::string()) << "; efficiency = 1 / (relMSE x render "
      << "seconds). Both builds' medians; the last column is the median over rounds of this build / the baseline "
         "in the same round.\n\n"
      << "| measure | this build | baseline | this / baseline |\n|---|---:|---:|---:|\n";
    struct Row {
      std::string name;
      double BuildMeasures::*value;
      std::string (*format)(double);
    };
    const Row rows[] = {{"paths/s", &BuildMeasures::paths_per_second, [](double v) { return mega(v) + " M"; }},
                        {"rays/s", &BuildMeasures::rays_per_second, [](double v) { return mega(v) + " M"; }},
                        {"integrator / Embree rays/s", &BuildMeasures::ratio_to_embree, [](double v) { return fmt("%.3f", v); }},
                        {"paths/s, 1 thread", &BuildMeasures::one_thread_paths_per_second, [](double v) { return mega(v) + " M"; }},
                        {"render seconds", &BuildMeasures::seconds, [](double v) { return fmt("%.3g", v); }},
                        {"relMSE", &BuildMeasures::relmse, sig},
                        {"efficiency 1/(relMSE x s)", &BuildMeasures::efficiency, sig}};
    for (const Row& row : rows) {
      std::vector<double> self, base, ratios;
      for (const BaselineRound& round : bl.rounds) {
        self.push_back(round.self.*row.value);
        base.push_back(round.baseline.*row.value);
        ratios.push_back(round.self.*row.value / round.baseline.*row.value);
      }
      const bool all_finite = std::all_of(ratios.begin(), ratios.end(), [](double q) { return std::isfinite(q); });
      o << "| " << row.name << " | " << row.format(median(self)) << " | " << row.format(median(base)) << " | "
        << (all_finite && !ratios.empty() ? fmt("%.3f", median(ratios)) : std::string("-")) << " |\n";
    }
    o << "\nData: `baseline.csv`.\n\n";
  }

  if (!r.scene_sizes.empty()) {
    o << "## Cost against scene size\n\n"
      << "The scene plus a UV sphere of about N triangles in the middle (generated in memory; \"generate\" is making "
         "and validating the mesh, \"build\" is Embree's BVH and the light set). Memory: resident memory the scene "
         "added. ns/ray = threads / (rays/s): one ray's cost on one thread; it should grow about like log(N). "
         "Embree alone: the same rays cast again one at a time (as in the throughput part), and the integrator's "
         "rays/s against it. Medians of interleaved rounds.\n\n"
      << "| triangles | generate s | build s | memory MiB | paths/s | rays/s | ns/ray/thread | Embree alone rays/s | "
         "integrator / Embree |\n"
      << "|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
    for (const SceneSizeRow& s : r.scene_sizes)
      o << "| " << s.triangles << " | " << fmt("%.3g", s.generate_seconds) << " | " << fmt("%.3g", s.build_seconds)
        << " | " << fmt("%.1f", s.memory_bytes / (1024.0 * 1024.0)) << " | " << mega(s.paths_per_second) << " M | "
        << mega(s.rays_per_second) << " M | " << fmt("%.0f", s.ns_per_ray_thread) << " | "
        << mega(s.embree_rays_per_second) << " M | " << fmt("%.3f", s.ratio_to_embree) << " |\n";
    o << "\n";
    if (r.scene_sizes.front().obj.bytes > 0.0) {
      o << "The same triangles written as OBJ files and opened with load_obj + prepare_scene, as `render` opens a "
           "scene: `v, f` holds v and f lines only; `usemtl` adds an mtllib line and a usemtl line before every "
        << kUsemtlEvery << " triangles, cycling over " << kUsemtlMaterials
        << " Lambert materials (materials = what the loaded scene holds), opened right after `v, f`. Seconds per "
           "phase, MB/s of OBJ text up to the loaded scene (load) and up to the built BVH, peak resident memory "
           "added by load_obj alone and up to the built BVH, and the final resident memory added, per triangle "
           "(the file opened second of a pair reuses some of what the first left cached: its memory columns can "
           "differ by 10-20 bytes a triangle whichever file it is).\n\n"
        << "| triangles | file | materials | OBJ MB | chunks | read s | parse s | materials s | make_scene s | "
           "build s | total s | load MB/s | MB/s | load peak B/tri | peak B/tri | resident B/tri |\n"
        << "|---:|---|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|---:|\n";
      for (const SceneSizeRow& s : r.scene_sizes) {
        for (const auto& [file, f] : {std::pair{"v, f", &s.obj}, std::pair{"usemtl", &s.obj_usemtl}}) {
          const LoadTimes& t = f->load;
          const double load = t.read + t.parse + t.materials + t.make_scene, total = load + f->build_seconds;
          const double tris = double(std::max<uint64_t>(s.triangles, 1));
          o << "| " << s.triangles << " | " << file << " | " << f->materials << " | " << fmt("%.1f", f->bytes / 1e6)
            << " | " << t.chunks << " | " << fmt("%.3g", t.read) << " | " << fmt("%.3g", t.parse) << " | "
            << fmt("%.3g", t.materials) << " | " << fmt("%.3g", t.make_scene) << " | "
            << fmt("%.3g", f->build_seconds) << " | " << fmt("%.3g", total) << " | "
            << fmt("%.1f", f->bytes / 1e6 / std::max(load, 1e-9)) << " | "
            << fmt("%.1f", f->bytes / 1e6 / std::max(total, 1e-9)) << " | "
            << fmt("%.0f", f->load_peak_bytes / tris) << " | " << fmt("%.0f", f->peak_bytes / tris) << " | "
            << fmt("%.0f", f->resident_bytes / tris) << " |\n";
        }
      }
      o << "\n";
    }
  }
  write_text(path, o.str());
}

std::string plot_convergence(const std::string& csv_path, const std::string& png_path) {
  const std::string script = std::string(PATHVIEW_BENCH_DIR) + "/plot_convergence.py";
  // The first interpreter with matplotlib wins (a virtualenv's python3 may lack it).
  for (const char* python : {"python3", "/usr/bin/python3"}) {
    const std::string cmd = std::string(python) + " '" + script + "' '" + csv_path + "' '" + png_path + "' 2>/dev/null";
    const int status = std::system(cmd.c_str());
    if (status == 0) return "`" + png_path + "`";
    if (WIFEXITED(status) && WEXITSTATUS(status) == 4)
      return "skipped (every error is 0, e.g. a black scene: nothing to draw on log axes)";
  }
  return "skipped (needs python3 with matplotlib: apt-get install python3-matplotlib; script " + script + ")";
}

}  // namespace pv::bench
