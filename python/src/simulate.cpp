// Bindings of simulate.hpp: the analytical tip-loaded cantilever (thesis sec. 2.3) and the
// noise of eq. 5.1, and `simulate`, which makes the same frames as `beamsense simulate`.
#include <cmath>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include "beamsense/io/config.hpp"
#include "beamsense/simulate/simulation.hpp"
#include "bindings.hpp"
#include "model_holder.hpp"

namespace beamsense::python {

namespace {
constexpr const char* kLoadForm = "expected a dict with keys Fy, Fz [N] and Mt [N m] (missing keys are 0)";
}  // namespace

TipLoad to_load(const py::handle& obj) {
  if (py::isinstance<TipLoad>(obj)) return obj.cast<TipLoad>();
  if (!py::isinstance<py::dict>(obj)) throw InputError(std::string("load: not a dict; ") + kLoadForm);
  TipLoad load;
  for (const auto& [key, value] : obj.cast<py::dict>()) {
    const std::string name = py::str(key);
    double* target = name == "Fy" ? &load.Fy : name == "Fz" ? &load.Fz : name == "Mt" ? &load.Mt : nullptr;
    if (target == nullptr) throw InputError("load: unknown key '" + name + "'; " + kLoadForm);
    try {
      *target = value.cast<double>();
    } catch (const py::cast_error&) {
      throw InputError("load: " + name + " is not a number; " + kLoadForm);
    }
    if (!std::isfinite(*target)) throw InputError("load: " + name + " is not finite; " + kLoadForm);
  }
  return load;
}

namespace {

struct Source {
  std::shared_ptr<const Config> config;
  std::vector<double> points;
};

/// The config and the truth points of simulate's first argument: a Model (its points), a
/// Config or a config path (stations, the config's output points, then `at`, as the CLI).
Source to_source(const py::handle& obj, const std::vector<double>& at) {
  Source s;
  if (py::isinstance<PyModel>(obj)) {
    const auto& model = obj.cast<const PyModel&>();
    if (!model.config) throw InputError("simulate: this Model was built from parts; pass its Config instead");
    s.config = model.config;
    s.points = model.model.points;
  } else {
    s.config = py::isinstance<Config>(obj) ? std::make_shared<const Config>(obj.cast<const Config&>())
                                           : std::make_shared<const Config>(load_config(obj.cast<std::filesystem::path>()));
    s.points = report_points(*s.config, {}, "at");
  }
  append_report_points(*s.config, at, "at:", true, s.points);
  return s;
}

py::tuple simulate(const py::object& what, const py::object& load_obj, const std::string& theory,
                   const std::string& strain_model, double noise, std::int64_t seed, std::int64_t frames,
                   const std::vector<double>& at, double noise_sigma) {
  SimulationOptions options;
  options.noise_sigma = noise_sigma;
  options.load = to_load(load_obj);
  options.theory = enum_from_name("theory", theory, kBeamTheoryNames);
  options.strain_model = enum_from_name("strain_model", strain_model, kStrainModelNames);
  options.noise = noise;
  options.seed = static_cast<std::uint64_t>(seed);
  options.frames = frames;
  const Source source = to_source(what, at);
  ConfigSimulation simulation(*source.config, options, source.points);

  const py::ssize_t n = frames, nc = std::ssize(simulation.channel_names()), np = std::ssize(source.points);
  py::array_t<double> strains({n, nc});
  double* out = strains.mutable_data();
  {
    py::gil_scoped_release release;
    for (py::ssize_t f = 0; f < n; ++f)  // the same draws, in the same order, as `beamsense simulate`
      simulation.strains(f, Eigen::Map<Eigen::VectorXd>(out + f * nc, nc));
  }
  py::array_t<double> xi(np), v(np), w(np), phi(np);
  for (py::ssize_t i = 0; i < np; ++i) {
    const TruthPoint t = simulation.truth(0, static_cast<std::size_t>(i));
    xi.mutable_at(i) = t.xi;
    v.mutable_at(i) = t.v;
    w.mutable_at(i) = t.w;
    phi.mutable_at(i) = t.phi;
  }
  py::dict truth;
  truth["xi"] = xi;
  truth["v"] = v;
  truth["w"] = w;
  truth["phi"] = phi;
  return py::make_tuple(strains, truth);
}

}  // namespace

void init_simulate(py::module_& m) {
  py::class_<TipLoad>(m, "TipLoad", "Tip forces Fy, Fz [N] along +Y, +Z and torque Mt [N m] about +xi.")
      .def(py::init([](double Fy, double Fz, double Mt) { return TipLoad{Fy, Fz, Mt}; }), py::arg("Fy") = 0.0,
           py::arg("Fz") = 0.0, py::arg("Mt") = 0.0)
      .def_readwrite("Fy", &TipLoad::Fy, "[N]")
      .def_readwrite("Fz", &TipLoad::Fz, "[N]")
      .def_readwrite("Mt", &TipLoad::Mt, "[N m]");

  py::class_<AnalyticalCantilever>(m, "AnalyticalCantilever",
                                   "Static tip-loaded uniform cantilever (thesis sec. 2.3, corrected).")
      .def(py::init([](const Config& config, const py::object& load, const std::string& theory) {
             return AnalyticalCantilever(config.beam, *config.section, require_material(config, "simulate"), to_load(load),
                                         enum_from_name("theory", theory, kBeamTheoryNames));
           }),
           py::arg("config"), py::arg("load"), py::arg("theory") = "euler-bernoulli",
           "Cantilever of a config's beam, section and material; load: dict {Fy, Fz [N], Mt [N m]} or TipLoad; "
           "theory 'euler-bernoulli' or 'timoshenko'.")
      .def(
          "truth",
          [](const AnalyticalCantilever& c, double xi) {
            const TruthPoint t = c.truth(xi);
            py::dict d;
            d["xi"] = t.xi;
            d["v"] = t.v;
            d["w"] = t.w;
            d["phi"] = t.phi;
            return d;
          },
          py::arg("xi"), "dict xi [m], v, w [m], phi [rad] at xi [m]")
      .def(
          "strains",
          [](const AnalyticalCantilever& c, const SensorLayout& layout, const std::string& strain_model) {
            Eigen::VectorXd out(layout.channel_count());
            c.strains(layout, enum_from_name("strain_model", strain_model, kStrainModelNames), out);
            return out;
          },
          py::arg("layout"), py::arg("strain_model") = "linear",
          "Strains (dimensionless) of every channel in canonical order, 1-D.");

  m.def("simulate", &simulate, py::arg("config"), py::arg("load"), py::arg("theory") = "euler-bernoulli",
        py::arg("strain_model") = "linear", py::arg("noise") = 0.0, py::arg("seed") = 1, py::arg("frames") = 1,
        py::arg("at") = std::vector<double>{}, py::arg("noise_sigma") = 0.0,
        "Strains and truth of the analytical tip-loaded cantilever (thesis sec. 2.3), the frames of "
        "`beamsense simulate` bit for bit. config: a config path, a Config or a Model (truth at the "
        "model's points); load: dict(Fy=.., Fz=.. [N], Mt=.. [N m]) or TipLoad; theory 'euler-bernoulli' "
        "| 'timoshenko'; strain_model 'linear' | 'nonlinear'; noise: amplitude a of eq. 5.1, x -> x (1 + "
        "U(-a, a)); seed: integer; frames: count; at: extra truth points [m]; noise_sigma: additive Gaussian noise [strain] after eq. 5.1's. Returns (strains, truth): "
        "strains (frames x n_channels), canonical order; truth dict xi [m], v, w [m], phi [rad] "
        "(n_points each: stations, output points, at).");
}

}  // namespace beamsense::python
