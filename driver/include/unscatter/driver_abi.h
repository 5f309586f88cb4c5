/* unscatter print-driver ABI.
 *
 * A driver is a shared library that exports one function, unscatter_driver_entry(), returning
 * a versioned table of plain C functions. Hosts (the `unscatter` command line, a slicer, a
 * print server) find drivers in plug-in folders, check the version and use only this table.
 * Nothing but plain C types crosses the boundary; no C++ exception ever does: every fallible
 * call returns a status code and, where asked, a one-line message the host frees with
 * free_string().
 *
 * Compiles as C99 and as C++.
 */
#ifndef UNSCATTER_DRIVER_ABI_H
#define UNSCATTER_DRIVER_ABI_H

#include <stddef.h>
#include <stdint.h>

#ifdef __cplusplus
extern "C" {
#endif

/* Bumped whenever the table or a struct below changes incompatibly. */
#define UNSCATTER_DRIVER_ABI_VERSION 1u

/* Additions that keep the ABI compatible are appended to the table and counted here: a host
 * finds what a driver has from the table's struct_size (UNSCATTER_DRIVER_HAS below).
 *   revision 1: jobs of one model;
 *   revision 2: trays (several jobs printed together), tray_* functions; rotation_deg,
 *               noise_threshold;
 *   revision 3: scale-out over processes, set_process_group. */
#define UNSCATTER_DRIVER_ABI_REVISION 3u

/* The name of the exported entry point, for dlsym(). */
#define UNSCATTER_DRIVER_ENTRY_SYMBOL "unscatter_driver_entry"

#if defined(_WIN32)
#define UNSCATTER_DRIVER_EXPORT __declspec(dllexport)
#else
#define UNSCATTER_DRIVER_EXPORT __attribute__((visibility("default")))
#endif

/* Status codes. */
typedef enum unscatter_status {
  UNSCATTER_OK = 0,
  UNSCATTER_ERROR_INPUT = 1,     /* the model cannot be read or printed */
  UNSCATTER_ERROR_PROFILE = 2,   /* the printer profile does not validate */
  UNSCATTER_ERROR_OUTPUT = 3,    /* the output cannot be written */
  UNSCATTER_ERROR_CANCELLED = 4, /* the cancel flag was raised */
  UNSCATTER_ERROR_ARGUMENT = 5,  /* a null pointer, an unknown format, a call out of order */
  UNSCATTER_ERROR_INTERNAL = 6   /* a bug: please report the message */
} unscatter_status;

/* Capability bits returned by capabilities(). */
#define UNSCATTER_CAP_DIRECT 0x1u      /* direct mode (texture in a thin shell) */
#define UNSCATTER_CAP_COMPENSATE 0x2u  /* scattering compensation */
#define UNSCATTER_CAP_MESH_FILE 0x4u   /* jobs from .glb/.gltf/.obj files */
#define UNSCATTER_CAP_MESH_MEMORY 0x8u /* jobs from in-memory triangles */
#define UNSCATTER_CAP_CANCEL 0x10u     /* run/export honour the cancel flag */

/* Progress of a long call: the stage's name and percent done (-1 when unknown). */
typedef void (*unscatter_progress_fn)(void* user, const char* stage, int percent);
/* A warning (one line) about recoverable input problems. */
typedef void (*unscatter_message_fn)(void* user, const char* message);

/* Up axis of the model. */
typedef enum unscatter_up_axis {
  UNSCATTER_UP_Y = 0,
  UNSCATTER_UP_Z = 1,
  UNSCATTER_UP_X = 2
} unscatter_up_axis;

/* How a job is set up. Zero-initialise, set struct_size = sizeof(unscatter_job_settings), then
 * fill what you need: zero values mean the defaults. */
typedef struct unscatter_job_settings {
  uint32_t struct_size;
  const char* profile;             /* profile name or JSON path (required) */
  const char* mode;                /* "compensate" (default when NULL) or "direct" */
  double unit_mm;                  /* mm per model unit; 0: the format's own (glTF m), else mm */
  double scale[3];                 /* per model axis; all 0: 1, 1, 1 */
  double size_mm;                  /* > 0: scale uniformly so the longest side has this length */
  unscatter_up_axis up;            /* default UNSCATTER_UP_Y */
  uint64_t seed;                   /* Monte Carlo seed */
  int32_t threads;                 /* 0: all cores */
  int32_t allow_open;              /* non-zero: close holes however wide (see sheet_mm) */
  const char* command_line;        /* recorded in the manifest; may be NULL */
  unscatter_message_fn on_message; /* warnings, one line each, no "warning:" prefix; may be NULL */
  void* message_user;
  /* Compensation (fields a host built against an older header lacks: its struct_size ends
   * before them, and the driver then uses the defaults). Zero: the default. */
  int32_t iterations;  /* most refinement iterations (default 6) */
  uint32_t spp;        /* paths per surface sample and channel, last iterations (default 32) */
  double ca;           /* Algorithm 1's darkening scale c_a in (0, 100] (default 4.0) */
  double converged_de; /* stop when the mean CIEDE2000 changes less (default 0.05; < 0: never) */
  uint32_t report_spp; /* paths of the report's predictions (default 128) */
  int32_t report;      /* non-zero: predict and report also in direct mode */
  const char* out_dir; /* the job folder export will write: compensate jobs checkpoint every
                        * iteration into out_dir.partial/ (NULL: no checkpoints) */
  int32_t resume;      /* non-zero: continue the checkpoint in out_dir.partial/ */
  int32_t force;       /* non-zero: an existing out_dir may be replaced */
  /* Model limits: a model with more triangles, or a texture with more pixels, is refused
   * before it is allocated. Zero: the default (2e8 triangles, 2^28 pixels). */
  uint64_t max_triangles;
  uint64_t max_texture_pixels;
  /* Meshes that are not closed are repaired by the winding number (holes closed, overlaps
   * joined); open sheets of zero thickness print this thick [mm], texture on both faces.
   * Zero: the default (1 mm); negative: sheets are left out. */
  double sheet_mm;
  /* Non-zero: a texture that cannot be found or decoded prints as its material's colour (with
   * a warning) instead of failing the job. */
  int32_t allow_missing_textures;
  /* Non-zero: export with the per-voxel halftoning and level-6 PNG deflate used before, the
   * baseline of the export benchmark (the same slice pixels, slower, other PNG bytes). */
  int32_t reference_export;
  /* Turn about the printer's z axis [degrees, counter-clockwise seen from above], after the
   * up axis and the fit: how the part lies on the tray. */
  double rotation_deg;
  /* The loop's soft threshold on the residual, in standard errors of the prediction (default
   * 1.5; < 0: none, so noise reaches the update; compare the two). */
  double noise_threshold;
  /* Thin parts (compensate mode). multi_connections non-zero: further correspondences to the
   * other sides and their secondary lightening passes (paper 5.2); off by default, because on
   * the two-sided charts they raised the cross-talk (BENCHMARKS.md). no_content_aware non-zero:
   * no content-aware gamut mapping (paper 6.2), which is on by default. */
  int32_t multi_connections;
  int32_t no_content_aware;
  /* Gaussian sigma [mm] with which the content-aware mapping smooths the surface colours before
   * it pairs them (default 0.3; at most 3; < 0: no smoothing, every sample paired on its own).
   * Smaller values move more pairs: less imprint of the other side, more change of the colours
   * (BENCHMARKS.md, "Thin walls"). */
  double content_aware_sigma_mm;
  /* Thin parts with multi_connections: the decay length [mm] of a voxel's share in the
   * secondary lightening passes, exp(-distance to the other side's sample / length) (default
   * 0.65, the decay of the direct mode's cross-talk with wall thickness; at most 10; < 0: the
   * whole residual, as the paper writes Algorithm 1; BENCHMARKS.md, "Thin walls"). */
  double negotiation_length_mm;
} unscatter_job_settings;

/* An image for in-memory meshes: 8-bit sRGB, row 0 at the top, 3 or 4 channels (alpha is
 * ignored). */
typedef struct unscatter_image {
  int32_t width;
  int32_t height;
  int32_t channels;
  const uint8_t* pixels;
} unscatter_image;

/* Triangles in memory. Texture coordinates follow glTF (origin at the image's top left). */
typedef struct unscatter_mesh {
  uint32_t struct_size;
  const char* name; /* names the outputs (like a file stem) */
  size_t vertex_count;
  const float* positions; /* 3 per vertex, in model units */
  const float* uvs;       /* 2 per vertex, or NULL */
  const float* colors;    /* 3 per vertex, linear RGB, or NULL */
  size_t triangle_count;
  const uint32_t* indices;       /* 3 per triangle, counter-clockwise seen from outside */
  const int32_t* triangle_image; /* image index per triangle (-1: none), or NULL: image 0 */
  size_t image_count;
  const unscatter_image* images;
} unscatter_mesh;

/* An opaque job owned by the driver. */
typedef struct unscatter_job unscatter_job;

/* An opaque tray (revision 2): several jobs printed together as one slice stack. */
typedef struct unscatter_tray unscatter_tray;

/* How a tray is set up. Zero-initialise and set struct_size = sizeof(unscatter_tray_settings). */
typedef struct unscatter_tray_settings {
  uint32_t struct_size;
  int32_t threads;                 /* 0: all cores */
  const char* command_line;        /* recorded in the manifest; may be NULL */
  unscatter_message_fn on_message; /* warnings, one line each; may be NULL */
  void* message_user;
} unscatter_tray_settings;

/* Processes that share the predictions of a job (revision 3; DESIGN section 1, "Scale-out"),
 * e.g. the ranks of an MPI job. Every process creates and runs the same job with the same
 * settings; the driver walks this process's share of each prediction's surface samples and
 * combines the shares through the callbacks, so every process holds the whole result, the bytes
 * one process would have. Only rank 0 writes checkpoints; a host exports on rank 0 only (export
 * predicts nothing). The callbacks are called from the thread that called job_run and return 0
 * on success. */
typedef struct unscatter_process_group {
  uint32_t struct_size; /* sizeof(unscatter_process_group) */
  int32_t rank;         /* this process, 0 .. size - 1 */
  int32_t size;
  void* context;
  /* Element-wise sum over the processes, in place, on every process. */
  int (*sum_doubles)(void* context, double* values, size_t count);
  int (*sum_uint64)(void* context, uint64_t* values, size_t count);
  /* Every process's `value`, in rank order, into out[0 .. size - 1], on every process. */
  int (*gather_doubles)(void* context, double value, double* out);
} unscatter_process_group;

/* The table a driver returns. Functions returning char* give strings the host frees with
 * free_string(); error/message out-parameters may be NULL when the host does not want them. */
typedef struct unscatter_driver_v1 {
  uint32_t abi_version; /* UNSCATTER_DRIVER_ABI_VERSION the driver was built with */
  uint32_t struct_size; /* sizeof(unscatter_driver_v1) of the driver */

  const char* (*name)(void);    /* e.g. "j750"; static string */
  const char* (*version)(void); /* e.g. "0.1.0"; static string */
  const char* (*description)(void);
  uint32_t (*capabilities)(void);

  /* Output formats: count, then id / extension / description of each (static strings). */
  size_t (*format_count)(void);
  unscatter_status (*format_info)(size_t index, const char** id, const char** extension,
                                  const char** description);

  /* Profiles: a JSON array of {"id", "name", "path", "printable"} found in the driver's folders. */
  unscatter_status (*list_profiles)(char** json, char** error);
  /* Loads a profile by name or path and returns it, resolved, as JSON. */
  unscatter_status (*load_profile)(const char* name_or_path, char** json, char** error);
  /* Validates a profile file for printing. */
  unscatter_status (*validate_profile)(const char* path, char** error);

  /* Jobs: create from a file or from memory (reads and keeps the model), run (the stages up to
   * the solution), export (halftone and write the job folder in a format), then free. */
  unscatter_status (*job_create_from_file)(const unscatter_job_settings* settings,
                                           const char* model_path, unscatter_job** job,
                                           char** error);
  unscatter_status (*job_create_from_mesh)(const unscatter_job_settings* settings,
                                           const unscatter_mesh* mesh, unscatter_job** job,
                                           char** error);
  /* `cancel` may be NULL; when it points to a non-zero value the call stops soon, cleans up and
   * returns UNSCATTER_ERROR_CANCELLED. The stage that was running is named in *error. */
  unscatter_status (*job_run)(unscatter_job* job, unscatter_progress_fn progress, void* user,
                              const volatile int* cancel, char** error);
  unscatter_status (*job_export)(unscatter_job* job, const char* format_id, const char* out_dir,
                                 int force, unscatter_progress_fn progress, void* user,
                                 const volatile int* cancel, char** error);
  /* The manifest (job.json) of the last export, and the job's report, as JSON. */
  unscatter_status (*job_manifest)(const unscatter_job* job, char** json, char** error);
  unscatter_status (*job_report)(const unscatter_job* job, char** json, char** error);
  void (*job_free)(unscatter_job* job);

  void (*free_string)(char* text);

  /* ---- revision 2: trays ----
   * A tray holds copies of jobs that have run (job_run); the jobs stay the host's and must
   * outlive the tray. Each part keeps its job's texture, mode and report; copies of one job
   * share its solution. Parts are placed by position or by tray_arrange, then exported as one
   * job folder whose job.json lists them (with each job's report under parts/). */
  unscatter_status (*tray_create)(const unscatter_tray_settings* settings, unscatter_tray** tray,
                                  char** error);
  /* Adds one copy of `job` whose box (clear coat included) starts at position_mm[0], [1] on the
   * tray [mm from the tray's minimum x and y]; position_mm NULL: placed by tray_arrange. */
  unscatter_status (*tray_add_part)(unscatter_tray* tray, const unscatter_job* job,
                                    const double* position_mm, char** error);
  /* Places every part automatically, gap_mm apart (shelves along x, deepest parts first). */
  unscatter_status (*tray_arrange)(unscatter_tray* tray, double gap_mm, char** error);
  /* Halftones and writes the tray's job folder. Parts that overlap or leave the tray are an
   * UNSCATTER_ERROR_INPUT naming them; cancel and progress as job_export. */
  unscatter_status (*tray_export)(unscatter_tray* tray, const char* format_id, const char* out_dir,
                                  int force, unscatter_progress_fn progress, void* user,
                                  const volatile int* cancel, char** error);
  unscatter_status (*tray_manifest)(const unscatter_tray* tray, char** json, char** error);
  void (*tray_free)(unscatter_tray* tray);

  /* ---- revision 3: scale-out ----
   * Shares the predictions of the jobs run after it with `group` (copied; NULL: one process
   * again). UNSCATTER_ERROR_ARGUMENT for a group with a bad rank or size or no callbacks. */
  unscatter_status (*set_process_group)(const unscatter_process_group* group, char** error);
} unscatter_driver_v1;

/* Non-zero when the driver's table has `member` (a function added in a later revision). */
#define UNSCATTER_DRIVER_HAS(table, member)                                                   \
  ((table)->struct_size >= offsetof(unscatter_driver_v1, member) + sizeof((table)->member) && \
   (table)->member != NULL)

/* The entry point. Returns the driver's table (NULL only if the driver cannot run at all); the
 * host must check the table's abi_version against its own UNSCATTER_DRIVER_ABI_VERSION before
 * using anything else in it. */
typedef const unscatter_driver_v1* (*unscatter_driver_entry_fn)(uint32_t host_abi_version);
UNSCATTER_DRIVER_EXPORT const unscatter_driver_v1* unscatter_driver_entry(
    uint32_t host_abi_version);

#ifdef __cplusplus
}
#endif

#endif /* UNSCATTER_DRIVER_ABI_H */
