/* Tests of the C API (include/beamsense/beamsense.h), compiled as C99: every function, and
 * every error path returning its code and its message. A small assertion harness: each
 * CHECK counts, a failed one prints file:line and the condition; the last line is
 * "N passed, N failed" and the exit status is non-zero if any failed.
 *
 *   capi_test   (BEAMSENSE_SOURCE_DIR and BEAMSENSE_EXPECTED_VERSION come from CMake) */
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "beamsense/beamsense.h"

static int g_passed = 0;
static int g_failed = 0;

static void check(int ok, const char* file, int line, const char* what) {
  if (ok) {
    ++g_passed;
  } else {
    ++g_failed;
    fprintf(stderr, "%s:%d: FAILED: %s\n", file, line, what);
  }
}
#define CHECK(cond) check((cond) != 0, __FILE__, __LINE__, #cond)
#define CHECK_EQ(a, b) check((a) == (b), __FILE__, __LINE__, #a " == " #b)
/* The message `text` contains `part` (the messages say what is wrong, with the numbers). */
static void check_contains(const char* text, const char* part, const char* file, int line) {
  const int ok = text != NULL && strstr(text, part) != NULL;
  check(ok, file, line, "message contains the expected text");
  if (!ok) fprintf(stderr, "  message: '%s'\n  expected to contain: '%s'\n", text ? text : "(null)", part);
}
#define CHECK_CONTAINS(text, part) check_contains((text), (part), __FILE__, __LINE__)

static const char* const kConfig = BEAMSENSE_SOURCE_DIR "/examples/circular-beam.yaml";
enum { kChannels = 25, kPoints = 6 }; /* the default case: 5 stations x (2 rosettes + 1 FBG), + tip */

static char* read_file(const char* path) {
  FILE* f = fopen(path, "rb");
  char* text = NULL;
  long n = 0;
  if (f == NULL) return NULL;
  if (fseek(f, 0, SEEK_END) == 0 && (n = ftell(f)) >= 0 && fseek(f, 0, SEEK_SET) == 0) {
    text = (char*)malloc((size_t)n + 1);
    if (text != NULL) {
      if (fread(text, 1, (size_t)n, f) != (size_t)n) n = 0;
      text[n] = '\0';
    }
  }
  fclose(f);
  return text;
}

/* A frame of plausible strains (not a physical load case; the ctypes test compares the
 * physical one with the CLI). */
static void make_frame(double* frame, double scale) {
  int i;
  for (i = 0; i < kChannels; ++i) frame[i] = scale * 1e-4 * sin(0.7 * (i + 1));
}

static void test_version_and_codes(void) {
  static const int codes[] = {BEAMSENSE_OK,
                              BEAMSENSE_NON_FINITE_INPUT,
                              BEAMSENSE_WRONG_SIZE,
                              BEAMSENSE_E_NULL_ARGUMENT,
                              BEAMSENSE_E_BUFFER_TOO_SMALL,
                              BEAMSENSE_E_INDEX,
                              BEAMSENSE_E_MODEL_MISMATCH,
                              BEAMSENSE_E_CONFIG,
                              BEAMSENSE_E_MODEL,
                              BEAMSENSE_E_INPUT,
                              BEAMSENSE_E_OUT_OF_MEMORY,
                              BEAMSENSE_E_INTERNAL};
  size_t i;
  CHECK(strcmp(beamsense_version(), BEAMSENSE_EXPECTED_VERSION) == 0);
  CHECK_EQ(beamsense_version_number(), BEAMSENSE_EXPECTED_VERSION_NUMBER);
  CHECK(strcmp(beamsense_status_string(BEAMSENSE_OK), "ok") == 0);
  for (i = 0; i < sizeof codes / sizeof codes[0]; ++i) {
    const char* s = beamsense_status_string(codes[i]);
    CHECK(s != NULL && strlen(s) > 0 && strcmp(s, "unknown status code") != 0);
  }
  CHECK(strcmp(beamsense_status_string(-1), "unknown status code") == 0);
  CHECK(strcmp(beamsense_status_string(999), "unknown status code") == 0);
  CHECK_CONTAINS(beamsense_status_string(BEAMSENSE_E_BUFFER_TOO_SMALL), "too small");
}

static void test_model_queries(void) {
  beamsense_model* model = NULL;
  char error[512] = "not cleared";
  char name[64];
  size_t count = 0;
  double xi[kPoints + 1];
  static const double expected_xi[kPoints] = {0.045, 0.090, 0.135, 0.270, 0.540, 0.91};
  int i;

  CHECK_EQ(beamsense_model_create_from_file(kConfig, &model, error, sizeof error), BEAMSENSE_OK);
  CHECK(model != NULL);
  CHECK(strcmp(error, "") == 0);
  if (model == NULL) return;
  CHECK_EQ(beamsense_model_error(model, name, sizeof name), 0u); /* nothing failed yet */
  CHECK(strcmp(name, "") == 0);

  CHECK_EQ(beamsense_model_channel_count(model, &count), BEAMSENSE_OK);
  CHECK_EQ(count, (size_t)kChannels);
  CHECK_EQ(beamsense_model_channel_name(model, 0, name, sizeof name), BEAMSENSE_OK);
  CHECK(strcmp(name, "s1_sg1_axial") == 0);
  CHECK_EQ(beamsense_model_channel_name(model, 1, name, sizeof name), BEAMSENSE_OK);
  CHECK(strcmp(name, "s1_sg1_shear") == 0);
  CHECK_EQ(beamsense_model_channel_name(model, 4, name, sizeof name), BEAMSENSE_OK);
  CHECK(strcmp(name, "s1_fo1_axial") == 0);
  CHECK_EQ(beamsense_model_channel_name(model, kChannels - 1, name, sizeof name), BEAMSENSE_OK);
  CHECK(strcmp(name, "s5_fo1_axial") == 0);

  CHECK_EQ(beamsense_model_point_count(model, &count), BEAMSENSE_OK);
  CHECK_EQ(count, (size_t)kPoints);
  xi[kPoints] = -1.0;
  CHECK_EQ(beamsense_model_points(model, xi, kPoints + 1), BEAMSENSE_OK); /* larger is fine */
  for (i = 0; i < kPoints; ++i) CHECK(fabs(xi[i] - expected_xi[i]) < 1e-15);
  CHECK_EQ(xi[kPoints], -1.0); /* untouched */

  /* error paths of the queries: code, and the message kept by the model */
  CHECK_EQ(beamsense_model_channel_name(model, kChannels, name, sizeof name), BEAMSENSE_E_INDEX);
  CHECK(strcmp(name, "") == 0);
  beamsense_model_error(model, error, sizeof error);
  CHECK_CONTAINS(error, "channel index 25 is out of range; the model has 25 channels (0 .. 24)");

  CHECK_EQ(beamsense_model_channel_name(model, 0, name, 5), BEAMSENSE_E_BUFFER_TOO_SMALL);
  CHECK(strcmp(name, "s1_s") == 0); /* truncated, NUL-terminated */
  beamsense_model_error(model, error, sizeof error);
  CHECK_CONTAINS(error, "channel 0 's1_sg1_axial' needs 13 bytes with its NUL; the buffer has 5");
  CHECK_EQ(beamsense_model_channel_name(model, 0, name, 12), BEAMSENSE_E_BUFFER_TOO_SMALL); /* no room for NUL */
  CHECK_EQ(beamsense_model_channel_name(model, 0, name, 13), BEAMSENSE_OK);                 /* exactly fits */
  CHECK_EQ(beamsense_model_channel_name(model, 0, NULL, 13), BEAMSENSE_E_NULL_ARGUMENT);
  beamsense_model_error(model, error, sizeof error);
  CHECK_CONTAINS(error, "beamsense_model_channel_name: buffer is NULL");

  xi[0] = -1.0;
  CHECK_EQ(beamsense_model_points(model, xi, kPoints - 1), BEAMSENSE_E_BUFFER_TOO_SMALL);
  CHECK_EQ(xi[0], -1.0); /* nothing written */
  beamsense_model_error(model, error, sizeof error);
  CHECK_CONTAINS(error, "beamsense_model_points: the buffer holds 5 values; the model has 6 points");
  CHECK_EQ(beamsense_model_points(model, NULL, kPoints), BEAMSENSE_E_NULL_ARGUMENT);
  beamsense_model_error(model, error, sizeof error);
  CHECK_CONTAINS(error, "xi is NULL");
  CHECK_EQ(beamsense_model_channel_count(model, NULL), BEAMSENSE_E_NULL_ARGUMENT);
  beamsense_model_error(model, error, sizeof error);
  CHECK_CONTAINS(error, "beamsense_model_channel_count: count is NULL");
  CHECK_EQ(beamsense_model_point_count(model, NULL), BEAMSENSE_E_NULL_ARGUMENT);
  beamsense_model_error(model, error, sizeof error);
  CHECK_CONTAINS(error, "beamsense_model_point_count: count is NULL");

  /* beamsense_model_error: full length returned, truncated copy */
  {
    const size_t full = beamsense_model_error(model, NULL, 0);
    char small[8];
    CHECK_EQ(full, strlen(error));
    CHECK_EQ(beamsense_model_error(model, small, sizeof small), full);
    CHECK(strlen(small) == sizeof small - 1 && strncmp(small, error, sizeof small - 1) == 0);
  }

  /* a NULL model: the code only, and beamsense_model_error says so */
  CHECK_EQ(beamsense_model_channel_count(NULL, &count), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_EQ(beamsense_model_channel_name(NULL, 0, name, sizeof name), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_EQ(beamsense_model_point_count(NULL, &count), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_EQ(beamsense_model_points(NULL, xi, kPoints), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_EQ(beamsense_model_error(NULL, error, sizeof error), strlen("model is NULL"));
  CHECK(strcmp(error, "model is NULL") == 0);

  beamsense_model_destroy(model);
  beamsense_model_destroy(NULL); /* allowed */
}

static void test_create_errors(void) {
  beamsense_model* model = (beamsense_model*)&g_passed; /* must be reset to NULL */
  char error[1024];
  char* yaml = read_file(kConfig);
  char* five_stations_six_modes = NULL;

  /* a missing file */
  CHECK_EQ(beamsense_model_create_from_file("/nonexistent/beam.yaml", &model, error, sizeof error),
           BEAMSENSE_E_CONFIG);
  CHECK(model == NULL);
  CHECK_CONTAINS(error, "/nonexistent/beam.yaml: cannot open");

  /* malformed YAML, and a key with a wrong value: file:line: key: what; expected ... */
  CHECK_EQ(beamsense_model_create_from_string("beam: [1, 2", &model, error, sizeof error), BEAMSENSE_E_CONFIG);
  CHECK(model == NULL);
  CHECK_CONTAINS(error, "<string>:");
  CHECK(yaml != NULL);
  if (yaml == NULL) return;
  {
    /* the diameter made negative */
    char* bad = (char*)malloc(strlen(yaml) + 2);
    char* at = strstr(yaml, "diameter: 0.0725");
    CHECK(at != NULL);
    if (bad != NULL && at != NULL) {
      const size_t head = (size_t)(at - yaml) + strlen("diameter: ");
      memcpy(bad, yaml, head);
      bad[head] = '-';
      strcpy(bad + head + 1, yaml + head);
      CHECK_EQ(beamsense_model_create_from_string(bad, &model, error, sizeof error), BEAMSENSE_E_CONFIG);
      CHECK(model == NULL);
      CHECK_CONTAINS(error, "<string>:11: section.diameter");
    }
    free(bad);
  }

  /* a layout that cannot determine the modes: 6 flapwise modes from 5 stations */
  five_stations_six_modes = (char*)malloc(strlen(yaml) + 1);
  if (five_stations_six_modes != NULL) {
    char* at;
    strcpy(five_stations_six_modes, yaml);
    at = strstr(five_stations_six_modes, "flapwise: {source: analytic, count: 5}");
    CHECK(at != NULL);
    if (at != NULL) {
      at[strlen("flapwise: {source: analytic, count: ")] = '6';
      CHECK_EQ(beamsense_model_create_from_string(five_stations_six_modes, &model, error, sizeof error),
               BEAMSENSE_E_MODEL);
      CHECK(model == NULL);
      CHECK_CONTAINS(error, "flapwise");
    }
  }
  free(five_stations_six_modes);

  /* a modes file that does not exist: reported when the modes are made */
  CHECK_EQ(beamsense_model_create_from_string(
               "beam: {length: 1.0}\nsection: {type: circle, diameter: 0.05}\nstations: [0.1, 0.2, 0.3]\n"
               "sensors:\n  - {id: a, kind: rosette, angle_deg: 0}\n  - {id: b, kind: rosette, angle_deg: 120}\n"
               "  - {id: c, kind: rosette, angle_deg: 240}\n"
               "modes:\n  chordwise: {source: file, path: /nonexistent/modes.yaml, count: 2}\n"
               "  flapwise: {source: analytic, count: 2}\n  torsion: {source: analytic, count: 2}\n",
               &model, error, sizeof error),
           BEAMSENSE_E_CONFIG);
  CHECK(model == NULL);
  CHECK_CONTAINS(error, "modes file '/nonexistent/modes.yaml' not found");

  /* NULL arguments */
  CHECK_EQ(beamsense_model_create_from_file(NULL, &model, error, sizeof error), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_CONTAINS(error, "beamsense_model_create_from_file: path is NULL");
  CHECK_EQ(beamsense_model_create_from_file(kConfig, NULL, error, sizeof error), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_CONTAINS(error, "beamsense_model_create_from_file: model is NULL");
  CHECK_EQ(beamsense_model_create_from_string(NULL, &model, error, sizeof error), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_CONTAINS(error, "beamsense_model_create_from_string: yaml is NULL");
  CHECK_EQ(beamsense_model_create_from_string(yaml, NULL, error, sizeof error), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_CONTAINS(error, "beamsense_model_create_from_string: model is NULL");

  /* the error buffer: truncated and NUL-terminated, or absent */
  {
    char small[8] = "xxxxxxx";
    CHECK_EQ(beamsense_model_create_from_file("/nonexistent/beam.yaml", &model, small, sizeof small),
             BEAMSENSE_E_CONFIG);
    CHECK(strcmp(small, "/nonexis") != 0 && strcmp(small, "/nonexi") == 0);
    CHECK_EQ(beamsense_model_create_from_file("/nonexistent/beam.yaml", &model, NULL, 0), BEAMSENSE_E_CONFIG);
    CHECK(model == NULL);
  }

  /* the same config from a string: the same model */
  CHECK_EQ(beamsense_model_create_from_string(yaml, &model, error, sizeof error), BEAMSENSE_OK);
  CHECK(strcmp(error, "") == 0);
  if (model != NULL) {
    size_t n = 0;
    CHECK_EQ(beamsense_model_channel_count(model, &n), BEAMSENSE_OK);
    CHECK_EQ(n, (size_t)kChannels);
    CHECK_EQ(beamsense_model_point_count(model, &n), BEAMSENSE_OK);
    CHECK_EQ(n, (size_t)kPoints);
  }
  beamsense_model_destroy(model);
  free(yaml);
}

static void test_workspace_and_solve(void) {
  beamsense_model *model = NULL, *other = NULL;
  beamsense_workspace *ws = NULL, *ws2 = NULL;
  char error[512];
  double frame[kChannels], frame2[kChannels];
  double v[kPoints], w[kPoints], phi[kPoints];
  double v2[kPoints], w2[kPoints], phi2[kPoints];
  beamsense_summary s;
  char* yaml = read_file(kConfig);
  int i;

  CHECK_EQ(beamsense_model_create_from_file(kConfig, &model, error, sizeof error), BEAMSENSE_OK);
  CHECK_EQ(beamsense_model_create_from_string(yaml ? yaml : "", &other, error, sizeof error), BEAMSENSE_OK);
  free(yaml);
  if (model == NULL || other == NULL) return;

  /* workspace creation and its errors (messages in the model) */
  ws = (beamsense_workspace*)&g_passed;
  CHECK_EQ(beamsense_workspace_create(NULL, &ws), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK(ws == NULL);
  CHECK_EQ(beamsense_workspace_create(model, NULL), BEAMSENSE_E_NULL_ARGUMENT);
  beamsense_model_error(model, error, sizeof error);
  CHECK_CONTAINS(error, "beamsense_workspace_create: workspace is NULL");
  CHECK_EQ(beamsense_workspace_create(model, &ws), BEAMSENSE_OK);
  CHECK_EQ(beamsense_workspace_create(model, &ws2), BEAMSENSE_OK);
  CHECK(ws != NULL && ws2 != NULL);
  if (ws == NULL || ws2 == NULL) return;
  CHECK(strcmp(beamsense_workspace_error(ws), "") == 0);
  CHECK(strcmp(beamsense_workspace_error(NULL), "workspace is NULL") == 0);

  /* a zero frame: zero shape, zero residuals */
  memset(frame, 0, sizeof frame);
  memset(&s, 0xff, sizeof s);
  CHECK_EQ(beamsense_solve(model, ws, frame, kChannels, 0.0, v, w, phi, kPoints, &s), BEAMSENSE_OK);
  CHECK_EQ(s.status, BEAMSENSE_OK);
  CHECK_EQ(s.bad_channel, -1);
  CHECK(s.torsion_residual == 0.0 && s.axial_residual == 0.0 && s.curvature_residual == 0.0);
  for (i = 0; i < kPoints; ++i) CHECK(v[i] == 0.0 && w[i] == 0.0 && phi[i] == 0.0);

  /* a frame and twice that frame: finite; phi doubles */
  make_frame(frame, 1.0);
  make_frame(frame2, 2.0);
  CHECK_EQ(beamsense_solve(model, ws, frame, kChannels, 1.0, v, w, phi, kPoints, &s), BEAMSENSE_OK);
  CHECK(s.torsion_residual > 0.0 && s.axial_residual > 0.0 && s.curvature_residual >= 0.0);
  CHECK_EQ(beamsense_solve(model, ws2, frame2, kChannels, 2.0, v2, w2, phi2, kPoints, NULL), BEAMSENSE_OK);
  for (i = 0; i < kPoints; ++i) {
    CHECK(isfinite(v[i]) && isfinite(w[i]) && isfinite(phi[i]));
    /* torsion is linear in the shear strains less their transverse-shear part, which follows the
       bending fit; bending is not linear (rotation by phi, 2nd-order term): phi nearly doubles
       (this arbitrary frame twists the tip by 0.43 rad) */
    CHECK(fabs(phi2[i] - 2.0 * phi[i]) <= 2e-2 * fabs(phi2[i]) + 1e-300); /* 0.6 % at a 0.43 rad tip */
    CHECK(fabs(phi2[i] - 2.0 * phi[i]) > 0.0);
    CHECK(v2[i] != v[i] && w2[i] != w[i]);
  }
  CHECK(fabs(w[kPoints - 1]) > 0.0 && fabs(phi[kPoints - 1]) > 0.0);

  /* the same frame on another workspace and on the model from the string: the same bits */
  {
    beamsense_workspace* ws_other = NULL;
    CHECK_EQ(beamsense_workspace_create(other, &ws_other), BEAMSENSE_OK);
    CHECK_EQ(beamsense_solve(other, ws_other, frame, kChannels, 1.0, v2, w2, phi2, kPoints, NULL), BEAMSENSE_OK);
    CHECK(memcmp(v, v2, sizeof v) == 0 && memcmp(w, w2, sizeof w) == 0 && memcmp(phi, phi2, sizeof phi) == 0);
    /* a workspace of one model with the other model */
    CHECK_EQ(beamsense_solve(model, ws_other, frame, kChannels, 1.0, v2, w2, phi2, kPoints, NULL),
             BEAMSENSE_E_MODEL_MISMATCH);
    CHECK_CONTAINS(beamsense_workspace_error(ws_other), "the workspace was made from another model");
    beamsense_workspace_destroy(ws_other);
  }

  /* outputs not wanted: NULL v, w, phi, summary (point_count is then not checked) */
  CHECK_EQ(beamsense_solve(model, ws, frame, kChannels, 1.0, NULL, NULL, NULL, 0, NULL), BEAMSENSE_OK);
  CHECK_EQ(beamsense_solve(model, ws, frame, kChannels, 1.0, NULL, w2, NULL, kPoints, NULL), BEAMSENSE_OK);
  CHECK(memcmp(w, w2, sizeof w) == 0);

  /* a non-finite reading: left out of the frame (issue 10), its code, the channel, a valid
     shape, the message naming it */
  frame2[7] = NAN;
  CHECK_EQ(beamsense_solve(model, ws, frame2, kChannels, 3.0, v, w, phi, kPoints, &s), BEAMSENSE_CHANNEL_LEFT_OUT);
  CHECK_EQ(s.status, BEAMSENSE_CHANNEL_LEFT_OUT);
  CHECK_EQ(s.bad_channel, 7);
  for (i = 0; i < kPoints; ++i) CHECK(isfinite(v[i]) && isfinite(w[i]) && isfinite(phi[i]));
  CHECK_CONTAINS(beamsense_workspace_error(ws), "beamsense_solve: channel 7 's2_sg2_axial' is NaN, Inf or beyond max_abs_strain; left out");
  /* two at different stations: no precomputed plan, the frame is NaN */
  frame2[0] = INFINITY;
  CHECK_EQ(beamsense_solve(model, ws, frame2, kChannels, 3.0, v, w, phi, kPoints, &s), BEAMSENSE_NON_FINITE_INPUT);
  CHECK_EQ(s.status, BEAMSENSE_NON_FINITE_INPUT);
  CHECK_EQ(s.bad_channel, 0);
  for (i = 0; i < kPoints; ++i) CHECK(isnan(v[i]) && isnan(w[i]) && isnan(phi[i]));
  CHECK_CONTAINS(beamsense_workspace_error(ws), "beamsense_solve: channel 0 's1_sg1_axial' is NaN or Inf; the shape is NaN");
  frame2[0] = frame[0];
  frame2[7] = frame[7];

  /* the wrong frame size */
  CHECK_EQ(beamsense_solve(model, ws, frame, kChannels - 1, 4.0, v, w, phi, kPoints, &s), BEAMSENSE_WRONG_SIZE);
  CHECK_EQ(s.status, BEAMSENSE_WRONG_SIZE);
  CHECK_EQ(s.bad_channel, -1);
  for (i = 0; i < kPoints; ++i) CHECK(isnan(v[i]) && isnan(w[i]) && isnan(phi[i]));
  CHECK_CONTAINS(beamsense_workspace_error(ws), "beamsense_solve: the frame has 24 values; the model has 25 channels");
  CHECK_EQ(beamsense_solve(model, ws, frame, 0, 4.0, v, w, phi, kPoints, &s), BEAMSENSE_WRONG_SIZE);

  /* too-small output arrays: nothing written */
  for (i = 0; i < kPoints; ++i) v[i] = w[i] = phi[i] = 42.0;
  s.status = 42;
  CHECK_EQ(beamsense_solve(model, ws, frame, kChannels, 5.0, v, w, phi, kPoints - 1, &s),
           BEAMSENSE_E_BUFFER_TOO_SMALL);
  for (i = 0; i < kPoints; ++i) CHECK(v[i] == 42.0 && w[i] == 42.0 && phi[i] == 42.0);
  CHECK_EQ(s.status, 42);
  CHECK_CONTAINS(beamsense_workspace_error(ws), "beamsense_solve: the output arrays hold 5 points; the model has 6");

  /* NULL handles and arrays */
  CHECK_EQ(beamsense_solve(model, NULL, frame, kChannels, 0.0, v, w, phi, kPoints, &s), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_EQ(beamsense_solve(NULL, ws, frame, kChannels, 0.0, v, w, phi, kPoints, &s), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_CONTAINS(beamsense_workspace_error(ws), "beamsense_solve: model is NULL");
  CHECK_EQ(beamsense_solve(model, ws, NULL, kChannels, 0.0, v, w, phi, kPoints, &s), BEAMSENSE_E_NULL_ARGUMENT);
  CHECK_CONTAINS(beamsense_workspace_error(ws), "beamsense_solve: channels is NULL");
  CHECK_EQ(s.status, 42); /* untouched by an error */

  /* after the errors, a good frame still solves */
  CHECK_EQ(beamsense_solve(model, ws, frame, kChannels, 6.0, v, w, phi, kPoints, &s), BEAMSENSE_OK);
  CHECK_EQ(s.status, BEAMSENSE_OK);

  /* the model may go before its workspaces: they keep its data */
  beamsense_model_destroy(model);
  beamsense_model_destroy(other);
  beamsense_workspace_destroy(ws);
  beamsense_workspace_destroy(ws2);
  beamsense_workspace_destroy(NULL); /* allowed */
}

int main(void) {
  test_version_and_codes();
  test_model_queries();
  test_create_errors();
  test_workspace_and_solve();
  printf("%d passed, %d failed\n", g_passed, g_failed);
  return g_failed == 0 ? 0 : 1;
}
