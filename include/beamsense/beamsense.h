/* beamsense.h: the C API of beamsense (C99; usable from C++, LabVIEW, Simulink, ctypes).
 *
 * Two opaque handles:
 *   beamsense_model      the constant reconstruction model built from a YAML config;
 *                        read-only after creation, may be shared by any number of threads.
 *   beamsense_workspace  the per-frame scratch memory of one solving thread, made from a
 *                        model; use each workspace from one thread at a time.
 *
 * Calling pattern (docs/c-api.md): create the model and one workspace per thread outside
 * the real-time loop; inside it call only beamsense_solve, which allocates nothing, takes
 * no lock and never throws or aborts.
 *
 * Errors: every function that can fail returns an int status, BEAMSENSE_OK (0) on success
 * or one of the BEAMSENSE_E... / solve codes below; beamsense_status_string() names a code.
 * The message that says what exactly went wrong is kept, thread-safely, by the handle the
 * call was given:
 *   - creating a model (no handle exists yet): written into the caller's error buffer
 *     (error, error_size), always NUL-terminated and truncated to fit; may be NULL/0;
 *   - calls on a model: beamsense_model_error() copies the message of the last failed call
 *     on that model (guarded by a mutex inside the handle, so concurrent failing calls on a
 *     shared model are safe; the message is the one of whichever failed last);
 *   - calls on a workspace (workspace creation excepted, see there) and beamsense_solve:
 *     beamsense_workspace_error() returns the message of the last failed call on that
 *     workspace (no lock: a workspace is used by one thread at a time);
 *   - a call given no usable handle (a NULL workspace to beamsense_solve, a NULL model)
 *     has only its status code.
 * A message is written only when a call fails; it stays until the next failure.
 * No C++ exception ever leaves a function of this header (std::bad_alloc included: it
 * becomes BEAMSENSE_E_OUT_OF_MEMORY).
 *
 * Strings are NUL-terminated UTF-8 (paths as the platform's fopen takes them). Arrays are
 * caller-owned; their length is passed beside them.
 */
#ifndef BEAMSENSE_BEAMSENSE_H
#define BEAMSENSE_BEAMSENSE_H

#include <stddef.h>

/* BEAMSENSE_C_API marks the exported functions: the shared libbeamsense_c exports these and
 * nothing else. Windows: define BEAMSENSE_C_STATIC when linking the static library. */
#if defined(_WIN32) || defined(__CYGWIN__)
#  if defined(BEAMSENSE_C_STATIC)
#    define BEAMSENSE_C_API
#  elif defined(BEAMSENSE_C_BUILD)
#    define BEAMSENSE_C_API __declspec(dllexport)
#  else
#    define BEAMSENSE_C_API __declspec(dllimport)
#  endif
#elif defined(__GNUC__)
#  define BEAMSENSE_C_API __attribute__((visibility("default")))
#else
#  define BEAMSENSE_C_API
#endif

#ifdef __cplusplus
extern "C" {
#endif

/* ---- status codes ------------------------------------------------------------------- */

enum {
  BEAMSENSE_OK = 0,
  /* beamsense_solve's own outcomes (the frame was processed; see beamsense_summary): */
  BEAMSENSE_NON_FINITE_INPUT = 1, /* a reading is NaN or Inf: v, w, phi are NaN */
  BEAMSENSE_WRONG_SIZE = 2,       /* the frame does not have the model's channel count */
  BEAMSENSE_IMPLAUSIBLE_INPUT = 3, /* a finite reading beyond max_abs_strain: v, w, phi are NaN */
  BEAMSENSE_CHANNEL_LEFT_OUT = 4,  /* a NaN, Inf or implausible reading was left out of the frame
                                      (the model's precomputed plan without it, docs/faults.md):
                                      v, w, phi are valid; bad_channel names it */
  /* errors (nothing was done): */
  BEAMSENSE_E_NULL_ARGUMENT = 10,    /* a required pointer (handle, array, out-parameter) is NULL */
  BEAMSENSE_E_BUFFER_TOO_SMALL = 11, /* an output array or string buffer is too small */
  BEAMSENSE_E_INDEX = 12,            /* an index is out of range */
  BEAMSENSE_E_MODEL_MISMATCH = 13,   /* the workspace was made from another model */
  BEAMSENSE_E_CONFIG = 20,           /* the YAML config is invalid or unreadable (file:line: key: ...) */
  BEAMSENSE_E_MODEL = 21,            /* the layout cannot determine the requested modes (build_model refused) */
  BEAMSENSE_E_INPUT = 22,            /* other bad input, e.g. a missing or malformed modes file */
  BEAMSENSE_E_OUT_OF_MEMORY = 30,    /* std::bad_alloc */
  BEAMSENSE_E_INTERNAL = 31          /* a bug in beamsense (an internal check failed) */
};

/* ---- handles and the solve's summary -------------------------------------------------- */

typedef struct beamsense_model beamsense_model;
typedef struct beamsense_workspace beamsense_workspace;

/* The health of one solve (the C++ SolveSummary). Two 32-bit ints, then three doubles:
 * the same layout with any struct packing (a LabVIEW cluster I32, I32, DBL, DBL, DBL). */
typedef struct beamsense_summary {
  int status;                /* BEAMSENSE_OK, _CHANNEL_LEFT_OUT, _NON_FINITE_INPUT, _IMPLAUSIBLE_INPUT or _WRONG_SIZE */
  int bad_channel;           /* first failed channel (0-based, canonical order), or -1 */
  double torsion_residual;   /* ||A_t q - gamma|| (engineering shear strain) */
  double axial_residual;     /* max over stations of the axial least-squares residual */
  double curvature_residual; /* ||N r - kappa|| over both bending directions [1/m] */
} beamsense_summary;

/* ---- version and codes ---------------------------------------------------------------- */

/* The library's version, "MAJOR.MINOR.PATCH" (static storage). */
BEAMSENSE_C_API const char* beamsense_version(void);
/* The same as MAJOR * 10000 + MINOR * 100 + PATCH. */
BEAMSENSE_C_API int beamsense_version_number(void);
/* A short description of a status code (static storage; "unknown status code" otherwise). */
BEAMSENSE_C_API const char* beamsense_status_string(int status);

/* ---- model ---------------------------------------------------------------------------- */

/* Loads a YAML config file (docs/config.md) and builds its model into *model. On failure
 * *model is NULL and the message (e.g. "cfg.yaml:12: section.diameter: ...") is written
 * into error[0 .. error_size-1]. Returns BEAMSENSE_OK, _E_NULL_ARGUMENT (path or model
 * NULL), _E_CONFIG, _E_MODEL, _E_INPUT, _E_OUT_OF_MEMORY or _E_INTERNAL. */
BEAMSENSE_C_API int beamsense_model_create_from_file(const char* path, beamsense_model** model,
                                                     char* error, size_t error_size);
/* The same from YAML text (messages name it "<string>"); relative modes-file paths are
 * relative to the current directory. */
BEAMSENSE_C_API int beamsense_model_create_from_string(const char* yaml, beamsense_model** model,
                                                       char* error, size_t error_size);
/* Frees the model (NULL is allowed). Its workspaces may be destroyed before or after it
 * (each keeps the model's data alive until it is destroyed itself). */
BEAMSENSE_C_API void beamsense_model_destroy(beamsense_model* model);

/* Copies the message of the last failed call on `model` into buffer[0 .. size-1]
 * (NUL-terminated, truncated to fit; "" if none failed) and returns the message's full
 * length, as snprintf does. A NULL model gives "model is NULL". */
BEAMSENSE_C_API size_t beamsense_model_error(const beamsense_model* model, char* buffer, size_t size);

/* Number of strain channels of one frame (the length of beamsense_solve's `channels`). */
BEAMSENSE_C_API int beamsense_model_channel_count(const beamsense_model* model, size_t* count);
/* The canonical name of channel `index` (0-based), e.g. "s1_sg1_axial", "s3_sg2_shear":
 * the frame's order and the strain CSV's column names. Names are shorter than 64 bytes
 * unless the config's sensor ids are long. _E_INDEX for index >= count; _E_BUFFER_TOO_SMALL
 * when the name and its NUL do not fit in `size` (the buffer then holds it truncated). */
BEAMSENSE_C_API int beamsense_model_channel_name(const beamsense_model* model, size_t index,
                                                 char* buffer, size_t size);
/* Number of points where the shape is reported: the stations, then the config's
 * output points (the length of beamsense_solve's v, w, phi). */
BEAMSENSE_C_API int beamsense_model_point_count(const beamsense_model* model, size_t* count);
/* The span positions xi [m] of the points into xi[0 .. count-1]; _E_BUFFER_TOO_SMALL if
 * size < count (nothing written). */
BEAMSENSE_C_API int beamsense_model_points(const beamsense_model* model, double* xi, size_t size);

/* ---- workspace ------------------------------------------------------------------------ */

/* Allocates the per-frame memory of one solving thread for `model` into *workspace.
 * Failure messages go to the model (beamsense_model_error). */
BEAMSENSE_C_API int beamsense_workspace_create(const beamsense_model* model, beamsense_workspace** workspace);
/* Frees the workspace (NULL is allowed). */
BEAMSENSE_C_API void beamsense_workspace_destroy(beamsense_workspace* workspace);
/* The message of the last failed call on `workspace` ("" if none; "workspace is NULL" for
 * NULL). The pointer is owned by the workspace: valid until its next call or destruction. */
BEAMSENSE_C_API const char* beamsense_workspace_error(const beamsense_workspace* workspace);

/* ---- solve ---------------------------------------------------------------------------- */

/* Reconstructs one frame: `channels` holds channel_count strains (dimensionless) in the
 * canonical order of beamsense_model_channel_name; `time` [s] is carried along. Writes the
 * shape at the model's points into v [m] (chordwise), w [m] (flapwise), phi [rad] (elastic
 * twist), each of length point_count >= beamsense_model_point_count (extra elements are
 * left untouched; any of v, w, phi may be NULL when not wanted), and the summary into
 * *summary (may be NULL). No allocation, no lock, no exception.
 * Returns BEAMSENSE_OK; BEAMSENSE_NON_FINITE_INPUT or BEAMSENSE_WRONG_SIZE (the frame was
 * processed: v, w, phi are NaN and the summary says why); or an error with nothing written:
 * _E_NULL_ARGUMENT (model, workspace or channels NULL), _E_MODEL_MISMATCH,
 * _E_BUFFER_TOO_SMALL (point_count too small). The message is in the workspace. */
BEAMSENSE_C_API int beamsense_solve(const beamsense_model* model, beamsense_workspace* workspace,
                                    const double* channels, size_t channel_count, double time,
                                    double* v, double* w, double* phi, size_t point_count,
                                    beamsense_summary* summary);

#ifdef __cplusplus
} /* extern "C" */
#endif

#endif /* BEAMSENSE_BEAMSENSE_H */
