/* A C99 program over the C API (include/beamsense/beamsense.h): what `beamsense reconstruct`
 * does, in C. Loads a config (default: examples/circular-beam.yaml, relative to the current
 * directory), reads a strain CSV (docs/file-formats.md: a header `time,<channel>,...`,
 * columns matched by name in any order) and writes the shape CSV `time,xi,v,w,phi`, one row
 * per frame and point (the stations, then the config's output points).
 *
 *   reconstruct_c STRAINS.csv SHAPE.csv [CONFIG.yaml]
 *
 * Exit status: 0 every frame solved; 2 bad input (config, CSV, I/O), with a message on
 * stderr; 3 some frames were flagged (non-finite readings: written as NaN, as the CLI does).
 * The output is written to SHAPE.csv.tmp and renamed over SHAPE.csv at the end.
 *
 * The pattern is the real-time one of docs/c-api.md: everything that allocates (model,
 * workspace, buffers) before the loop; in the loop only reading, beamsense_solve, writing. */
#include <ctype.h>
#include <math.h>
#include <stdio.h>
#include <stdlib.h>
#include <string.h>

#include "beamsense/beamsense.h"

#define DEFAULT_CONFIG "examples/circular-beam.yaml"

/* Reads one line (without its "\n" or "\r\n") into *line, growing it as needed.
 * Returns 0 at the end of the file, -1 when out of memory, 1 otherwise. */
static int read_line(FILE* in, char** line, size_t* capacity) {
  size_t length = 0;
  int c;
  if (*line == NULL) {
    *capacity = 4096;
    *line = (char*)malloc(*capacity);
    if (*line == NULL) return -1;
  }
  while ((c = getc(in)) != EOF && c != '\n') {
    if (length + 1 >= *capacity) {
      char* bigger = (char*)realloc(*line, *capacity * 2);
      if (bigger == NULL) return -1;
      *line = bigger;
      *capacity *= 2;
    }
    (*line)[length++] = (char)c;
  }
  if (c == EOF && length == 0) return 0;
  if (length > 0 && (*line)[length - 1] == '\r') --length;
  (*line)[length] = '\0';
  return 1;
}

/* Splits `line` in place at commas into at most `max` fields with spaces and tabs trimmed;
 * returns the number of fields (more than max if the line has more). */
static size_t split(char* line, char** fields, size_t max) {
  size_t n = 0;
  char* field = line;
  for (;;) {
    char* end = strchr(field, ',');
    char* last;
    if (end != NULL) *end = '\0';
    while (*field == ' ' || *field == '\t') ++field;
    last = field + strlen(field);
    while (last > field && (last[-1] == ' ' || last[-1] == '\t')) *--last = '\0';
    if (n < max) fields[n] = field;
    ++n;
    if (end == NULL) return n;
    field = end + 1;
  }
}

static int is_blank(const char* s) {
  for (; *s != '\0'; ++s)
    if (!isspace((unsigned char)*s)) return 0;
  return 1;
}

/* Parses a whole field as a double (strtod: decimals, exponents, nan, inf). */
static int parse_number(const char* field, double* value) {
  char* end = NULL;
  if (*field == '\0') return 0;
  *value = strtod(field, &end);
  return end != field && *end == '\0';
}

static void print_number(FILE* out, double x) {
  if (isnan(x))
    fputs("nan", out);
  else
    fprintf(out, "%.17g", x); /* reads back as the same double; inf as "inf" / "-inf" */
}

int main(int argc, char** argv) {
  const char* strains_path;
  const char* shape_path;
  const char* config_path = DEFAULT_CONFIG;
  char error[1024];
  char tmp_path[4096];
  beamsense_model* model = NULL;
  beamsense_workspace* ws = NULL;
  size_t n_channels = 0, n_points = 0, n_columns = 0, i;
  char** names = NULL;    /* the model's channel names */
  char** fields = NULL;   /* one line's fields */
  long* column_of = NULL; /* column of each channel */
  long time_column = -1;
  double *frame = NULL, *xi = NULL, *v = NULL, *w = NULL, *phi = NULL;
  char* line = NULL;
  size_t capacity = 0;
  FILE *in = NULL, *out = NULL;
  long row = 1, frames = 0, flagged = 0;
  int status = 2, got;

  if (argc < 3 || argc > 4) {
    fprintf(stderr, "usage: %s STRAINS.csv SHAPE.csv [CONFIG.yaml (default " DEFAULT_CONFIG ")]\n", argv[0]);
    return 2;
  }
  strains_path = argv[1];
  shape_path = argv[2];
  if (argc == 4) config_path = argv[3];

  /* ---- set-up: everything that allocates ---- */
  if (beamsense_model_create_from_file(config_path, &model, error, sizeof error) != BEAMSENSE_OK) {
    fprintf(stderr, "reconstruct_c: error: %s\n", error);
    return 2;
  }
  if (beamsense_workspace_create(model, &ws) != BEAMSENSE_OK || beamsense_model_channel_count(model, &n_channels) ||
      beamsense_model_point_count(model, &n_points)) {
    beamsense_model_error(model, error, sizeof error);
    fprintf(stderr, "reconstruct_c: error: %s\n", error);
    goto done;
  }
  names = (char**)calloc(n_channels, sizeof *names);
  column_of = (long*)malloc(n_channels * sizeof *column_of);
  frame = (double*)malloc(n_channels * sizeof *frame);
  xi = (double*)malloc(n_points * sizeof *xi);
  v = (double*)malloc(n_points * sizeof *v);
  w = (double*)malloc(n_points * sizeof *w);
  phi = (double*)malloc(n_points * sizeof *phi);
  if (!names || !column_of || !frame || !xi || !v || !w || !phi) {
    fprintf(stderr, "reconstruct_c: error: out of memory\n");
    goto done;
  }
  for (i = 0; i < n_channels; ++i) {
    names[i] = (char*)malloc(256);
    column_of[i] = -1;
    if (names[i] == NULL || beamsense_model_channel_name(model, i, names[i], 256) != BEAMSENSE_OK) {
      beamsense_model_error(model, error, sizeof error);
      fprintf(stderr, "reconstruct_c: error: %s\n", names[i] ? error : "out of memory");
      goto done;
    }
  }
  if (beamsense_model_points(model, xi, n_points) != BEAMSENSE_OK) goto done;

  /* ---- the header: map the columns to the channels by name ---- */
  in = fopen(strains_path, "rb");
  if (in == NULL) {
    fprintf(stderr, "reconstruct_c: error: %s: cannot open\n", strains_path);
    goto done;
  }
  got = read_line(in, &line, &capacity);
  if (got <= 0) {
    fprintf(stderr, "reconstruct_c: error: %s:1: %s\n", strains_path, got < 0 ? "out of memory" : "the file is empty");
    goto done;
  }
  {
    char* header = line;
    if ((unsigned char)header[0] == 0xEF && (unsigned char)header[1] == 0xBB && (unsigned char)header[2] == 0xBF)
      header += 3; /* UTF-8 byte-order mark */
    n_columns = 1;
    for (i = 0; header[i] != '\0'; ++i) n_columns += header[i] == ',';
    fields = (char**)malloc(n_columns * sizeof *fields);
    if (fields == NULL) goto done;
    split(header, fields, n_columns);
    for (i = 0; i < n_columns; ++i) {
      size_t c;
      int known = 0;
      if (strcmp(fields[i], "time") == 0) {
        time_column = (long)i;
        continue;
      }
      for (c = 0; c < n_channels; ++c) {
        if (strcmp(fields[i], names[c]) == 0) {
          column_of[c] = (long)i;
          known = 1;
        }
      }
      if (!known) fprintf(stderr, "reconstruct_c: warning: %s:1: column %lu '%s' is not a channel; ignored\n",
                          strains_path, (unsigned long)(i + 1), fields[i]);
    }
    if (time_column < 0) {
      fprintf(stderr, "reconstruct_c: error: %s:1: header: no 'time' column\n", strains_path);
      goto done;
    }
    for (i = 0; i < n_channels; ++i) {
      if (column_of[i] < 0) {
        fprintf(stderr, "reconstruct_c: error: %s:1: header: missing channel '%s'\n", strains_path, names[i]);
        goto done;
      }
    }
  }

  if (strlen(shape_path) + 5 > sizeof tmp_path) {
    fprintf(stderr, "reconstruct_c: error: %s: path too long\n", shape_path);
    goto done;
  }
  sprintf(tmp_path, "%s.tmp", shape_path);
  out = fopen(tmp_path, "w");
  if (out == NULL) {
    fprintf(stderr, "reconstruct_c: error: %s: cannot create\n", tmp_path);
    goto done;
  }
  fputs("time,xi,v,w,phi\n", out);

  /* ---- the loop: read a row, solve it, write its rows ---- */
  while ((got = read_line(in, &line, &capacity)) > 0) {
    double time = 0.0;
    beamsense_summary summary;
    size_t n;
    int rc;
    ++row;
    if (is_blank(line)) continue;
    n = split(line, fields, n_columns);
    if (n != n_columns) {
      fprintf(stderr, "reconstruct_c: error: %s:%ld: the row has %lu fields, the header has %lu\n", strains_path, row,
              (unsigned long)n, (unsigned long)n_columns);
      goto done;
    }
    if (!parse_number(fields[time_column], &time)) {
      fprintf(stderr, "reconstruct_c: error: %s:%ld: column %ld 'time': malformed number '%s'\n", strains_path, row,
              time_column + 1, fields[time_column]);
      goto done;
    }
    for (i = 0; i < n_channels; ++i) {
      if (!parse_number(fields[column_of[i]], &frame[i])) {
        fprintf(stderr, "reconstruct_c: error: %s:%ld: column %ld '%s': malformed number '%s'\n", strains_path, row,
                column_of[i] + 1, names[i], fields[column_of[i]]);
        goto done;
      }
    }
    ++frames;
    rc = beamsense_solve(model, ws, frame, n_channels, time, v, w, phi, n_points, &summary);
    if (rc == BEAMSENSE_NON_FINITE_INPUT || rc == BEAMSENSE_IMPLAUSIBLE_INPUT || rc == BEAMSENSE_WRONG_SIZE) {
      ++flagged;
      fprintf(stderr, "reconstruct_c: warning: %s:%ld: frame at time %g flagged: %s; written as NaN\n",
              strains_path, row, time, beamsense_workspace_error(ws));
    } else if (rc == BEAMSENSE_CHANNEL_LEFT_OUT) {
      ++flagged;
      fprintf(stderr, "reconstruct_c: warning: %s:%ld: frame at time %g flagged: %s\n", strains_path, row, time,
              beamsense_workspace_error(ws));
    } else if (rc != BEAMSENSE_OK) {
      fprintf(stderr, "reconstruct_c: error: %s\n", beamsense_workspace_error(ws));
      goto done;
    }
    for (i = 0; i < n_points; ++i) {
      print_number(out, time);
      fputc(',', out);
      print_number(out, xi[i]);
      fputc(',', out);
      print_number(out, v[i]);
      fputc(',', out);
      print_number(out, w[i]);
      fputc(',', out);
      print_number(out, phi[i]);
      fputc('\n', out);
    }
  }
  if (got < 0) {
    fprintf(stderr, "reconstruct_c: error: out of memory\n");
    goto done;
  }
  if (ferror(in)) {
    fprintf(stderr, "reconstruct_c: error: %s: read error\n", strains_path);
    goto done;
  }
  if (fclose(out) != 0) {
    out = NULL;
    fprintf(stderr, "reconstruct_c: error: %s: write error\n", tmp_path);
    goto done;
  }
  out = NULL;
  if (rename(tmp_path, shape_path) != 0) {
    fprintf(stderr, "reconstruct_c: error: cannot rename %s to %s\n", tmp_path, shape_path);
    goto done;
  }
  fprintf(stderr, "reconstruct_c: reconstructed %ld frame%s, %ld flagged\n", frames, frames == 1 ? "" : "s", flagged);
  status = flagged == 0 ? 0 : 3;

done:
  if (out != NULL) {
    fclose(out);
    remove(tmp_path);
  }
  if (in != NULL) fclose(in);
  if (names != NULL)
    for (i = 0; i < n_channels; ++i) free(names[i]);
  free(names);
  free(fields);
  free(column_of);
  free(frame);
  free(xi);
  free(v);
  free(w);
  free(phi);
  free(line);
  beamsense_workspace_destroy(ws);
  beamsense_model_destroy(model);
  return status;
}
