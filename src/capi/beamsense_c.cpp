// The C API (include/beamsense/beamsense.h) over the C++ library: opaque handles around
// Model and Workspace, status codes for exceptions, messages in fixed buffers owned by the
// handles. This is the only file of the C library that includes the library's C++ headers.
//
// Rules kept by every function here: no exception leaves (each body is inside try/catch
// or cannot throw); messages are written into fixed char arrays (no allocation on an error
// path either); beamsense_solve allocates nothing and takes no lock (the workspace's
// message needs none: a workspace is used by one thread at a time).
#include "beamsense/beamsense.h"

#include <algorithm>
#include <cassert>
#include <cstdint>
#include <cstring>
#include <exception>
#include <memory>
#include <mutex>
#include <new>
#include <string>
#include <vector>

#include <Eigen/Core>

#include "beamsense/io/config.hpp"
#include "beamsense/core/error.hpp"
#include "beamsense/core/solve.hpp"

#ifndef BEAMSENSE_VERSION
#error "BEAMSENSE_VERSION must be defined (src/capi/CMakeLists.txt)"
#endif

namespace {

constexpr std::size_t kMessageSize = 1024;

/// Appends text and integers to a fixed buffer, truncating; always NUL-terminated.
/// No allocation, no locale, no exception (what snprintf does not promise).
class MessageWriter {
 public:
  MessageWriter(char* buffer, std::size_t size) noexcept : buffer_(buffer), size_(size) {
    if (size_ > 0) buffer_[0] = '\0';
  }
  MessageWriter& operator<<(const char* text) noexcept {
    if (text == nullptr) text = "(null)";
    for (; *text != '\0'; ++text) put(*text);
    return *this;
  }
  MessageWriter& operator<<(std::size_t value) noexcept {
    char digits[24];
    int n = 0;
    do {
      digits[n++] = static_cast<char>('0' + value % 10);
      value /= 10;
    } while (value != 0);
    while (n > 0) put(digits[--n]);
    return *this;
  }

 private:
  void put(char c) noexcept {
    if (buffer_ == nullptr || size_ == 0 || length_ + 1 >= size_) return;
    buffer_[length_++] = c;
    buffer_[length_] = '\0';
  }
  char* buffer_;
  std::size_t size_;
  std::size_t length_ = 0;
};

/// Copies text into buffer[0 .. size-1], truncated and NUL-terminated; returns strlen(text).
std::size_t copy_text(char* buffer, std::size_t size, const char* text) noexcept {
  const std::size_t length = std::strlen(text);
  if (buffer != nullptr && size > 0) {
    const std::size_t n = std::min(length, size - 1);
    std::memcpy(buffer, text, n);
    buffer[n] = '\0';
  }
  return length;
}

}  // namespace

struct beamsense_model {
  std::shared_ptr<const beamsense::Model> model;
  std::vector<std::string> channel_names;  ///< canonical order, kept so that no query allocates
  mutable std::mutex mutex;                ///< guards message: a model is shared between threads
  mutable char message[kMessageSize] = {};
};

struct beamsense_workspace {
  explicit beamsense_workspace(std::shared_ptr<const beamsense::Model> m) : model(std::move(m)), ws(*model) {}
  std::shared_ptr<const beamsense::Model> model;  ///< keeps the model alive after beamsense_model_destroy
  beamsense::Workspace ws;
  char message[kMessageSize] = {};
};

namespace {

/// Writes a model's message under its lock: `fill` is called with a MessageWriter.
template <class Fill>
int model_fail(const beamsense_model* model, int status, Fill&& fill) noexcept {
  const std::lock_guard<std::mutex> lock(model->mutex);
  MessageWriter out(model->message, kMessageSize);
  fill(out);
  return status;
}

template <class Fill>
int workspace_fail(beamsense_workspace* ws, int status, Fill&& fill) noexcept {
  MessageWriter out(ws->message, kMessageSize);
  fill(out);
  return status;
}

/// Runs `body` (which may throw) and turns any exception into a status code and a message
/// written by `report(status, text)`.
template <class Body, class Report>
int guarded(Body&& body, Report&& report) noexcept {
  try {
    return body();
  } catch (const beamsense::ConfigError& e) {
    return report(BEAMSENSE_E_CONFIG, "", e.what());
  } catch (const beamsense::ModelError& e) {
    return report(BEAMSENSE_E_MODEL, "", e.what());
  } catch (const beamsense::InputError& e) {
    return report(BEAMSENSE_E_INPUT, "", e.what());
  } catch (const std::bad_alloc&) {
    return report(BEAMSENSE_E_OUT_OF_MEMORY, "out of memory", "");
  } catch (const std::exception& e) {
    return report(BEAMSENSE_E_INTERNAL, "internal error (a bug in beamsense): ", e.what());
  } catch (...) {
    return report(BEAMSENSE_E_INTERNAL, "internal error (a bug in beamsense): unknown exception", "");
  }
}

/// Builds a model handle from a config; errors go to the caller's buffer.
template <class LoadConfig>
int create_model(LoadConfig&& load, beamsense_model** out, char* error, std::size_t error_size) noexcept {
  const MessageWriter clear(error, error_size);  // "" unless something fails
  (void)clear;
  const auto report = [&](int status, const char* prefix, const char* what) noexcept {
    MessageWriter(error, error_size) << prefix << what;
    return status;
  };
  return guarded(
      [&] {
        const beamsense::Config config = load();
        auto handle = std::make_unique<beamsense_model>();
        handle->model = std::make_shared<const beamsense::Model>(beamsense::build_model(config));
        handle->channel_names = handle->model->layout.channel_names();
        *out = handle.release();
        return BEAMSENSE_OK;
      },
      report);
}

int version_part(const char*& text) noexcept {
  int value = 0;
  while (*text >= '0' && *text <= '9') value = value * 10 + (*text++ - '0');
  if (*text == '.') ++text;
  return value;
}

}  // namespace

extern "C" {

const char* beamsense_version(void) { return BEAMSENSE_VERSION; }

int beamsense_version_number(void) {
  const char* text = BEAMSENSE_VERSION;
  const int major = version_part(text);
  const int minor = version_part(text);
  const int patch = version_part(text);
  return major * 10000 + minor * 100 + patch;
}

const char* beamsense_status_string(int status) {
  switch (status) {
    case BEAMSENSE_OK: return "ok";
    case BEAMSENSE_NON_FINITE_INPUT: return "a reading is NaN or Inf: the shape is NaN";
    case BEAMSENSE_IMPLAUSIBLE_INPUT: return "a reading is beyond the plausible strain (max_abs_strain): the shape is NaN";
    case BEAMSENSE_CHANNEL_LEFT_OUT: return "a failed reading was left out of the frame: the shape is valid";
    case BEAMSENSE_WRONG_SIZE: return "the frame does not have the model's channel count: the shape is NaN";
    case BEAMSENSE_E_NULL_ARGUMENT: return "a required argument is NULL";
    case BEAMSENSE_E_BUFFER_TOO_SMALL: return "an output buffer is too small";
    case BEAMSENSE_E_INDEX: return "an index is out of range";
    case BEAMSENSE_E_MODEL_MISMATCH: return "the workspace was made from another model";
    case BEAMSENSE_E_CONFIG: return "invalid configuration";
    case BEAMSENSE_E_MODEL: return "the sensor layout cannot determine the requested modes";
    case BEAMSENSE_E_INPUT: return "invalid input";
    case BEAMSENSE_E_OUT_OF_MEMORY: return "out of memory";
    case BEAMSENSE_E_INTERNAL: return "internal error (a bug in beamsense)";
    default: return "unknown status code";
  }
}

// ---- model --------------------------------------------------------------------------

int beamsense_model_create_from_file(const char* path, beamsense_model** model, char* error, size_t error_size) {
  if (model != nullptr) *model = nullptr;
  if (path == nullptr || model == nullptr) {
    MessageWriter(error, error_size) << "beamsense_model_create_from_file: " << (path == nullptr ? "path" : "model")
                                     << " is NULL";
    return BEAMSENSE_E_NULL_ARGUMENT;
  }
  return create_model([&] { return beamsense::load_config(path); }, model, error, error_size);
}

int beamsense_model_create_from_string(const char* yaml, beamsense_model** model, char* error, size_t error_size) {
  if (model != nullptr) *model = nullptr;
  if (yaml == nullptr || model == nullptr) {
    MessageWriter(error, error_size) << "beamsense_model_create_from_string: " << (yaml == nullptr ? "yaml" : "model")
                                     << " is NULL";
    return BEAMSENSE_E_NULL_ARGUMENT;
  }
  return create_model([&] { return beamsense::parse_config(yaml); }, model, error, error_size);
}

void beamsense_model_destroy(beamsense_model* model) { delete model; }

size_t beamsense_model_error(const beamsense_model* model, char* buffer, size_t size) {
  if (model == nullptr) return copy_text(buffer, size, "model is NULL");
  const std::lock_guard<std::mutex> lock(model->mutex);
  return copy_text(buffer, size, model->message);
}

int beamsense_model_channel_count(const beamsense_model* model, size_t* count) {
  if (model == nullptr) return BEAMSENSE_E_NULL_ARGUMENT;
  if (count == nullptr)
    return model_fail(model, BEAMSENSE_E_NULL_ARGUMENT,
                      [](MessageWriter& m) { m << "beamsense_model_channel_count: count is NULL"; });
  *count = model->channel_names.size();
  return BEAMSENSE_OK;
}

int beamsense_model_channel_name(const beamsense_model* model, size_t index, char* buffer, size_t size) {
  if (model == nullptr) return BEAMSENSE_E_NULL_ARGUMENT;
  if (buffer == nullptr)
    return model_fail(model, BEAMSENSE_E_NULL_ARGUMENT,
                      [](MessageWriter& m) { m << "beamsense_model_channel_name: buffer is NULL"; });
  const std::size_t n = model->channel_names.size();
  if (index >= n) {
    if (size > 0) buffer[0] = '\0';
    return model_fail(model, BEAMSENSE_E_INDEX, [&](MessageWriter& m) {
      m << "beamsense_model_channel_name: channel index " << index << " is out of range; the model has " << n
        << " channels (0 .. " << (n - 1) << ")";
    });
  }
  const std::string& name = model->channel_names[index];
  if (copy_text(buffer, size, name.c_str()) + 1 > size)
    return model_fail(model, BEAMSENSE_E_BUFFER_TOO_SMALL, [&](MessageWriter& m) {
      m << "beamsense_model_channel_name: channel " << index << " '" << name.c_str() << "' needs " << name.size() + 1
        << " bytes with its NUL; the buffer has " << size;
    });
  return BEAMSENSE_OK;
}

int beamsense_model_point_count(const beamsense_model* model, size_t* count) {
  if (model == nullptr) return BEAMSENSE_E_NULL_ARGUMENT;
  if (count == nullptr)
    return model_fail(model, BEAMSENSE_E_NULL_ARGUMENT,
                      [](MessageWriter& m) { m << "beamsense_model_point_count: count is NULL"; });
  *count = model->model->points.size();
  return BEAMSENSE_OK;
}

int beamsense_model_points(const beamsense_model* model, double* xi, size_t size) {
  if (model == nullptr) return BEAMSENSE_E_NULL_ARGUMENT;
  if (xi == nullptr)
    return model_fail(model, BEAMSENSE_E_NULL_ARGUMENT,
                      [](MessageWriter& m) { m << "beamsense_model_points: xi is NULL"; });
  const std::vector<double>& points = model->model->points;
  if (size < points.size())
    return model_fail(model, BEAMSENSE_E_BUFFER_TOO_SMALL, [&](MessageWriter& m) {
      m << "beamsense_model_points: the buffer holds " << size << " values; the model has " << points.size()
        << " points";
    });
  std::copy(points.begin(), points.end(), xi);
  return BEAMSENSE_OK;
}

// ---- workspace ----------------------------------------------------------------------

int beamsense_workspace_create(const beamsense_model* model, beamsense_workspace** workspace) {
  if (workspace != nullptr) *workspace = nullptr;
  if (model == nullptr) return BEAMSENSE_E_NULL_ARGUMENT;
  if (workspace == nullptr)
    return model_fail(model, BEAMSENSE_E_NULL_ARGUMENT,
                      [](MessageWriter& m) { m << "beamsense_workspace_create: workspace is NULL"; });
  const auto report = [&](int status, const char* prefix, const char* what) noexcept {
    return model_fail(model, status, [&](MessageWriter& m) { m << "beamsense_workspace_create: " << prefix << what; });
  };
  return guarded(
      [&] {
        *workspace = new beamsense_workspace(model->model);
        return BEAMSENSE_OK;
      },
      report);
}

void beamsense_workspace_destroy(beamsense_workspace* workspace) { delete workspace; }

const char* beamsense_workspace_error(const beamsense_workspace* workspace) {
  return workspace == nullptr ? "workspace is NULL" : workspace->message;
}

// ---- solve --------------------------------------------------------------------------

int beamsense_solve(const beamsense_model* model, beamsense_workspace* workspace, const double* channels,
                    size_t channel_count, double time, double* v, double* w, double* phi, size_t point_count,
                    beamsense_summary* summary) {
  if (workspace == nullptr) return BEAMSENSE_E_NULL_ARGUMENT;
  if (model == nullptr || channels == nullptr)
    return workspace_fail(workspace, BEAMSENSE_E_NULL_ARGUMENT, [&](MessageWriter& m) {
      m << "beamsense_solve: " << (model == nullptr ? "model" : "channels") << " is NULL";
    });
  const beamsense::Model& m = *model->model;
  if (workspace->model.get() != &m)
    return workspace_fail(workspace, BEAMSENSE_E_MODEL_MISMATCH, [](MessageWriter& out) {
      out << "beamsense_solve: the workspace was made from another model; create one with "
             "beamsense_workspace_create(model, ...)";
    });
  const std::size_t n_points = m.points.size();
  if ((v != nullptr || w != nullptr || phi != nullptr) && point_count < n_points)
    return workspace_fail(workspace, BEAMSENSE_E_BUFFER_TOO_SMALL, [&](MessageWriter& out) {
      out << "beamsense_solve: the output arrays hold " << point_count << " points; the model has " << n_points;
    });

  // A Map binds to the Ref<const VectorXd> parameter without a copy (a copy would be a heap
  // allocation outside the solve's own no-malloc bracket: asserted, and the test build keeps
  // asserts on). A size that does not fit an Eigen::Index cannot be the model's either: the
  // solve reports wrong_size.
  const auto size = static_cast<Eigen::Index>(std::min<std::size_t>(channel_count, PTRDIFF_MAX));
  const Eigen::Ref<const Eigen::VectorXd> frame(Eigen::Map<const Eigen::VectorXd>(channels, size));
  assert(frame.data() == channels);
  const beamsense::SolveSummary s = beamsense::solve(m, workspace->ws, frame, time);

  // Eigen's vectorised copy into the caller's arrays (std::copy_n becomes three calls of
  // libc's memmove through the PLT, a few percent of a small-slope frame).
  const beamsense::Shape& shape = workspace->ws.shape;
  const auto points = static_cast<Eigen::Index>(n_points);
  if (v != nullptr) Eigen::Map<Eigen::VectorXd>(v, points) = shape.v;
  if (w != nullptr) Eigen::Map<Eigen::VectorXd>(w, points) = shape.w;
  if (phi != nullptr) Eigen::Map<Eigen::VectorXd>(phi, points) = shape.phi;

  int status = BEAMSENSE_OK;
  switch (s.status) {
    case beamsense::SolveStatus::ok: status = s.bad_channel >= 0 ? BEAMSENSE_CHANNEL_LEFT_OUT : BEAMSENSE_OK; break;
    case beamsense::SolveStatus::non_finite_input: status = BEAMSENSE_NON_FINITE_INPUT; break;
    case beamsense::SolveStatus::wrong_size: status = BEAMSENSE_WRONG_SIZE; break;
    case beamsense::SolveStatus::implausible_input: status = BEAMSENSE_IMPLAUSIBLE_INPUT; break;
  }
  if (summary != nullptr) {
    summary->status = status;
    summary->bad_channel = s.bad_channel;
    summary->torsion_residual = s.torsion_residual;
    summary->axial_residual = s.axial_residual;
    summary->curvature_residual = s.curvature_residual;
  }
  if (status == BEAMSENSE_NON_FINITE_INPUT || status == BEAMSENSE_IMPLAUSIBLE_INPUT) {
    const auto bad = static_cast<std::size_t>(s.bad_channel);
    workspace_fail(workspace, status, [&](MessageWriter& out) {
      out << "beamsense_solve: channel " << bad << " '"
          << (bad < model->channel_names.size() ? model->channel_names[bad].c_str() : "?")
          << (status == BEAMSENSE_NON_FINITE_INPUT ? "' is NaN or Inf" : "' is beyond max_abs_strain")
          << "; the shape is NaN";
    });
  } else if (status == BEAMSENSE_CHANNEL_LEFT_OUT) {
    const auto bad = static_cast<std::size_t>(s.bad_channel);
    workspace_fail(workspace, status, [&](MessageWriter& out) {
      out << "beamsense_solve: channel " << bad << " '"
          << (bad < model->channel_names.size() ? model->channel_names[bad].c_str() : "?")
          << "' is NaN, Inf or beyond max_abs_strain; left out of this frame (the shape is valid)";
    });
  } else if (status == BEAMSENSE_WRONG_SIZE) {
    workspace_fail(workspace, status, [&](MessageWriter& out) {
      out << "beamsense_solve: the frame has " << channel_count << " values; the model has "
          << model->channel_names.size() << " channels; the shape is NaN";
    });
  }
  return status;
}

}  // extern "C"
