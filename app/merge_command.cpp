#include "merge_command.h"

#include "film/error_estimate.h"
#include "film/film_io.h"
#include "film/image_io.h"
#include "render_command.h"
#include "report.h"
#include "render/shard.h"

#include <nlohmann/json.hpp>

#include <algorithm>
#include <cstdio>
#include <filesystem>
#include <iostream>
#include <optional>
#include <set>

namespace pv {

namespace {
namespace fs = std::filesystem;
using nlohmann::json;

struct Part {
  std::string path;
  Film film;
  json meta;
  ShardSpec shard;
};

// A part read and its metadata checked for what the merge relies on; throws
// ImageError naming the file.
Part read_part(const std::string& path) {
  PartialFilm pf = read_partial_film(path);
  Part part{path, std::move(pf.film), {}, {}};
  try {
    part.meta = json::parse(pf.metadata);
    if (part.meta.at("format").get<std::string>() != "pathview partial film") throw std::runtime_error("format");
    part.shard.index = part.meta.at("shard").at("index").get<uint32_t>();
    part.shard.count = part.meta.at("shard").at("count").get<uint32_t>();
    const RenderSettings s = settings_from_json(part.meta.at("settings"));
    if (s.width != part.film.width() || s.height != part.film.height())
      throw ImageError(path + ": the film's size is not the size its settings name");
    part.meta.at("stats").at("passes").get<uint64_t>();
    part.meta.at("scene_hash").get<std::string>();
    part.meta.at("camera").at("eye");
  } catch (const ImageError&) {
    throw;
  } catch (const json::exception&) {
    throw ImageError(path + ": its pathview metadata is unreadable");
  } catch (const std::runtime_error&) {
    throw ImageError(path + ": its pathview metadata is not a partial film's");
  }
  if (part.shard.count < 1 || part.shard.index >= part.shard.count)
    throw ImageError(path + ": names shard " + std::to_string(part.shard.index) + " of " + std::to_string(part.shard.count));
  return part;
}

// Why `b` is not a shard of the render `a` belongs to: the first field that
// differs, or nothing. The thread count is no part of the image (the same
// seed gives the same samples on any number of threads), nor is the scene's
// path (each machine may keep it elsewhere): the scene's content hash is.
std::optional<std::string> mismatch(const Part& a, const Part& b) {
  const auto differs = [&](const std::string& field, const json& x, const json& y) -> std::optional<std::string> {
    if (x == y) return std::nullopt;
    return b.path + " does not belong with " + a.path + ": " + field + " differs (" + y.dump() + " vs " + x.dump() + ")";
  };
  if (auto d = differs("the scene (content hash of its files)", a.meta.at("scene_hash"), b.meta.at("scene_hash"))) return d;
  if (auto d = differs("the shard count M", a.meta.at("shard").at("count"), b.meta.at("shard").at("count"))) return d;
  const json& sa = a.meta.at("settings");
  const json& sb = b.meta.at("settings");
  std::set<std::string> keys;
  for (const auto& [k, v] : sa.items()) keys.insert(k);
  for (const auto& [k, v] : sb.items()) keys.insert(k);
  for (const std::string& k : keys) {
    if (k == "threads") continue;
    if (auto d = differs("setting '" + k + "'", sa.value(k, json()), sb.value(k, json()))) return d;
  }
  if (auto d = differs("the camera", a.meta.at("camera"), b.meta.at("camera"))) return d;
  return std::nullopt;
}

std::string join_indices(const std::vector<uint32_t>& v) {
  std::string out;
  for (const uint32_t i : v) out += (out.empty() ? "" : ", ") + std::to_string(i);
  return out;
}

}  // namespace

void add_merge_command(CLI::App& app, MergeCommand& cmd) {
  CLI::App* sub = app.add_subcommand(
      "merge", "Sum the partial films of one render's shards (render --shard K/M) into its image");
  sub->add_option("parts", cmd.parts, "Partial films (.exr) written by `pathview render --shard K/M`, in any order")
      ->required()
      ->type_name("PART.exr");
  sub->add_option("--out,-o", cmd.outputs,
                  "Output image; .exr and .pfm are linear HDR, .png is tonemapped sRGB. Repeat for several")
      ->required()
      ->type_name("FILE");
  sub->add_flag("--allow-missing", cmd.allow_missing,
                "Merge the shards there are when some are missing (fewer samples, with a warning)");
  sub->add_flag("--json", cmd.json, "Print the summary as one JSON object on stdout");
}

int run_merge(const MergeCommand& cmd) {
  const auto fail = [](const std::string& message) {
    std::fprintf(stderr, "pathview merge: %s\n", message.c_str());
    return 2;
  };
  // Outputs first: writable, and none of them a part.
  for (const std::string& out : cmd.outputs) {
    if (const auto problem = output_problem(out)) return fail(*problem);
    for (const std::string& in : cmd.parts) {
      std::error_code ec;
      if (fs::exists(out, ec) && fs::equivalent(out, in, ec))
        return fail("--out " + out + " is the part " + in + ": the merge never overwrites its inputs");
    }
  }

  std::vector<Part> parts;
  try {
    for (const std::string& path : cmd.parts) parts.push_back(read_part(path));
  } catch (const ImageError& e) {
    return fail(e.what());
  }
  // In shard order, so that any order of the inputs gives the same sums.
  std::stable_sort(parts.begin(), parts.end(), [](const Part& a, const Part& b) { return a.shard.index < b.shard.index; });
  for (size_t i = 1; i < parts.size(); ++i)
    if (const auto why = mismatch(parts[0], parts[i])) return fail(*why);
  for (size_t i = 1; i < parts.size(); ++i)
    if (parts[i].shard.index == parts[i - 1].shard.index)
      return fail(parts[i - 1].path + " and " + parts[i].path + " are both shard " + std::to_string(parts[i].shard.index) +
                  " of " + std::to_string(parts[i].shard.count));

  const uint32_t m = parts[0].shard.count;
  std::vector<uint32_t> merged_indices, missing;
  for (const Part& p : parts) merged_indices.push_back(p.shard.index);
  for (uint32_t k = 0, next = 0; k < m; ++k) {
    if (next < parts.size() && parts[next].shard.index == k) ++next;
    else missing.push_back(k);
  }
  std::vector<std::string> warnings;
  if (!missing.empty()) {
    const std::string which = "shard" + std::string(missing.size() > 1 ? "s " : " ") + join_indices(missing) + " of " +
                              std::to_string(m);
    if (!cmd.allow_missing) return fail("missing " + which + " (pass --allow-missing to merge the others)");
    warnings.push_back("merged without " + which + ": the image has fewer samples");
    std::fprintf(stderr, "warning: %s\n", warnings.back().c_str());
  }

  std::vector<const Film*> films;
  for (const Part& p : parts) films.push_back(&p.film);
  const Film film = merge_films(films);

  // The summary of the whole render: the shards' work added up.
  RenderReport report;
  const json& meta = parts[0].meta;
  report.scene = meta.value("scene", std::string());
  report.settings.width = film.width();
  report.settings.height = film.height();
  report.light_sampling_active =
      parse_enum<LightSampling>(meta.value("light_sampling_active", std::string("mis"))).value_or(LightSampling::mis);
  for (const Part& p : parts) {
    const json& st = p.meta.at("stats");
    RenderStats s;
    s.passes = st.value("passes", uint64_t(0));
    s.paths = st.value("paths", uint64_t(0));
    s.extension_rays = st.value("extension_rays", uint64_t(0));
    s.shadow_rays = st.value("shadow_rays", uint64_t(0));
    s.nonfinite = st.value("nonfinite", uint64_t(0));
    s.seconds = st.value("seconds", 0.0);
    report.stats += s;
    // The parts' own warnings (the scene's, mostly), once each, as render prints them.
    for (const std::string& w : p.meta.value("warnings", std::vector<std::string>()))
      if (std::find(warnings.begin(), warnings.end(), w) == warnings.end()) {
        warnings.push_back(w);
        std::fprintf(stderr, "warning: %s\n", w.c_str());
      }
  }
  report.error = estimate_error(film);
  report.outputs = cmd.outputs;
  report.warnings = warnings;

  const Image image{film.width(), film.height(), film.mean_image()};
  int status = 0;
  for (const std::string& out : cmd.outputs) {
    try {
      write_image(out, image);
    } catch (const ImageError& e) {
      std::fprintf(stderr, "pathview merge: %s\n", e.what());
      status = 1;
    }
  }

  if (cmd.json) {
    json j = to_json(report);
    j["settings"] = meta.at("settings");
    j["camera"] = meta.at("camera");
    j["shards"] = {{"count", m}, {"merged", merged_indices}, {"missing", missing}};
    std::cout << j.dump(2) << std::endl;
  } else {
    std::fprintf(stderr, "%s\n", summary_line(report).c_str());
  }
  return status;
}

}  // namespace pv
