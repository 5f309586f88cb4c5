/* A minimal print host in C99: loads a driver with dlopen through the public header only,
 * lists its formats and profiles, exports a job in both formats, cancels a second job
 * midway, and prints a tray (revision 2) of two copies of a file job and an in-memory job. Exit
 * status 0 when every step behaved; prints what failed otherwise.
 *
 * usage: c_host DRIVER.so PROFILE MODEL.obj OUT_FOLDER
 */
#define _POSIX_C_SOURCE 200809L
#include <dlfcn.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>
#include <sys/stat.h>

#include <unscatter/driver_abi.h>

static int failures = 0;

#define CHECK(cond, what)                            \
  do {                                               \
    if (!(cond)) {                                   \
      fprintf(stderr, "c_host: FAILED: %s\n", what); \
      ++failures;                                    \
    }                                                \
  } while (0)

static int exists(const char* path) {
  struct stat st;
  return stat(path, &st) == 0;
}

/* Raises the cancel flag once the halftone stage is a fifth done. */
struct cancel_state {
  volatile int flag;
  int saw_halftone;
};

static void cancel_midway(void* user, const char* stage, int percent) {
  struct cancel_state* state = (struct cancel_state*)user;
  if (strncmp(stage, "halftone", 8) == 0) { /* a job's "halftone", a tray's "halftone tray" */
    state->saw_halftone = 1;
    if (percent >= 20) state->flag = 1;
  }
}

static void print_message(void* user, const char* message) {
  (void)user;
  fprintf(stderr, "c_host: driver says: %s\n", message);
}

static unscatter_job* make_job(const unscatter_driver_v1* d, const char* profile,
                               const char* model) {
  unscatter_job_settings settings;
  unscatter_job* job = NULL;
  char* error = NULL;
  memset(&settings, 0, sizeof settings);
  settings.struct_size = sizeof settings;
  settings.profile = profile;
  settings.mode = "direct";
  settings.up = UNSCATTER_UP_Z;
  settings.size_mm = 8.0;
  settings.on_message = print_message;
  if (d->job_create_from_file(&settings, model, &job, &error) != UNSCATTER_OK) {
    fprintf(stderr, "c_host: job_create_from_file: %s\n", error ? error : "?");
    d->free_string(error);
    return NULL;
  }
  if (d->job_run(job, NULL, NULL, NULL, &error) != UNSCATTER_OK) {
    fprintf(stderr, "c_host: job_run: %s\n", error ? error : "?");
    d->free_string(error);
    d->job_free(job);
    return NULL;
  }
  return job;
}

int main(int argc, char** argv) {
  void* library;
  unscatter_driver_entry_fn entry;
  const unscatter_driver_v1* d;
  unscatter_job* job;
  char* text = NULL;
  char* error = NULL;
  char path[4096];
  size_t i;
  int found_gcvf = 0;
  struct cancel_state cancel;
  unscatter_status status;

  if (argc != 5) {
    fprintf(stderr, "usage: c_host DRIVER.so PROFILE MODEL OUT_FOLDER\n");
    return 2;
  }
  library = dlopen(argv[1], RTLD_NOW | RTLD_LOCAL);
  if (!library) {
    fprintf(stderr, "c_host: dlopen: %s\n", dlerror());
    return 1;
  }
  *(void**)(&entry) = dlsym(library, UNSCATTER_DRIVER_ENTRY_SYMBOL);
  if (!entry) {
    fprintf(stderr, "c_host: no entry point\n");
    return 1;
  }
  d = entry(UNSCATTER_DRIVER_ABI_VERSION);
  if (!d || d->abi_version != UNSCATTER_DRIVER_ABI_VERSION) {
    fprintf(stderr, "c_host: driver ABI mismatch\n");
    return 1;
  }
  printf("driver %s %s: %s\n", d->name(), d->version(), d->description());
  CHECK(d->capabilities() & UNSCATTER_CAP_DIRECT, "capability: direct");

  for (i = 0; i < d->format_count(); ++i) {
    const char *id, *extension, *description;
    CHECK(d->format_info(i, &id, &extension, &description) == UNSCATTER_OK, "format_info");
    printf("format %s (.%s): %s\n", id, extension, description);
    if (strcmp(id, "gcvf") == 0) found_gcvf = 1;
  }
  CHECK(found_gcvf, "gcvf among the formats");
  CHECK(d->format_info(99, NULL, NULL, NULL) == UNSCATTER_ERROR_ARGUMENT,
        "format_info out of range");

  CHECK(d->list_profiles(&text, &error) == UNSCATTER_OK, "list_profiles");
  if (text) printf("profiles %s\n", text);
  CHECK(text && strstr(text, "\"j750\""), "j750 among the profiles");
  d->free_string(text);
  text = NULL;
  CHECK(d->validate_profile("/nonexistent/profile.json", &error) == UNSCATTER_ERROR_PROFILE,
        "validate_profile of a missing file fails");
  d->free_string(error);
  error = NULL;

  /* Job 1: both formats. */
  job = make_job(d, argv[2], argv[3]);
  CHECK(job != NULL, "job 1 created and run");
  if (job) {
    snprintf(path, sizeof path, "%s/voxelprint", argv[4]);
    status = d->job_export(job, "voxelprint", path, 0, NULL, NULL, NULL, &error);
    CHECK(status == UNSCATTER_OK, "export voxelprint");
    if (error) fprintf(stderr, "c_host: %s\n", error);
    d->free_string(error);
    error = NULL;
    CHECK(d->job_manifest(job, &text, NULL) == UNSCATTER_OK && text && strstr(text, "slice_count"),
          "manifest after export");
    d->free_string(text);
    text = NULL;
    snprintf(path, sizeof path, "%s/gcvf", argv[4]);
    status = d->job_export(job, "gcvf", path, 0, NULL, NULL, NULL, &error);
    CHECK(status == UNSCATTER_OK, "export gcvf");
    if (error) fprintf(stderr, "c_host: %s\n", error);
    d->free_string(error);
    error = NULL;
    CHECK(d->job_export(job, "nonsense", path, 1, NULL, NULL, NULL, &error) ==
              UNSCATTER_ERROR_ARGUMENT,
          "unknown format refused");
    d->free_string(error);
    error = NULL;
    d->job_free(job);
  }

  /* Job 2: cancelled midway through the halftone; nothing may remain on disk. */
  job = make_job(d, argv[2], argv[3]);
  CHECK(job != NULL, "job 2 created and run");
  if (job) {
    cancel.flag = 0;
    cancel.saw_halftone = 0;
    snprintf(path, sizeof path, "%s/cancelled", argv[4]);
    status =
        d->job_export(job, "voxelprint", path, 0, cancel_midway, &cancel, &cancel.flag, &error);
    CHECK(cancel.saw_halftone, "progress reached the halftone stage");
    CHECK(status == UNSCATTER_ERROR_CANCELLED, "export cancelled");
    CHECK(error && strstr(error, "halftone"), "the cancellation names its stage");
    if (error) printf("cancel message: %s\n", error);
    d->free_string(error);
    error = NULL;
    CHECK(!exists(path), "no output folder after cancel");
    snprintf(path, sizeof path, "%s/cancelled.partial", argv[4]);
    CHECK(!exists(path), "no partial folder after cancel");
    d->job_free(job);
  }
  /* Job 3: in-memory triangles, UVs and a texture image (a 10 mm cube, red and blue halves). */
  {
    static const float corner[8][3] = {{0, 0, 0},  {10, 0, 0},  {10, 10, 0},  {0, 10, 0},
                                       {0, 0, 10}, {10, 0, 10}, {10, 10, 10}, {0, 10, 10}};
    static const uint32_t faces[12][3] = {{0, 2, 1}, {0, 3, 2}, {4, 5, 6}, {4, 6, 7},
                                          {0, 1, 5}, {0, 5, 4}, {1, 2, 6}, {1, 6, 5},
                                          {2, 3, 7}, {2, 7, 6}, {3, 0, 4}, {3, 4, 7}};
    static const uint8_t texels[2 * 1 * 3] = {220, 20, 20, 20, 40, 220};
    float positions[8 * 3], uvs[8 * 2];
    unscatter_image image;
    unscatter_mesh mesh;
    unscatter_job_settings settings;
    int v;
    for (v = 0; v < 8; ++v) {
      positions[3 * v] = corner[v][0];
      positions[3 * v + 1] = corner[v][1];
      positions[3 * v + 2] = corner[v][2];
      uvs[2 * v] = corner[v][0] > 5 ? 0.75f : 0.25f; /* x < 5: red texel, else blue */
      uvs[2 * v + 1] = 0.5f;
    }
    image.width = 2;
    image.height = 1;
    image.channels = 3;
    image.pixels = texels;
    memset(&mesh, 0, sizeof mesh);
    mesh.struct_size = sizeof mesh;
    mesh.name = "memory_cube";
    mesh.vertex_count = 8;
    mesh.positions = positions;
    mesh.uvs = uvs;
    mesh.triangle_count = 12;
    mesh.indices = &faces[0][0];
    mesh.image_count = 1;
    mesh.images = &image;
    memset(&settings, 0, sizeof settings);
    settings.struct_size = sizeof settings;
    settings.profile = argv[2];
    settings.mode = "direct"; /* NULL would be the default, compensate: minutes, not seconds */
    settings.up = UNSCATTER_UP_Z;
    job = NULL;
    status = d->job_create_from_mesh(&settings, &mesh, &job, &error);
    CHECK(status == UNSCATTER_OK, "job from an in-memory mesh");
    if (error) fprintf(stderr, "c_host: %s\n", error);
    d->free_string(error);
    error = NULL;
    if (job) {
      CHECK(d->job_run(job, NULL, NULL, NULL, &error) == UNSCATTER_OK, "run the in-memory job");
      snprintf(path, sizeof path, "%s/memory", argv[4]);
      CHECK(d->job_export(job, "voxelprint", path, 0, NULL, NULL, NULL, &error) == UNSCATTER_OK,
            "export the in-memory job");
      if (error) fprintf(stderr, "c_host: %s\n", error);
      d->free_string(error);
      error = NULL;
      snprintf(path, sizeof path, "%s/memory/slices/memory_cube_0001.png", argv[4]);
      CHECK(exists(path), "the in-memory job's first slice");
      CHECK(d->job_report(job, &text, NULL) == UNSCATTER_OK && text &&
                strstr(text, "surface_samples"),
            "report of the in-memory job");
      d->free_string(text);
      text = NULL;
      /* Scale-out (revision 3): a group that cannot be is refused, and none is one process. */
      CHECK(UNSCATTER_DRIVER_HAS(d, set_process_group), "the driver shares predictions (rev. 3)");
      if (UNSCATTER_DRIVER_HAS(d, set_process_group)) {
        unscatter_process_group group;
        memset(&group, 0, sizeof group);
        group.struct_size = sizeof group;
        group.rank = 2;
        group.size = 2;
        CHECK(d->set_process_group(&group, &error) == UNSCATTER_ERROR_ARGUMENT && error &&
                  strstr(error, "rank 2 of 2"),
              "a process group whose rank is outside it is refused, naming it");
        d->free_string(error);
        error = NULL;
        CHECK(d->set_process_group(NULL, &error) == UNSCATTER_OK, "back to one process");
      }
      /* The tray: two copies of the file job beside the in-memory cube. */
      CHECK(UNSCATTER_DRIVER_HAS(d, tray_free), "the driver has trays (revision 2)");
      if (UNSCATTER_DRIVER_HAS(d, tray_free)) {
        unscatter_job* file_job = make_job(d, argv[2], argv[3]);
        unscatter_tray_settings tray_settings;
        unscatter_tray* tray = NULL;
        const double origin[2] = {0.0, 0.0};
        memset(&tray_settings, 0, sizeof tray_settings);
        tray_settings.struct_size = sizeof tray_settings;
        tray_settings.on_message = print_message;
        CHECK(file_job != NULL, "the tray's file job");
        CHECK(d->tray_create(&tray_settings, &tray, &error) == UNSCATTER_OK, "tray_create");
        if (tray && file_job) {
          /* Two parts at one place: refused, naming both. */
          CHECK(d->tray_add_part(tray, file_job, origin, &error) == UNSCATTER_OK, "add part 1");
          CHECK(d->tray_add_part(tray, job, origin, &error) == UNSCATTER_OK, "add part 2");
          snprintf(path, sizeof path, "%s/tray", argv[4]);
          status = d->tray_export(tray, "voxelprint", path, 0, NULL, NULL, NULL, &error);
          CHECK(status == UNSCATTER_ERROR_INPUT && error && strstr(error, "overlaps") &&
                    strstr(error, "part 1") && strstr(error, "part 2"),
                "overlapping parts are refused, naming both");
          if (error) printf("overlap: %s\n", error);
          d->free_string(error);
          error = NULL;
          CHECK(!exists(path), "nothing written for the refused tray");
          CHECK(d->tray_add_part(tray, file_job, NULL, &error) == UNSCATTER_OK, "add part 3");
          CHECK(d->tray_arrange(tray, 3.0, &error) == UNSCATTER_OK, "tray_arrange");
          status = d->tray_export(tray, "voxelprint", path, 0, NULL, NULL, NULL, &error);
          CHECK(status == UNSCATTER_OK, "tray_export");
          if (error) fprintf(stderr, "c_host: %s\n", error);
          d->free_string(error);
          error = NULL;
          CHECK(d->tray_manifest(tray, &text, NULL) == UNSCATTER_OK && text &&
                    strstr(text, "\"part_count\": 3") && strstr(text, "memory_cube"),
                "the tray's manifest lists its parts");
          d->free_string(text);
          text = NULL;
          snprintf(path, sizeof path, "%s/tray/job.json", argv[4]);
          CHECK(exists(path), "the tray's job.json");
          /* Cancelled midway through its slices: an error, and no folder of either name. */
          memset(&cancel, 0, sizeof cancel);
          snprintf(path, sizeof path, "%s/tray_cancelled", argv[4]);
          status = d->tray_export(tray, "voxelprint", path, 0, cancel_midway, &cancel, &cancel.flag,
                                  &error);
          CHECK(status == UNSCATTER_ERROR_CANCELLED && cancel.saw_halftone,
                "the tray export is cancelled midway");
          d->free_string(error);
          error = NULL;
          CHECK(!exists(path), "no tray folder after cancelling");
          snprintf(path, sizeof path, "%s/tray_cancelled.partial", argv[4]);
          CHECK(!exists(path), "no partial tray folder after cancelling");
        }
        if (tray) d->tray_free(tray);
        if (file_job) d->job_free(file_job);
      }
      d->job_free(job);
    }
  }
  dlclose(library);
  printf("%d passed, %d failed\n", failures ? 0 : 1, failures ? 1 : 0);
  return failures ? 1 : 0;
}
