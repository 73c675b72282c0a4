// Bindings of model.hpp and solve.hpp: the Model (built from a config, or from parts), its
// matrices as read-only NumPy views, and reconstruction of one frame or of a batch.
//
// The batch call: the input (n_frames x n_channels) float64 C-contiguous array is read in
// place (any other layout or dtype is converted once, counted by _input_copies()); the
// outputs are allocated as NumPy arrays before the loop; the loop runs in C++ with one
// Workspace and the GIL released, so other Python threads run meanwhile.
#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "beamsense/io/config.hpp"
#include "beamsense/core/model.hpp"
#include "beamsense/core/solve.hpp"
#include "bindings.hpp"
#include "model_holder.hpp"

namespace beamsense::python {

namespace {

std::atomic<long> g_input_copies{0};

using InputArray = py::array_t<double, py::array::c_style | py::array::forcecast>;

/// `obj` as a C-contiguous float64 array: the array itself when it already is one (aligned,
/// native byte order: no copy), otherwise a converted copy (counted).
InputArray as_input(const py::handle& obj, const char* what) {
  if (py::array_t<double, py::array::c_style>::check_(obj) && obj.attr("flags").attr("aligned").cast<bool>())
    return py::reinterpret_borrow<InputArray>(obj);
  InputArray converted = InputArray::ensure(obj);
  if (!converted) {
    PyErr_Clear();
    throw InputError(std::string(what) + ": expected an array of numbers (strain, dimensionless)");
  }
  ++g_input_copies;
  return converted;
}

std::string channel_count_message(const Model& model, const char* what, py::ssize_t got) {
  return std::string(what) + ": " + std::to_string(got) + " channels per frame; the model has " +
         std::to_string(model.n_channels) + " (model.channel_names, canonical order)";
}

py::array_t<double> vec(const Eigen::VectorXd& v) { return py::array_t<double>(v.size(), v.data()); }

std::shared_ptr<PyModel> from_config(std::shared_ptr<const Config> config, const std::vector<double>& at,
                                     const std::optional<std::string>& kinematics) {
  if (kinematics) {
    auto changed = std::make_shared<Config>(*config);
    changed->options.kinematics = enum_from_name("kinematics", *kinematics, kKinematicsNames);
    config = changed;
  }
  return std::make_shared<PyModel>(config, build_model(*config, at));
}

py::dict reconstruct(PyModel& self, const py::object& frame, double time) {
  const Model& model = self.model;
  const InputArray values = as_input(frame, "frame");
  if (values.ndim() != 1)
    throw InputError("frame: a " + std::to_string(values.ndim()) +
                     "-D array; expected one frame, 1-D (n_channels), or use reconstruct_batch");
  if (values.shape(0) != model.n_channels) throw InputError(channel_count_message(model, "frame", values.shape(0)));
  Workspace& ws = self.ws;  // used under the GIL only
  const SolveSummary s = solve(model, ws, Eigen::Map<const Eigen::VectorXd>(values.data(), model.n_channels), time);
  py::dict out;
  out["time"] = time;
  out["xi"] = to_array(model.points);
  out["v"] = vec(ws.shape.v);
  out["w"] = vec(ws.shape.w);
  out["phi"] = vec(ws.shape.phi);
  out["dv"] = vec(ws.shape.dv);
  out["dw"] = vec(ws.shape.dw);
  out["u"] = vec(ws.shape.u);
  out["ok"] = s.ok();
  out["status"] = std::string(s.message());
  out["bad_channel"] = s.bad_channel;
  out["excluded"] = s.excluded;
  out["dropped_modes"] = s.dropped_modes;
  out["bad_channel_name"] = s.bad_channel >= 0 ? py::object(py::str(model.layout.channel_names()[s.bad_channel]))
                                               : py::object(py::none());
  out["torsion_residual"] = s.torsion_residual;
  out["axial_residual"] = s.axial_residual;
  out["curvature_residual"] = s.curvature_residual;
  out["q"] = vec(ws.q);
  out["r_v"] = vec(ws.r_v);
  out["r_w"] = vec(ws.r_w);
  out["kappa_v"] = vec(ws.kappa_v);
  out["kappa_w"] = vec(ws.kappa_w);
  out["common_strain"] = vec(ws.common_strain);
  out["phi_station"] = vec(ws.phi_station);
  out["dphi_station"] = vec(ws.dphi_station);
  out["gamma_shear"] = vec(ws.gamma_shear);
  out["coupling_change"] = s.coupling_change;
  return out;
}

py::dict reconstruct_batch(const PyModel& self, const py::object& frames, const py::object& times) {
  const Model& model = self.model;
  const InputArray input = as_input(frames, "frames");
  if (input.ndim() != 2)
    throw InputError("frames: a " + std::to_string(input.ndim()) +
                     "-D array; expected 2-D (n_frames x n_channels), e.g. frames[None, :] for one frame");
  if (input.shape(1) != model.n_channels) throw InputError(channel_count_message(model, "frames", input.shape(1)));
  const py::ssize_t n = input.shape(0), p = model.n_points(), nc = model.n_channels;
  std::optional<InputArray> time_input;
  if (!times.is_none()) {
    time_input = as_input(times, "times");
    if (time_input->ndim() != 1 || time_input->shape(0) != n)
      throw InputError("times: expected a 1-D array of " + std::to_string(n) + " times [s], one per frame");
  }

  py::array_t<double> time({n}), v({n, p}), w({n, p}), phi({n, p}), dv({n, p}), dw({n, p}), u({n, p});
  py::array_t<double> torsion_residual({n}), axial_residual({n}), curvature_residual({n});
  py::array_t<std::int8_t> status({n});
  py::array_t<std::int32_t> bad_channel({n}), excluded({n});
  double* const t_out = time.mutable_data();
  double* const shape_out[6] = {v.mutable_data(),  w.mutable_data(),  phi.mutable_data(),
                                dv.mutable_data(), dw.mutable_data(), u.mutable_data()};
  double* const tr = torsion_residual.mutable_data();
  double* const ar = axial_residual.mutable_data();
  double* const cr = curvature_residual.mutable_data();
  std::int8_t* const st = status.mutable_data();
  std::int32_t* const bad = bad_channel.mutable_data();
  std::int32_t* const ex = excluded.mutable_data();
  const double* const in = input.data();
  const double* const t_in = time_input ? time_input->data() : nullptr;
  py::ssize_t flagged = 0;
  {
    py::gil_scoped_release release;
    Workspace ws(model);
    const Eigen::VectorXd* const fields[6] = {&ws.shape.v, &ws.shape.w, &ws.shape.phi,
                                              &ws.shape.dv, &ws.shape.dw, &ws.shape.u};
    for (py::ssize_t i = 0; i < n; ++i) {
      const double t = t_in ? t_in[i] : static_cast<double>(i);
      const SolveSummary s = solve(model, ws, Eigen::Map<const Eigen::VectorXd>(in + i * nc, nc), t);
      t_out[i] = t;
      for (int f = 0; f < 6; ++f) Eigen::Map<Eigen::VectorXd>(shape_out[f] + i * p, p) = *fields[f];
      tr[i] = s.torsion_residual;
      ar[i] = s.axial_residual;
      cr[i] = s.curvature_residual;
      st[i] = static_cast<std::int8_t>(s.status);
      bad[i] = s.bad_channel;
      ex[i] = s.excluded;
      flagged += !s.ok() || s.bad_channel >= 0;  // NaN, or solved without a failed reading
    }
  }
  py::dict out;
  out["time"] = time;
  out["xi"] = to_array(model.points);
  out["v"] = v;
  out["w"] = w;
  out["phi"] = phi;
  out["dv"] = dv;
  out["dw"] = dw;
  out["u"] = u;
  out["status"] = status;
  out["bad_channel"] = bad_channel;
  out["excluded"] = excluded;
  out["torsion_residual"] = torsion_residual;
  out["axial_residual"] = axial_residual;
  out["curvature_residual"] = curvature_residual;
  out["n_flagged"] = flagged;
  return out;
}

/// The C++ loop alone, for the benchmark: solves every frame with one Workspace, keeping
/// v, w, phi of each frame in a preallocated buffer, timed with steady_clock (GIL released).
double time_cpp_loop(const PyModel& self, const py::object& frames) {
  const Model& model = self.model;
  const InputArray input = as_input(frames, "frames");
  if (input.ndim() != 2 || input.shape(1) != model.n_channels)
    throw InputError(channel_count_message(model, "frames", input.ndim() == 2 ? input.shape(1) : 0));
  const py::ssize_t n = input.shape(0), nc = model.n_channels;
  const double* in = input.data();
  py::gil_scoped_release release;
  Workspace ws(model);
  Eigen::MatrixXd kept(3 * model.n_points(), n);
  const auto t0 = std::chrono::steady_clock::now();
  for (py::ssize_t i = 0; i < n; ++i) {
    solve(model, ws, Eigen::Map<const Eigen::VectorXd>(in + i * nc, nc), static_cast<double>(i));
    kept.col(i) << ws.shape.v, ws.shape.w, ws.shape.phi;
  }
  const auto t1 = std::chrono::steady_clock::now();
  return std::chrono::duration<double>(t1 - t0).count();
}

template <class Getter>
auto view(Getter getter) {
  return [getter](const PyModel& m) -> const auto& { return getter(m.model); };
}

}  // namespace

void init_model(py::module_& m) {
  py::enum_<SolveStatus>(m, "SolveStatus", "Per-frame status (the `status` codes of reconstruct_batch).")
      .value("ok", SolveStatus::ok)
      .value("non_finite_input", SolveStatus::non_finite_input, "a reading was NaN or Inf: shape set to NaN")
      .value("implausible_input", SolveStatus::implausible_input, "a finite reading beyond max_abs_strain: shape set to NaN")
      .value("wrong_size", SolveStatus::wrong_size);

  py::class_<Conditioning>(m, "Conditioning",
                           "Condition numbers of the pseudo-inverses (largest / smallest kept singular value).")
      .def_readonly("torsion", &Conditioning::torsion, "of A_t (0 without torsion modes)")
      .def_readonly("station", &Conditioning::station, "of each station's axial matrix D_s")
      .def_readonly("chordwise", &Conditioning::chordwise, "of N_v")
      .def_readonly("flapwise", &Conditioning::flapwise, "of N_w")
      .def_readonly("torsion_rank", &Conditioning::torsion_rank)
      .def_readonly("chordwise_rank", &Conditioning::chordwise_rank)
      .def_readonly("flapwise_rank", &Conditioning::flapwise_rank)
      .def_readonly("tip_growth_v", &Conditioning::tip_growth_v,
                    "how much more a reading error moves v at the tip than at the last station")
      .def_readonly("tip_growth_w", &Conditioning::tip_growth_w, "the same for w")
      .def_readonly("tip_growth_phi", &Conditioning::tip_growth_phi, "the same for phi");

  constexpr auto ref = py::return_value_policy::reference_internal;
  py::class_<PyModel, std::shared_ptr<PyModel>> model(
      m, "Model",
      "The constant reconstruction model (shape functions at the points, pseudo-inverses). Matrix "
      "properties are read-only NumPy views into the model.");
  model
      .def(py::init([](const Config& config, std::vector<double> at, std::optional<std::string> kinematics) {
             return from_config(std::make_shared<const Config>(config), at, kinematics);
           }),
           py::arg("config"), py::arg("at") = std::vector<double>{}, py::arg("kinematics") = py::none(),
           "Model of a Config; `at`: extra span positions [m] reported after the stations and the config's "
           "output points; `kinematics`: 'small-slope' or 'exact' (default: the config's).")
      .def_static(
          "from_config",
          [](const std::filesystem::path& path, std::vector<double> at, std::optional<std::string> kinematics) {
            return from_config(std::make_shared<const Config>(load_config(path)), at, kinematics);
          },
          py::arg("path"), py::arg("at") = std::vector<double>{}, py::arg("kinematics") = py::none(),
          "Model of a YAML config file (docs/config.md). Raises ConfigError / ModelError.")
      .def_static(
          "build",
          [](Beam beam, SensorLayout layout, const ModeSets& modes, ModelOptions options) {
            return std::make_shared<PyModel>(nullptr, build_model(std::move(beam), std::move(layout), modes,
                                                                  std::move(options)));
          },
          py::arg("beam"), py::arg("layout"), py::arg("modes"), py::arg("options") = ModelOptions(),
          "Model from parts (no config: simulate needs one). Raises ModelError for a layout that cannot "
          "determine the modes.")
      .def_property_readonly("config", [](const PyModel& p) { return std::const_pointer_cast<Config>(p.config); },
                             "the Config it was built from, or None")
      .def_property_readonly("channel_names", [](const PyModel& p) { return p.model.layout.channel_names(); },
                             "canonical channel order of a frame")
      .def_property_readonly("points", [](const PyModel& p) { return to_array(p.model.points); },
                             "[m] span positions of the shape outputs: stations, then output points (1-D)")
      .def_property_readonly("n_channels", [](const PyModel& p) { return p.model.n_channels; })
      .def_property_readonly("n_stations", [](const PyModel& p) { return p.model.n_stations; })
      .def_property_readonly("n_points", [](const PyModel& p) { return p.model.n_points(); })
      .def_property_readonly("n_chordwise", [](const PyModel& p) { return p.model.n_chordwise; })
      .def_property_readonly("n_flapwise", [](const PyModel& p) { return p.model.n_flapwise; })
      .def_property_readonly("n_torsion", [](const PyModel& p) { return p.model.n_torsion; })
      .def_property_readonly("beam", [](const PyModel& p) { return p.model.beam; })
      .def_property_readonly("layout", [](const PyModel& p) { return p.model.layout; })
      .def_property_readonly("modes", [](const PyModel& p) { return p.model.modes; }, "ModeSets")
      .def_property_readonly("options", [](const PyModel& p) { return p.model.options; })
      .def_property_readonly("conditioning", [](const PyModel& p) { return p.model.conditioning; })
      .def_property_readonly("notes", [](const PyModel& p) { return p.model.notes; })
      .def_property_readonly("shear_channel", [](const PyModel& p) { return p.model.shear_channel; },
                             "channel index of each row of At")
      .def_property_readonly("axial_channel", [](const PyModel& p) { return p.model.axial_channel; },
                             "per station: channel indices of its axial readings")
      .def_property_readonly("At", view([](const Model& x) -> const auto& { return x.At; }), ref,
                             "(shear rows x n_torsion) g_k n_phi'(xi_s) [1/m x m] (eq. 2.11)")
      .def_property_readonly("At_pinv", view([](const Model& x) -> const auto& { return x.At_pinv; }), ref,
                             "(n_torsion x shear rows) pseudo-inverse of At (eq. 2.20)")
      .def_property_readonly("Nv", view([](const Model& x) -> const auto& { return x.Nv; }), ref,
                             "(stations x chordwise modes) n_v'' at the stations [1/m^2]")
      .def_property_readonly("Nw", view([](const Model& x) -> const auto& { return x.Nw; }), ref,
                             "(stations x flapwise modes) n_w'' at the stations [1/m^2]")
      .def_property_readonly("Nv_pinv", view([](const Model& x) -> const auto& { return x.Nv_pinv; }), ref,
                             "(chordwise modes x stations) pseudo-inverse of Nv (eq. 2.16)")
      .def_property_readonly("Nw_pinv", view([](const Model& x) -> const auto& { return x.Nw_pinv; }), ref,
                             "(flapwise modes x stations) pseudo-inverse of Nw")
      .def_property_readonly(
          "D", [](const PyModel& p) { return std::vector<Eigen::MatrixXd>(p.model.D.begin(), p.model.D.end()); },
          "per station: D_s = [1, -eta_k, -zeta_k] (m_s x 3), a list of arrays")
      .def_property_readonly(
          "D_pinv",
          [](const PyModel& p) {
            return std::vector<Eigen::MatrixXd>(p.model.D_pinv.begin(), p.model.D_pinv.end());
          },
          "per station: pseudo-inverse (3 x m_s) of D_s, giving [c0, a_eta, a_zeta]")
      .def_property_readonly(
          "radius2",
          [](const PyModel& p) {
            return std::vector<Eigen::VectorXd>(p.model.radius2.begin(), p.model.radius2.end());
          },
          "per station: R_k^2 = eta_k^2 + zeta_k^2 [m^2] of each axial sensor")
      .def_property_readonly("theta_station", view([](const Model& x) -> const auto& { return x.theta_station; }),
                             ref, "[rad] built-in twist at the stations")
      .def_property_readonly("torsion_station",
                             view([](const Model& x) -> const auto& { return x.torsion_station; }), ref,
                             "(stations x n_torsion) n_phi at the stations")
      .def_property_readonly("dtorsion_station",
                             view([](const Model& x) -> const auto& { return x.dtorsion_station; }), ref,
                             "(stations x n_torsion) n_phi' at the stations [1/m]")
      .def_property_readonly("shear_coupled", [](const PyModel& p) { return p.model.shear_coupled; },
                             "True when the solve runs the transverse-shear passes (docs/method.md)")
      .def_property_readonly("Nv3", view([](const Model& x) -> const auto& { return x.Nv3; }), ref,
                             "(stations x chordwise modes) n_v''' at the stations [1/m^3] (empty uncoupled)")
      .def_property_readonly("Nw3", view([](const Model& x) -> const auto& { return x.Nw3; }), ref,
                             "(stations x flapwise modes) n_w''' at the stations [1/m^3] (empty uncoupled)")
      .def_property_readonly("Qv", view([](const Model& x) -> const auto& { return x.Qv; }), ref,
                             "(stations x stations) v''' at the stations from the station curvatures kappa_v "
                             "(the fit of options.shear_force_modes modes)")
      .def_property_readonly("Qw", view([](const Model& x) -> const auto& { return x.Qw; }), ref,
                             "(stations x stations) the same for w'''")
      .def_property_readonly("shear_p", view([](const Model& x) -> const auto& { return x.shear_p; }), ref,
                             "(shear rows x 2) p = -EI h: gamma_V = p . R_b^T kappa' + omega q . R_b^T kappa")
      .def_property_readonly("shear_q", view([](const Model& x) -> const auto& { return x.shear_q; }), ref,
                             "(shear rows x 2) q = -(J EI - EI J) h")
      .def_property_readonly("shear_row_station", [](const PyModel& p) { return p.model.shear_row_station; },
                             "station index of each row of At")
      .def_property_readonly("dtheta_station", view([](const Model& x) -> const auto& { return x.dtheta_station; }),
                             ref, "[rad/m] built-in twist rate at the stations")
      .def_property_readonly("out_v", view([](const Model& x) -> const auto& { return x.out_v; }), ref,
                             "(points x chordwise modes) n_v at the points")
      .def_property_readonly("out_dv", view([](const Model& x) -> const auto& { return x.out_dv; }), ref,
                             "(points x chordwise modes) n_v' at the points [1/m]")
      .def_property_readonly("out_w", view([](const Model& x) -> const auto& { return x.out_w; }), ref,
                             "(points x flapwise modes) n_w at the points")
      .def_property_readonly("out_dw", view([](const Model& x) -> const auto& { return x.out_dw; }), ref,
                             "(points x flapwise modes) n_w' at the points [1/m]")
      .def_property_readonly("out_phi", view([](const Model& x) -> const auto& { return x.out_phi; }), ref,
                             "(points x torsion modes) n_phi at the points")
      .def("reconstruct", &reconstruct, py::arg("frame"), py::arg("time") = 0.0,
           "Reconstructs one frame: `frame` 1-D (n_channels) strains in canonical order (dimensionless). "
           "Returns a dict: time [s]; xi [m] (n_points); v, w [m], phi [rad], dv, dw (slopes), u [m] "
           "(n_points each); ok, status (message), bad_channel (index or -1), bad_channel_name; the "
           "residuals torsion_residual, axial_residual (strain), curvature_residual [1/m]; and the "
           "intermediate q, r_v, r_w (modal coordinates), kappa_v, kappa_w [1/m], common_strain, "
           "phi_station [rad], dphi_station [rad/m]; gamma_shear (the transverse-shear part of each shear row, "
           "docs/method.md) and coupling_change; excluded (channels left out), dropped_modes. A NaN, Inf "
           "or implausible reading is left out when the model has a plan without it (one channel, one "
           "rosette, one station: ok=True, bad_channel names it); otherwise ok=False and NaN shapes.")
      .def("reconstruct_batch", &reconstruct_batch, py::arg("frames"), py::arg("times") = py::none(),
           "Reconstructs every row of `frames` (n_frames x n_channels, strains in canonical order). A "
           "C-contiguous float64 array is read in place; anything else is converted once. Runs in C++ "
           "with the GIL released. `times` (n_frames) [s], default the frame index. Returns a dict of "
           "arrays: time (n_frames); xi (n_points); v, w [m], phi [rad], dv, dw, u [m] (n_frames x "
           "n_points); status (int8 SolveStatus codes), bad_channel (int32, -1 when none), excluded "
           "(int32, channels left out), torsion_residual, axial_residual, curvature_residual (n_frames); "
           "and n_flagged (int: frames NaN or solved without a failed reading).")
      .def("_time_cpp_loop", &time_cpp_loop, py::arg("frames"),
           "Benchmark helper: seconds taken by the bare C++ solve loop over `frames` (no output arrays).")
      .def("__repr__", [](const PyModel& p) {
        return "<beamsense.Model: " + std::to_string(p.model.n_stations) + " stations, " +
               std::to_string(p.model.n_channels) + " channels, modes " + std::to_string(p.model.n_chordwise) +
               "/" + std::to_string(p.model.n_flapwise) + "/" + std::to_string(p.model.n_torsion) + ", " +
               std::to_string(p.model.n_points()) + " points>";
      });

  m.def("_input_copies", [] { return g_input_copies.load(); },
        "Debug counter: how many frame inputs had to be converted (copied) because they were not "
        "C-contiguous, aligned float64 arrays.");
}

}  // namespace beamsense::python
