#include "driver/print_job.h"

#include <chrono>
#include <cstdio>
#include <fstream>
#include <sstream>

#include "core/common/error.h"
#include "core/predict/sample_ranks.h"
#include "driver/chart_measure.h"
#include "driver/checkpoint.h"
#include "driver/job_report.h"
#include "formats/atomic_output.h"
#include "formats/json_text.h"
#include "formats/mesh_io.h"
#include "formats/output_format.h"
#include "formats/png_image.h"

namespace unscatter {
namespace {

namespace fs = std::filesystem;

nlohmann::json vec_json(const glm::dvec3& v) {
  return nlohmann::json::array({v.x, v.y, v.z});
}

double seconds_since(std::chrono::steady_clock::time_point start) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
}

// One row per surface sample: where it is, what it should look like and what each solution is
// predicted to look like (linear RGB), for error maps and for looking into one sample.
void write_samples_tsv(const fs::path& path, const JobState& job, const SolutionEvaluation& final,
                       const SolutionEvaluation& direct) {
  std::ofstream out(path, std::ios::binary);
  out << "# unscatter report: surface samples, printer frame [mm], linear RGB\n"
         "sample\tx\ty\tz\tnx\tny\tnz\ttarget_r\ttarget_g\ttarget_b\tmapped_r\tmapped_g\t"
         "mapped_b\tpredicted_r\tpredicted_g\tpredicted_b\tdirect_r\tdirect_g\tdirect_b\t"
         "de2000\tdirect_de2000\n";
  char row[640];
  for (size_t s = 0; s < job.grid.samples.size(); ++s) {
    const SurfaceSample& q = job.grid.samples[s];
    const glm::vec3& m = job.mapped_targets[s];
    const glm::dvec3 &p = final.predicted[s], &d = direct.predicted[s];
    std::snprintf(row, sizeof row,
                  "%zu\t%.4f\t%.4f\t%.4f\t%.3f\t%.3f\t%.3f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t"
                  "%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.5f\t%.3f\t%.3f\n",
                  s, q.position.x, q.position.y, q.position.z, q.normal.x, q.normal.y, q.normal.z,
                  q.target.x, q.target.y, q.target.z, m.x, m.y, m.z, p.x, p.y, p.z, d.x, d.y, d.z,
                  final.delta_e[s], direct.delta_e[s]);
    out << row;
  }
  out.flush();
  if (!out) throw OutputError(path.string() + ": cannot write");
}

}  // namespace

PrintJob::PrintJob(const fs::path& model, PrinterProfile profile, JobSettings settings,
                   Diagnostics& diagnostics)
    : model_(model),
      stem_(model.stem().string()),
      profile_(std::move(profile)),
      settings_(settings),
      diagnostics_(diagnostics),
      scene_(std::make_unique<Scene>(load_mesh(model, diagnostics, settings.model_limits))) {
  // A test chart's description beside the model (FILE.chart.json for FILE.glb) goes with the
  // job and lets the report measure its features.
  fs::path chart = model;
  chart.replace_extension(".chart.json");
  std::error_code ec;
  if (fs::is_regular_file(chart, ec)) {
    chart_ = read_chart_description(chart);
    chart_path_ = chart;
  }
}

PrintJob::PrintJob(Scene scene, std::string stem, PrinterProfile profile, JobSettings settings,
                   Diagnostics& diagnostics)
    : model_(scene.source_path),
      stem_(std::move(stem)),
      profile_(std::move(profile)),
      settings_(settings),
      diagnostics_(diagnostics),
      scene_(std::make_unique<Scene>(std::move(scene))) {}

void PrintJob::set_output(const fs::path& out, bool force, bool resume) {
  out_ = out.lexically_normal();
  force_ = force;
  resume_ = resume;
}

JobFingerprint PrintJob::fingerprint() const {
  JobFingerprint f;
  std::string model_bytes;
  {
    std::ifstream in(model_, std::ios::binary);
    std::ostringstream all;
    all << in.rdbuf();
    model_bytes = all.str();
  }
  f.model = fnv1a_hex(model_.filename().string() + "\n" + model_bytes);
  std::string profile_bytes = profile_.id + "\n";
  auto add = [&](const void* data, size_t size) {
    profile_bytes.append(static_cast<const char*>(data), size);
  };
  for (const Material& m : profile_.materials) {
    add(&m.sigma_t, sizeof m.sigma_t);
    add(&m.albedo, sizeof m.albedo);
    add(&m.g, sizeof m.g);
  }
  if (!profile_.cmykw.nodes.empty())
    add(profile_.cmykw.nodes.data(), profile_.cmykw.nodes.size() * sizeof(Cmykw));
  for (const auto& [a, r] : profile_.reflectance_curve) {
    add(&a, sizeof a);
    add(&r, sizeof r);
  }
  add(&profile_.clear_coat_mm, sizeof profile_.clear_coat_mm);
  add(&profile_.layer_mm, sizeof profile_.layer_mm);
  f.profile = fnv1a_hex(profile_bytes);
  f.settings = json_text(settings_json(settings_));
  return f;
}

void PrintJob::run(Interrupter& interrupter) {
  if (!scene_) throw Error(model_.string() + ": the job has already run");
  const auto started = std::chrono::steady_clock::now();
  // Checkpoints live in the job folder's partial sibling: only a compensate job with a folder.
  checkpointing_ = settings_.mode != PrintMode::Direct && !out_.empty();
  const fs::path partial = checkpointing_ ? partial_path(out_) : fs::path();
  // With scale-out every process runs this job; only rank 0 touches the folder (the others
  // read a checkpoint to resume from, and keep step through the predictions).
  const bool writes = checkpointing_ && is_output_rank();
  std::optional<RefineLoopState> resumed;
  JobFingerprint fingerprint;
  if (checkpointing_) fingerprint = this->fingerprint();
  if (resume_) {
    if (!checkpointing_)
      throw InputError("--resume: only compensate jobs with an output folder resume");
    std::error_code ec;
    if (!fs::is_directory(partial, ec))
      throw InputError(partial.string() + ": no unfinished job to resume (run without --resume)");
    // Checked before anything is touched: a foreign folder stays as it is.
    resumed = read_checkpoint(checkpoint_file(partial), fingerprint, kHeaderOnly);
  } else if (writes) {
    std::error_code ec;
    if (fs::exists(out_, ec) && !force_)
      throw OutputError(out_.string() + ": already exists (use --force to replace it)");
    if (fs::exists(partial, ec)) {
      diagnostics_.warn("removing the unfinished job folder " + partial.string() +
                        " (use --resume to continue it)");
      fs::remove_all(partial, ec);
    }
  }
  prepared_ = std::make_unique<JobState>(
      prepare_job(std::move(*scene_), profile_, settings_, interrupter, diagnostics_));
  scene_.reset();
  if (resumed)
    prepared_->refine =
        read_checkpoint(checkpoint_file(partial), fingerprint, prepared_->solution.size());

  // A cancelled or failed job leaves nothing; only a killed one leaves its checkpoint.
  PartialFolderGuard guard(writes ? partial : fs::path());
  if (!writes) guard.commit();
  const auto refine_started = std::chrono::steady_clock::now();
  refine_job(
      *prepared_, profile_, settings_,
      [&](const RefineLoopState& state) {
        if (writes) write_checkpoint(checkpoint_file(partial), fingerprint, state);
      },
      interrupter);
  refine_seconds_ = seconds_since(refine_started);
  if (settings_.mode != PrintMode::Direct || settings_.report) evaluate(interrupter);
  run_seconds_ = seconds_since(started);
  finished_ = true;
  guard.commit();
}

void PrintJob::evaluate(Interrupter& interrupter) {
  JobState& job = *prepared_;
  // A seed apart from the loop's: the report must not grade the loop on the noise it fitted.
  const std::uint64_t seed = settings_.seed ^ 0x7265706f72740000ull;
  evaluation_ = evaluate_solution(job, profile_, job.solution, job.halftone, settings_.report_spp,
                                  seed, interrupter);
  if (settings_.mode != PrintMode::Direct) {
    HalftoneOptions direct;
    direct.colored_shell_mm = settings_.direct_shell_mm;
    direct_evaluation_ =
        evaluate_solution(job, profile_, direct_solution(job, settings_.direct_shell_mm), direct,
                          settings_.report_spp, seed, interrupter);
  }
}

nlohmann::json PrintJob::quality_json() const {
  const SolutionEvaluation& final = *evaluation_;
  const SolutionEvaluation& direct = direct_evaluation_ ? *direct_evaluation_ : final;
  nlohmann::json q;
  q["format"] = "unscatter-report/1";
  q["model"] = model_.generic_string();
  q["profile"] = profile_.id;
  q["mode"] = mode_name(settings_.mode);
  q["surface_samples"] = prepared_->grid.samples.size();
  q["mean_de2000"] = final.mean_delta_e;
  q["p95_de2000"] = final.p95_delta_e;
  q["direct_mean_de2000"] = direct.mean_delta_e;
  q["direct_p95_de2000"] = direct.p95_delta_e;
  q["report_spp"] = settings_.report_spp;
  q["spp"] = settings_.mode != PrintMode::Direct ? nlohmann::json(settings_.refine.spp)
                                                 : nlohmann::json(nullptr);
  const RefineLoopState& loop = prepared_->refine;
  q["iterations"] = loop.history.empty() ? 0 : loop.history.back().iteration;
  nlohmann::json per_iteration = nlohmann::json::array();
  for (const IterationRecord& r : loop.history) per_iteration.push_back(r.mean_delta_e);
  q["iteration_mean_de2000"] = per_iteration;
  q["seconds"] = run_seconds_;
  q["seconds_breakdown"] = {
      {"refine", refine_seconds_},
      {"report_prediction", final.seconds + (direct_evaluation_ ? direct.seconds : 0.0)}};
  if (chart_) {
    const UpAxis up = settings_.placement.up;
    const auto c =
        chart_line_pair_contrast(*chart_, "line_pairs_0p5mm", *prepared_, up, final.predicted);
    const auto d =
        chart_line_pair_contrast(*chart_, "line_pairs_0p5mm", *prepared_, up, direct.predicted);
    q["contrast_0p5mm"] = c ? nlohmann::json(*c) : nlohmann::json(nullptr);
    q["direct_contrast_0p5mm"] = d ? nlohmann::json(*d) : nlohmann::json(nullptr);
  }
  // Thin parts: the other side's imprint on each face and each face against its original
  // (unmapped) target (paper Fig. 12); null without thin faces looking up or down.
  const JobState& job = *prepared_;
  q["thin_samples"] = job.thin.thin_count();
  q["multi_connected_voxels"] = job.multi_connected_voxels;
  q["content_aware_moved"] = job.content_aware.moved_count;
  for (const auto& [side, name] : {std::pair{1, "front"}, std::pair{-1, "back"}}) {
    const FaceCrossTalk f = face_cross_talk(job, final.predicted, side);
    const FaceCrossTalk d = face_cross_talk(job, direct.predicted, side);
    const bool any = f.samples > 0;
    q[std::string("imprint_") + name] = any ? nlohmann::json(f.imprint) : nlohmann::json(nullptr);
    q[std::string("mean_de2000_") + name + "_original"] =
        any ? nlohmann::json(f.mean_de2000_original) : nlohmann::json(nullptr);
    q[std::string("direct_imprint_") + name] =
        any ? nlohmann::json(d.imprint) : nlohmann::json(nullptr);
    q[std::string("direct_mean_de2000_") + name + "_original"] =
        any ? nlohmann::json(d.mean_de2000_original) : nlohmann::json(nullptr);
  }
  q["absorbing_share_0p5mm"] = absorber_share_near_surface(*prepared_, profile_, final.medium, 0.5);
  q["direct_absorbing_share_0p5mm"] =
      absorber_share_near_surface(*prepared_, profile_, direct.medium, 0.5);
  q["settings"] = settings_json(settings_);
  return q;
}

nlohmann::json settings_json(const JobSettings& s) {
  nlohmann::json placement = {{"scale", vec_json(s.placement.scale)},
                              {"up", s.placement.up == UpAxis::X   ? "x"
                                     : s.placement.up == UpAxis::Z ? "z"
                                                                   : "y"}};
  placement["unit_mm"] = s.placement.unit_mm ? nlohmann::json(*s.placement.unit_mm) : nullptr;
  placement["size_mm"] = s.placement.size_mm ? nlohmann::json(*s.placement.size_mm) : nullptr;
  placement["rotation_deg"] = s.placement.rotation_deg;
  return {{"mode", mode_name(s.mode)},
          {"placement", placement},
          {"allow_open", s.allow_open},
          {"sheet_mm", s.sheet_mm},
          {"model_limits",
           {{"max_triangles", s.model_limits.max_triangles},
            {"max_texture_pixels", s.model_limits.max_texture_pixels},
            {"allow_missing_textures", s.model_limits.allow_missing_textures}}},
          {"seed", s.seed},
          {"direct_shell_mm", s.direct_shell_mm},
          {"reference_export", s.reference_export},
          {"compensation_depth_mm", s.compensation_depth_mm},
          {"multi_connections", s.multi_connections},
          {"content_aware", s.content_aware},
          {"content_aware_sigma_mm", s.content_aware_options.smoothing_mm},
          {"thin_mm", s.thin_mm},
          {"refine",
           {{"iterations", s.refine.iterations},
            {"spp", s.refine.spp},
            {"start_spp", s.refine.start_spp},
            {"converged_delta_e", s.refine.converged_delta_e},
            {"residual_sigma_voxels", s.refine.residual_sigma_voxels},
            {"noise_threshold", s.refine.noise_threshold},
            {"c_a", s.refine.parameters.c_a},
            {"c_p", s.refine.parameters.c_p},
            {"compression_stop_mm", s.refine.parameters.compression_stop_mm},
            {"negotiation_length_mm", s.refine.parameters.negotiation_length_mm}}}};
}

nlohmann::json PrintJob::refine_json() const {
  nlohmann::json iterations = nlohmann::json::array();
  for (const IterationRecord& r : prepared_->refine.history)
    iterations.push_back({{"iteration", r.iteration},
                          {"spp", r.spp},
                          {"mean_de2000", r.mean_delta_e},
                          {"p95_de2000", r.p95_delta_e},
                          {"halftone_seconds", r.halftone_seconds},
                          {"predict_seconds", r.predict_seconds},
                          {"refine_seconds", r.refine_seconds}});
  return {{"iterations", iterations},
          {"best_iteration", prepared_->refine.best_iteration},
          {"best_mean_de2000", prepared_->refine.best_mean_delta_e}};
}

nlohmann::json PrintJob::report() const {
  nlohmann::json report = {{"mode", mode_name(settings_.mode)}, {"run_seconds", run_seconds_}};
  if (prepared_) {
    report["surface_samples"] = prepared_->grid.samples.size();
    report["solution_voxel_mm"] = prepared_->grid.voxel_mm;
    report["object_mm"] = vec_json(prepared_->object_size_mm);
    if (prepared_->has(kStepRefined)) report["refine"] = refine_json();
  }
  report["warnings"] = diagnostics_.warnings();
  return report;
}

nlohmann::json profile_manifest_json(const PrinterProfile& profile) {
  return {{"id", profile.id}, {"name", profile.name}, {"file", profile.source.string()}};
}

nlohmann::json materials_manifest_json(const PrinterProfile& profile,
                                       const std::vector<uint64_t>& voxels) {
  nlohmann::json materials = nlohmann::json::array();
  for (size_t m = 0; m < profile.materials.size(); ++m) {
    const Material& mat = profile.materials[m];
    materials.push_back({{"name", mat.name},
                         {"role", role_name(mat.role)},
                         {"label_rgb", {mat.label[0], mat.label[1], mat.label[2]}},
                         {"voxels", m < voxels.size() ? voxels[m] : 0}});
  }
  return materials;
}

void set_printer_grid_json(nlohmann::json& manifest, const PrinterGrid& printer) {
  manifest["voxels"] = {printer.nx, printer.ny, printer.nz};
  manifest["voxel_size_mm"] = {printer.pitch_x_mm, printer.pitch_y_mm, printer.layer_mm};
  manifest["slice_count"] = printer.nz;
  manifest["object_slices"] = printer.object_slices;
}

void write_manifest_file(const fs::path& folder, const nlohmann::json& manifest) {
  std::ofstream file(folder / "job.json");
  file << json_text(manifest, 2) << "\n";
  if (!file) throw OutputError((folder / "job.json").string() + ": cannot write");
}

nlohmann::json PrintJob::part_json() const {
  if (!prepared_) throw Error(model_.string() + ": run the job first");
  const JobState& job = *prepared_;
  nlohmann::json part;
  part["model"] = model_.string();
  part["mode"] = mode_name(settings_.mode);
  part["seed"] = settings_.seed;
  part["settings"] = settings_json(settings_);
  if (job.has(kStepRefined)) part["refine"] = refine_json();
  if (job.repair.needed) {
    const MeshRepair& r = job.repair;
    part["repair"] = {{"summary", r.summary()},
                      {"open_edges", job.welded.open_edges},
                      {"pieces", r.pieces},
                      {"holes_closed", r.hole_loops},
                      {"widest_hole_mm", 2.0 * r.widest_hole_mm},
                      {"internal_triangles", r.internal_triangles},
                      {"sheet_triangles", r.sheet_triangles},
                      {"sheet_mm", r.sheet_mm}};
  }
  const glm::dvec3 with_coat = job.object_size_mm + glm::dvec3(2.0 * profile_.clear_coat_mm);
  part["dimensions_mm"] = {{"object", vec_json(job.object_size_mm)},
                           {"with_clear_coat", vec_json(with_coat)}};
  part["surface_samples"] = job.grid.samples.size();
  part["solution_voxel_mm"] = job.grid.voxel_mm;
  return part;
}

void PrintJob::write_reports(const fs::path& folder, Interrupter& interrupter) const {
  if (evaluation_) {
    const nlohmann::json quality = quality_json();
    std::ofstream file(folder / "report.json");
    file << json_text(quality, 2) << "\n";
    if (!file) throw OutputError((folder / "report.json").string() + ": cannot write");
    write_samples_tsv(folder / "report_samples.tsv", *prepared_, *evaluation_,
                      direct_evaluation_ ? *direct_evaluation_ : *evaluation_);
    interrupter.start("report");
    write_job_report_page(folder, *prepared_, profile_, *evaluation_,
                          direct_evaluation_ ? &*direct_evaluation_ : nullptr, quality,
                          ReportPictureOptions{}, interrupter);
    interrupter.end();
  }
  if (!chart_path_.empty()) {
    std::error_code ec;
    fs::copy_file(chart_path_, folder / chart_path_.filename(), ec);
    if (ec) throw OutputError((folder / chart_path_.filename()).string() + ": cannot copy");
  }
}

PrintJobResult PrintJob::export_to(const std::string& format_id, const fs::path& requested_out,
                                   bool force, Interrupter& interrupter) {
  if (!finished_) throw Error(model_.string() + ": run the job to its end before exporting it");
  const OutputFormat& format = find_output_format(format_id);
  const auto started = std::chrono::steady_clock::now();
  const fs::path out = requested_out.lexically_normal();
  const bool ours = checkpointing_ && partial_path(out) == partial_path(out_);
  const fs::path partial = start_partial_folder(out, force, ours, [&](const fs::path& p) {
    diagnostics_.warn("removing the unfinished job folder " + p.string());
  });
  PartialFolderGuard guard(partial);

  const JobState& job = *prepared_;
  OutputTarget target{
      partial, stem_, &profile_, job.printer,
      settings_.reference_export ? PngCompression::Reference : PngCompression::Runs};
  std::unique_ptr<SliceWriter> writer = format.create(target);
  SliceMaterialCounts counts(job.printer.nz, profile_.materials.size());
  halftone_job(
      job, profile_,
      [&](const MaterialSlice& slice) {
        counts.add(slice);
        writer->write(slice);
      },
      interrupter);

  PrintJobResult result;
  result.out = out;
  result.slices = job.printer.nz;
  result.object_slices = job.printer.object_slices;
  result.voxels = {job.printer.nx, job.printer.ny, job.printer.nz};
  result.material_voxels = counts.totals();
  result.surface_samples = job.grid.samples.size();

  interrupter.start("write output");
  writer->finish(result.material_voxels);
  if (interrupter.wasInterrupted(50)) throw CancelledError("cancelled while writing the output");

  nlohmann::json manifest = part_json();
  manifest["format"] = "unscatter-job/1";
  manifest["profile"] = profile_manifest_json(profile_);
  set_printer_grid_json(manifest, job.printer);
  manifest["output"] = writer->describe();
  manifest["materials"] = materials_manifest_json(profile_, result.material_voxels);
  manifest["command"] = command_line_;
  manifest["warnings"] = diagnostics_.warnings();
  result.seconds = run_seconds_ + seconds_since(started);
  manifest["seconds"] = {{"run", run_seconds_}, {"export", seconds_since(started)}};
  write_reports(partial, interrupter);
  write_manifest_file(partial, manifest);
  interrupter.end();

  std::error_code ec;
  fs::remove_all(partial / "checkpoint", ec);
  commit_partial_folder(partial, out);
  guard.commit();
  manifest_ = std::move(manifest);
  return result;
}

}  // namespace unscatter
