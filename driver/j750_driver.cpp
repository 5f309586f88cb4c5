// The J750 print driver: the unscatter core behind the C table of driver_abi.h.
#include <dlfcn.h>

#include <tbb/global_control.h>
#include <algorithm>
#include <array>
#include <cstddef>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>

#include "core/color/color.h"
#include "core/common/error.h"
#include "core/common/thread_limit.h"
#include "driver/job_settings.h"
#include "driver/print_job.h"
#include "driver/process_group_ranks.h"
#include "driver/tray_job.h"
#include "formats/json_text.h"
#include "formats/output_format.h"
#include "formats/profile_json.h"
#include "unscatter/driver_abi.h"

struct unscatter_job {
  std::unique_ptr<unscatter::Diagnostics> diagnostics;
  std::unique_ptr<unscatter::PrintJob> job;
  int threads = 0;
};

struct unscatter_tray {
  std::unique_ptr<unscatter::Diagnostics> diagnostics;
  std::unique_ptr<unscatter::TrayJob> tray;
  int threads = 0;
};

namespace unscatter {
namespace {

char* copy_string(const std::string& text) {
  char* out = static_cast<char*>(std::malloc(text.size() + 1));
  if (out) std::memcpy(out, text.c_str(), text.size() + 1);
  return out;
}

void set_error(char** error, const std::string& message) {
  if (error) *error = copy_string(message);
}

// The folder this library was loaded from, so profiles are found relative to the driver
// whatever program loaded it.
std::filesystem::path library_folder() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&unscatter_driver_entry), &info) && info.dli_fname)
    return std::filesystem::absolute(info.dli_fname).parent_path();
  return {};
}

std::vector<std::filesystem::path> driver_profile_dirs() {
  const std::filesystem::path lib = library_folder();
  // <prefix>/lib/unscatter/drivers -> <prefix>/share/unscatter/profiles
  if (!lib.empty())
    return default_profile_dirs(lib.parent_path().parent_path().parent_path() / "share" /
                                "unscatter" / "profiles");
  return default_profile_dirs();
}

// Runs `body`, turning every exception into a status and a one-line message.
template <typename Body>
unscatter_status guarded(char** error, Body&& body) {
  try {
    body();
    return UNSCATTER_OK;
  } catch (const CancelledError& e) {
    set_error(error, e.what());
    return UNSCATTER_ERROR_CANCELLED;
  } catch (const InputError& e) {
    set_error(error, e.what());
    return UNSCATTER_ERROR_INPUT;
  } catch (const ProfileError& e) {
    set_error(error, e.what());
    return UNSCATTER_ERROR_PROFILE;
  } catch (const OutputError& e) {
    set_error(error, e.what());
    return UNSCATTER_ERROR_OUTPUT;
  } catch (const Error& e) {
    set_error(error, e.what());
    return UNSCATTER_ERROR_ARGUMENT;
  } catch (const std::bad_alloc&) {
    set_error(error, "out of memory");
    return UNSCATTER_ERROR_INTERNAL;
  } catch (const std::exception& e) {
    set_error(error, std::string("internal error: ") + e.what());
    return UNSCATTER_ERROR_INTERNAL;
  } catch (...) {
    set_error(error, "internal error: unknown exception");
    return UNSCATTER_ERROR_INTERNAL;
  }
}

// Forwards progress to the host's callback and reads its cancel flag; remembers the stage so
// that a cancellation can say where it happened.
class AbiInterrupter : public Interrupter {
 public:
  AbiInterrupter(unscatter_progress_fn progress, void* user, const volatile int* cancel)
      : progress_(progress), user_(user), cancel_(cancel) {}
  void start(const char* stage) override {
    std::lock_guard<std::mutex> lock(mutex_);
    stage_ = stage;
    if (progress_) progress_(user_, stage, 0);
  }
  void end() override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (progress_) progress_(user_, stage_.c_str(), 100);
  }
  bool wasInterrupted(int percent) override {
    std::lock_guard<std::mutex> lock(mutex_);
    if (progress_ && percent >= 0) progress_(user_, stage_.c_str(), percent);
    return cancel_ && *cancel_ != 0;
  }
  std::string stage() const {
    std::lock_guard<std::mutex> lock(mutex_);
    return stage_;
  }

 private:
  unscatter_progress_fn progress_;
  void* user_;
  const volatile int* cancel_;
  mutable std::mutex mutex_;
  std::string stage_ = "start";
};

void check_settings(const unscatter_job_settings* s) {
  if (!s || s->struct_size < offsetof(unscatter_job_settings, message_user) + sizeof(void*))
    throw Error("job settings missing or from an older ABI (struct_size)");
  if (!s->profile || !*s->profile) throw Error("job settings: no profile given");
}

std::unique_ptr<unscatter_job> new_job(const unscatter_job_settings& s) {
  auto job = std::make_unique<unscatter_job>();
  unscatter_message_fn on_message = s.on_message;
  void* user = s.message_user;
  job->diagnostics = std::make_unique<Diagnostics>([on_message, user](const std::string& m) {
    if (on_message) on_message(user, m.c_str());
  });
  job->threads = s.threads;
  return job;
}

PrinterProfile load_named_profile(const std::string& name) {
  const auto dirs = driver_profile_dirs();
  return load_profile(find_profile(name, dirs), dirs);
}

// Limits TBB to the job's thread count for the duration of one call.

Scene scene_from_mesh(const unscatter_mesh& mesh) {
  if (mesh.struct_size < sizeof(unscatter_mesh))
    throw Error("mesh from an older ABI (struct_size)");
  const std::string name = mesh.name && *mesh.name ? mesh.name : "mesh";
  if (!mesh.positions || !mesh.indices || mesh.vertex_count == 0 || mesh.triangle_count == 0)
    throw InputError(name + ": no triangles");
  Scene scene;
  scene.source_path = name;
  for (size_t v = 0; v < mesh.vertex_count; ++v) {
    scene.positions.emplace_back(mesh.positions[3 * v], mesh.positions[3 * v + 1],
                                 mesh.positions[3 * v + 2]);
    if (mesh.uvs) scene.uvs.emplace_back(mesh.uvs[2 * v], mesh.uvs[2 * v + 1]);
    if (mesh.colors)
      scene.colors.emplace_back(mesh.colors[3 * v], mesh.colors[3 * v + 1], mesh.colors[3 * v + 2]);
  }
  for (size_t i = 0; i < mesh.image_count; ++i) {
    const unscatter_image& image = mesh.images[i];
    if (!image.pixels || image.width <= 0 || image.height <= 0 || image.channels < 3 ||
        image.channels > 4)
      throw InputError(name + ": image " + std::to_string(i) +
                       ": needs width, height, 3 or 4 channels and pixels");
    Texture texture;
    texture.source = name + "#image " + std::to_string(i);
    texture.width = image.width;
    texture.height = image.height;
    for (size_t p = 0; p < size_t(image.width) * size_t(image.height); ++p) {
      const uint8_t* px = image.pixels + p * size_t(image.channels);
      texture.texels.emplace_back(float(srgb_to_linear(px[0] / 255.0)),
                                  float(srgb_to_linear(px[1] / 255.0)),
                                  float(srgb_to_linear(px[2] / 255.0)));
    }
    scene.textures.push_back(std::move(texture));
    SurfaceMaterial material;
    material.name = texture.source;
    material.texture = int(i);
    scene.materials.push_back(material);
  }
  scene.materials.push_back(SurfaceMaterial{"untextured", glm::vec3(1.0f), -1});
  const int untextured = int(scene.materials.size()) - 1;
  for (size_t t = 0; t < mesh.triangle_count; ++t) {
    const glm::uvec3 tri(mesh.indices[3 * t], mesh.indices[3 * t + 1], mesh.indices[3 * t + 2]);
    for (int c = 0; c < 3; ++c)
      if (tri[c] >= mesh.vertex_count)
        throw InputError(name + ": triangle " + std::to_string(t) + ": index " +
                         std::to_string(tri[c]) + " out of range (" +
                         std::to_string(mesh.vertex_count) + " vertices)");
    scene.triangles.push_back(tri);
    int image = mesh.triangle_image ? mesh.triangle_image[t] : (mesh.image_count > 0 ? 0 : -1);
    if (image >= int(mesh.image_count))
      throw InputError(name + ": triangle " + std::to_string(t) + ": no image " +
                       std::to_string(image));
    if (image >= 0 && !mesh.uvs) image = -1;
    scene.triangle_material.push_back(image >= 0 ? image : untextured);
  }
  return scene;
}

// ---- the table's functions ----

const char* driver_name() {
  return "j750";
}
const char* driver_version() {
  return UNSCATTER_VERSION;
}
const char* driver_description() {
  return "Stratasys J750/J850-class PolyJet (CMYKW + clear), Voxel Print and GCVF output";
}
uint32_t driver_capabilities() {
  return UNSCATTER_CAP_DIRECT | UNSCATTER_CAP_MESH_FILE | UNSCATTER_CAP_MESH_MEMORY |
         UNSCATTER_CAP_CANCEL;
}
size_t format_count() {
  return output_formats().size();
}
unscatter_status format_info(size_t index, const char** id, const char** extension,
                             const char** description) {
  if (index >= output_formats().size()) return UNSCATTER_ERROR_ARGUMENT;
  const OutputFormat& f = output_formats()[index];
  if (id) *id = f.id.c_str();
  if (extension) *extension = f.extension.c_str();
  if (description) *description = f.description.c_str();
  return UNSCATTER_OK;
}

unscatter_status list_profiles_json(char** json, char** error) {
  return guarded(error, [&] {
    nlohmann::json list = nlohmann::json::array();
    for (const ProfileListing& p : list_profiles(driver_profile_dirs()))
      list.push_back({{"id", p.id},
                      {"name", p.name},
                      {"path", p.path.string()},
                      {"printable", p.printable},
                      {"error", p.error}});
    if (json) *json = copy_string(json_text(list));
  });
}

nlohmann::json profile_json(const PrinterProfile& p) {
  nlohmann::json materials = nlohmann::json::array();
  for (const Material& m : p.materials)
    materials.push_back({{"name", m.name},
                         {"role", role_name(m.role)},
                         {"label", {m.label[0], m.label[1], m.label[2]}},
                         {"sigma_t_per_mm", {m.sigma_t.x, m.sigma_t.y, m.sigma_t.z}},
                         {"albedo", {m.albedo.x, m.albedo.y, m.albedo.z}},
                         {"g", {m.g.x, m.g.y, m.g.z}}});
  return {{"id", p.id},
          {"name", p.name},
          {"vendor", p.vendor},
          {"file", p.source.string()},
          {"tray_mm", p.tray_mm},
          {"dpi", {p.dpi_x, p.dpi_y}},
          {"layer_mm", p.layer_mm},
          {"clear_coat_mm", p.clear_coat_mm},
          {"max_colors_per_slice", p.max_colors_per_slice},
          {"index_of_refraction", p.index_of_refraction},
          {"materials", materials},
          {"cmykw_table_size", p.cmykw.size}};
}

unscatter_status load_profile_json(const char* name_or_path, char** json, char** error) {
  return guarded(error, [&] {
    if (!name_or_path) throw Error("load_profile: no name given");
    const PrinterProfile p = load_named_profile(name_or_path);
    if (json) *json = copy_string(json_text(profile_json(p)));
  });
}

unscatter_status validate_profile_file(const char* path, char** error) {
  return guarded(error, [&] {
    if (!path) throw Error("validate_profile: no path given");
    const ProfileCheck check = validate_profile(path, driver_profile_dirs());
    if (!check.ok) throw ProfileError(check.message);
  });
}

unscatter_status job_create_from_file(const unscatter_job_settings* s, const char* model,
                                      unscatter_job** out, char** error) {
  return guarded(error, [&] {
    if (!out) throw Error("job_create_from_file: no job pointer");
    *out = nullptr;
    check_settings(s);
    if (!model) throw Error("job_create_from_file: no model path");
    auto job = new_job(*s);
    auto limit = limit_threads(job->threads);
    job->job = std::make_unique<PrintJob>(model, load_named_profile(s->profile),
                                          job_settings_from_abi(*s), *job->diagnostics);
    if (s->command_line) job->job->set_command_line(s->command_line);
    if (s->struct_size >= offsetof(unscatter_job_settings, force) + sizeof s->force && s->out_dir)
      job->job->set_output(s->out_dir, s->force != 0, s->resume != 0);
    *out = job.release();
  });
}

unscatter_status job_create_from_mesh(const unscatter_job_settings* s, const unscatter_mesh* mesh,
                                      unscatter_job** out, char** error) {
  return guarded(error, [&] {
    if (!out) throw Error("job_create_from_mesh: no job pointer");
    *out = nullptr;
    check_settings(s);
    if (!mesh) throw Error("job_create_from_mesh: no mesh");
    auto job = new_job(*s);
    Scene scene = scene_from_mesh(*mesh);
    const std::string stem = scene.source_path;
    job->job = std::make_unique<PrintJob>(std::move(scene), stem, load_named_profile(s->profile),
                                          job_settings_from_abi(*s), *job->diagnostics);
    if (s->command_line) job->job->set_command_line(s->command_line);
    if (s->struct_size >= offsetof(unscatter_job_settings, force) + sizeof s->force && s->out_dir)
      job->job->set_output(s->out_dir, s->force != 0, s->resume != 0);
    *out = job.release();
  });
}

// Adds the stage to a cancellation's message ("cancelled during stage 'voxelize'").
template <typename Body>
unscatter_status with_stage(AbiInterrupter& interrupter, char** error, Body&& body) {
  char* message = nullptr;
  const unscatter_status status = guarded(&message, body);
  if (status != UNSCATTER_OK && error) {
    *error =
        copy_string(std::string(message ? message : "") + " (stage '" + interrupter.stage() + "')");
  }
  std::free(message);
  return status;
}

unscatter_status job_run(unscatter_job* job, unscatter_progress_fn progress, void* user,
                         const volatile int* cancel, char** error) {
  if (!job || !job->job) {
    set_error(error, "job_run: no job");
    return UNSCATTER_ERROR_ARGUMENT;
  }
  AbiInterrupter interrupter(progress, user, cancel);
  return with_stage(interrupter, error, [&] {
    auto limit = limit_threads(job->threads);
    job->job->run(interrupter);
  });
}

unscatter_status job_export(unscatter_job* job, const char* format, const char* out_dir, int force,
                            unscatter_progress_fn progress, void* user, const volatile int* cancel,
                            char** error) {
  if (!job || !job->job || !out_dir) {
    set_error(error, "job_export: no job or no output folder");
    return UNSCATTER_ERROR_ARGUMENT;
  }
  AbiInterrupter interrupter(progress, user, cancel);
  return with_stage(interrupter, error, [&] {
    auto limit = limit_threads(job->threads);
    job->job->export_to(format && *format ? format : "voxelprint", out_dir, force != 0,
                        interrupter);
  });
}

unscatter_status job_manifest(const unscatter_job* job, char** json, char** error) {
  return guarded(error, [&] {
    if (!job || !job->job) throw Error("job_manifest: no job");
    if (job->job->manifest().is_null()) throw Error("job_manifest: the job has not been exported");
    if (json) *json = copy_string(json_text(job->job->manifest(), 2));
  });
}

unscatter_status job_report(const unscatter_job* job, char** json, char** error) {
  return guarded(error, [&] {
    if (!job || !job->job) throw Error("job_report: no job");
    if (json) *json = copy_string(json_text(job->job->report(), 2));
  });
}

void job_free(unscatter_job* job) {
  delete job;
}

unscatter_status tray_create(const unscatter_tray_settings* s, unscatter_tray** out, char** error) {
  return guarded(error, [&] {
    if (!out) throw Error("tray_create: no tray pointer");
    *out = nullptr;
    if (!s || s->struct_size < sizeof(unscatter_tray_settings))
      throw Error("tray settings missing or from an older ABI (struct_size)");
    auto tray = std::make_unique<unscatter_tray>();
    unscatter_message_fn on_message = s->on_message;
    void* user = s->message_user;
    tray->diagnostics = std::make_unique<Diagnostics>([on_message, user](const std::string& m) {
      if (on_message) on_message(user, m.c_str());
    });
    tray->threads = s->threads;
    tray->tray = std::make_unique<TrayJob>(*tray->diagnostics);
    if (s->command_line) tray->tray->set_command_line(s->command_line);
    *out = tray.release();
  });
}

unscatter_status tray_add_part(unscatter_tray* tray, const unscatter_job* job,
                               const double* position_mm, char** error) {
  return guarded(error, [&] {
    if (!tray || !tray->tray || !job || !job->job) throw Error("tray_add_part: no tray or job");
    std::optional<std::array<double, 2>> at;
    if (position_mm) at = std::array<double, 2>{position_mm[0], position_mm[1]};
    tray->tray->add_part(*job->job, at);
  });
}

unscatter_status tray_arrange(unscatter_tray* tray, double gap_mm, char** error) {
  return guarded(error, [&] {
    if (!tray || !tray->tray) throw Error("tray_arrange: no tray");
    tray->tray->arrange(gap_mm);
  });
}

unscatter_status tray_export(unscatter_tray* tray, const char* format, const char* out_dir,
                             int force, unscatter_progress_fn progress, void* user,
                             const volatile int* cancel, char** error) {
  if (!tray || !tray->tray || !out_dir) {
    set_error(error, "tray_export: no tray or no output folder");
    return UNSCATTER_ERROR_ARGUMENT;
  }
  AbiInterrupter interrupter(progress, user, cancel);
  return with_stage(interrupter, error, [&] {
    auto limit = limit_threads(tray->threads);
    tray->tray->export_to(format && *format ? format : "voxelprint", out_dir, force != 0,
                          interrupter);
  });
}

unscatter_status tray_manifest(const unscatter_tray* tray, char** json, char** error) {
  return guarded(error, [&] {
    if (!tray || !tray->tray) throw Error("tray_manifest: no tray");
    if (tray->tray->manifest().is_null())
      throw Error("tray_manifest: the tray has not been exported");
    if (json) *json = copy_string(json_text(tray->tray->manifest(), 2));
  });
}

void tray_free(unscatter_tray* tray) {
  delete tray;
}

// The group lent by the host; the predictions of this library's core use it.
std::unique_ptr<ProcessGroupRanks> process_group;

unscatter_status set_process_group(const unscatter_process_group* group, char** error) {
  return guarded(error, [&] { install_process_group(group, process_group, "set_process_group"); });
}
void free_string(char* text) {
  std::free(text);
}

const unscatter_driver_v1 kTable = {
    UNSCATTER_DRIVER_ABI_VERSION,
    sizeof(unscatter_driver_v1),
    driver_name,
    driver_version,
    driver_description,
    driver_capabilities,
    format_count,
    format_info,
    list_profiles_json,
    load_profile_json,
    validate_profile_file,
    job_create_from_file,
    job_create_from_mesh,
    job_run,
    job_export,
    job_manifest,
    job_report,
    job_free,
    free_string,
    tray_create,
    tray_add_part,
    tray_arrange,
    tray_export,
    tray_manifest,
    tray_free,
    set_process_group,
};

}  // namespace
}  // namespace unscatter

// The table is returned whatever the host's version: its first field tells the host which ABI
// this driver speaks, so a mismatched host can refuse it with a message.
extern "C" UNSCATTER_DRIVER_EXPORT const unscatter_driver_v1* unscatter_driver_entry(
    uint32_t host_abi_version) {
  (void)host_abi_version;
  return &unscatter::kTable;
}
