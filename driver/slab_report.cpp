#include "driver/slab_report.h"

#include <cstdio>
#include <nlohmann/json.hpp>
#include <ostream>
#include <sstream>

#include "core/common/error.h"
#include "core/predict/slab_layer_text.h"
#include "formats/json_text.h"

namespace unscatter {
namespace {

std::string format_values(const std::vector<double>& values, int digits) {
  std::string text;
  for (size_t i = 0; i < values.size(); ++i) {
    char buffer[32];
    std::snprintf(buffer, sizeof buffer, "%s%.*f", i ? ", " : "", digits, values[i]);
    text += buffer;
  }
  return text;
}

}  // namespace

SlabLight parse_slab_light(const std::string& text) {
  if (text == "all") return SlabLight::All;
  if (text == "top") return SlabLight::Top;
  throw Error("--light '" + text + "': expected all or top");
}

SlabSpec slab_spec_from_args(const SlabCommandArgs& args) {
  const bool homogeneous =
      !args.albedo.empty() || !args.sigma_t.empty() || args.thickness_mm.has_value();
  if (homogeneous && !args.layers.empty())
    throw Error("give either --albedo, --sigma-t and --thickness-mm, or --layer, not both");
  if (!homogeneous && args.layers.empty())
    throw Error("give --albedo, --sigma-t and --thickness-mm, or at least one --layer");
  const std::vector<double> g = parse_channel_values(args.g, "--g");
  SlabSpec spec;
  if (homogeneous) {
    if (args.albedo.empty() || args.sigma_t.empty() || !args.thickness_mm)
      throw Error("a homogeneous slab needs all of --albedo, --sigma-t and --thickness-mm");
    spec.layers.push_back({parse_channel_values(args.albedo, "--albedo"),
                           parse_channel_values(args.sigma_t, "--sigma-t"), g, *args.thickness_mm});
  } else {
    for (const std::string& text : args.layers) spec.layers.push_back(parse_slab_layer(text, g));
  }
  spec.index_of_refraction = args.ior;
  spec.coat_top_mm = spec.coat_bottom_mm = args.coat_mm;
  spec.light = parse_slab_light(args.light);
  spec.channels();  // validates
  return spec;
}

SlabOptions slab_options_from_args(const SlabCommandArgs& args) {
  SlabOptions options;
  options.spp = args.spp;
  options.seed = args.seed;
  options.threads = args.threads;
  options.shell_tracing = args.shell_tracing;
  return options;
}

nlohmann::json slab_result_json(const SlabResult& result, const SlabSpec& spec) {
  nlohmann::json j;
  j["reflectance"] = result.reflectance;
  j["reflectance_stderr"] = result.reflectance_stderr;
  j["transmittance"] = result.transmittance;
  j["transmittance_stderr"] = result.transmittance_stderr;
  j["spp"] = result.spp;
  j["seconds"] = result.seconds;
  j["light"] = spec.light == SlabLight::All ? "all" : "top";
  j["real_collisions"] = result.counters.real_collisions;
  j["null_collisions"] = result.counters.null_collisions;
  j["shell_steps"] = result.counters.shell_steps;
  return j;
}

std::string slab_result_text(const SlabResult& result, const SlabSpec& spec) {
  std::ostringstream text;
  const double mcoll = double(result.counters.collisions()) * 1e-6;
  text << "slab: " << spec.layers.size() << " layer(s), " << spec.thickness_mm() << " mm, n "
       << spec.index_of_refraction << ", light " << (spec.light == SlabLight::All ? "all" : "top")
       << ", " << result.spp << " paths per channel\n"
       << "reflectance         " << format_values(result.reflectance, 5) << "\n"
       << "  standard error    " << format_values(result.reflectance_stderr, 5) << "\n"
       << "transmittance       " << format_values(result.transmittance, 5) << "\n"
       << "  standard error    " << format_values(result.transmittance_stderr, 5) << "\n"
       << "time " << result.seconds << " s, " << mcoll << " M collisions ("
       << double(result.counters.null_collisions) * 1e-6 << " M null), "
       << (result.seconds > 0.0 ? mcoll / result.seconds : 0.0) << " M collisions/s, "
       << double(result.counters.shell_steps) * 1e-6 << " M big steps\n";
  if (result.counters.truncated > 0)
    text << "warning: " << result.counters.truncated
         << " paths stopped at the collision cap (biased low)\n";
  return text.str();
}

int run_slab_command(const SlabCommandArgs& args, std::ostream& out, Interrupter& interrupter) {
  const SlabSpec spec = slab_spec_from_args(args);
  const SlabResult result = predict_slab(spec, slab_options_from_args(args), interrupter);
  if (args.json)
    out << json_text(slab_result_json(result, spec)) << "\n";
  else
    out << slab_result_text(result, spec);
  return 0;
}

}  // namespace unscatter
