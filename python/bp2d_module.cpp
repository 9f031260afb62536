// SPDX-License-Identifier: MIT
// bp2d in Python, in process (pybind11): bp2d._core, imported by the package tools/python/bp2d as
// bp2d.Simulation. A case from a path or a dict, stepped from Python with the state as NumPy arrays
// on the engine's own vectors, or run whole by the command line's run object (run_case, with the
// CLI's case preparation and image stage, app/cli.h), so that the folder it writes is the CLI's.
#include <pybind11/functional.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <exception>
#include <memory>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "app/cli.h"                  // the command line's case preparation and image stage
#include "bp2d/bp2d.h"                 // the public set: the case, the specimen, a run, stepping
#include "engine/io/outputs.h"         // OutputError
#include "engine/step/loading.h"        // check_platen_travel, as the run checks it
#include "engine/setup/groups.h"       // resolve_groups, GroupLoadSpec

namespace py = pybind11;

namespace bp2d {
namespace {

// steps between looks at a pending Ctrl-C while stepping without the GIL
constexpr int64_t kSignalCheckEvery = 256;

struct Callback {
  int64_t every;
  py::function fn;
};

class PySimulation {
 public:
  PySimulation(py::object case_in, py::object seed, py::object overrides, bool force, int threads)
      : force_(force) {
    py::module_ json = py::module_::import("json");
    nlohmann::json j;
    if (py::isinstance<py::dict>(case_in)) {
      // a dict through Python's own JSON writer, then the case file's reader (its checks, its messages)
      j = parse_json_text(py::cast<std::string>(json.attr("dumps")(case_in)), "the case dict");
    } else {
      const std::string path = py::cast<std::string>(py::module_::import("os").attr("fspath")(case_in));
      j = read_json_file(path);
      source_ = path;
    }
    std::vector<std::string> sets;
    if (!seed.is_none()) sets.push_back("seed=" + py::cast<std::string>(json.attr("dumps")(seed)));
    if (py::isinstance<py::dict>(overrides)) {
      // {"loading.velocity": 0.01} or {"loading__velocity": 0.01}: --set key=value, the value as JSON
      for (auto [k, v] : py::cast<py::dict>(overrides)) {
        std::string key = py::cast<std::string>(k);
        for (size_t at; (at = key.find("__")) != std::string::npos;) key.replace(at, 2, ".");
        sets.push_back(key + "=" + py::cast<std::string>(json.attr("dumps")(v)));
      }
    } else if (!overrides.is_none()) {
      for (py::handle s : overrides) sets.push_back(py::cast<std::string>(s));  // "key=value" as --set takes them
    }
    // files the case names (an SVG, a disc list) are relative to its file's folder, a dict's to the working one
    const std::string base = source_.empty() ? std::string() : py::cast<std::string>(py::module_::import("os.path").attr("dirname")(source_));
    spec_ = case_to_run(std::move(j), sets, base, force, /*resume=*/false, threads);
  }

  // ---- stepping ----

  void step(int64_t n) {
    if (running_) throw std::runtime_error("step() inside a callback of run(): the run takes its own steps");
    if (n < 0) throw CaseError("step(n): n is the number of steps to take, 0 or more; got " + std::to_string(n));
    ensure_engine();
    py::gil_scoped_release nogil;
    for (int64_t k = 0; k < n; ++k) {
      engine_->step();
      const int64_t at = engine_->state().step;
      if (!callbacks_.empty() && due(at)) {
        py::gil_scoped_acquire gil;
        fire(at);
      }
      if ((k + 1) % kSignalCheckEvery == 0) {
        py::gil_scoped_acquire gil;
        if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // Ctrl-C: KeyboardInterrupt
      }
    }
  }

  void add_callback(int64_t every, py::function fn) {
    if (every < 1) throw CaseError("add_callback(every, fn): every is a step count, 1 or more; got " + std::to_string(every));
    callbacks_.push_back({every, std::move(fn)});
  }

  // ---- the whole run, as `bp2d CASE --out DIR` ----

  py::object run(py::object out, bool overwrite, bool quiet) {
    if (finished_) throw std::runtime_error("run(): this Simulation has run already (" + out_dir_ + "); make a new bp2d.Simulation(case)");
    if (engine_ && engine_->state().step > 0)
      throw std::runtime_error("run() runs the case from its start as the command line does, and this Simulation was stepped to step " +
                               std::to_string(engine_->state().step) + "; make a new bp2d.Simulation(case) for run()");
    RunOptions o;
    if (!out.is_none()) o.out_dir = py::cast<std::string>(py::module_::import("os").attr("fspath")(out));
    o.overwrite = overwrite;
    o.quiet = quiet;
    o.force = force_;
    o.command_line = "python: bp2d.Simulation(" + (source_.empty() ? std::string("a dict") : source_) + ").run()";
    o.draw_images = image_stage(spec_, quiet);
    std::exception_ptr callback_error;
    if (!callbacks_.empty()) {
      o.after_step = [this, &callback_error](const Model& m, const State& s, int64_t counter) {
        if (!due(counter)) return true;
        py::gil_scoped_acquire gil;
        live_model_ = &m, live_state_ = &s;
        try {
          fire(counter);
        } catch (...) {
          callback_error = std::current_exception();
        }
        live_model_ = nullptr, live_state_ = nullptr;
        return !callback_error;
      };
    }
    RunResult r;
    {
      py::gil_scoped_release nogil;
      running_ = true;
      try {
        r = run_case(spec_, o);
      } catch (...) {
        running_ = false;
        throw;
      }
      running_ = false;
    }
    finished_ = true;
    out_dir_ = output_dir(spec_, o);
    if (callback_error) std::rethrow_exception(callback_error);
    if (r.status == "interrupted" && r.stop_reason.find("signal") != std::string::npos) {
      // Ctrl-C: the run stopped cleanly (a checkpoint written: bp2d --resume continues it)
      PyErr_SetString(PyExc_KeyboardInterrupt, ("bp2d " + spec_.name + ": " + r.stop_reason + "; bp2d --resume " + out_dir_ + " continues it").c_str());
      throw py::error_already_set();
    }
    if (r.status.rfind("failed", 0) == 0) throw std::runtime_error("bp2d " + spec_.name + ": " + r.status + " (outputs in " + out_dir_ + ")");
    return py::module_::import("bp2d.readers").attr("read_run")(out_dir_);
  }

  // ---- the state ----

  // Zero-copy read-only views on the engine's vectors while stepping (their base is this object,
  // kept alive by them; the vectors are sized once at the build and never moved); copies inside a
  // run()'s callbacks, whose state ends with the run.
  template <typename T>
  py::array view(const std::vector<T>& v, py::handle self) { return view(v.data(), v.size(), self); }
  template <typename T>
  py::array view(const T* data, size_t n, py::handle self) {
    if (running_) return py::array_t<T>(static_cast<py::ssize_t>(n), data);  // a copy
    py::array_t<T> a(static_cast<py::ssize_t>(n), data, self);
    py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
    return std::move(a);
  }
  // (n, 2) from two vectors: always a copy (the engine keeps x and y apart)
  static py::array_t<double> pairs(const std::vector<double>& a, const std::vector<double>& b,
                                   const std::vector<double>* a0 = nullptr, const std::vector<double>* b0 = nullptr) {
    const py::ssize_t n = static_cast<py::ssize_t>(a.size());
    py::array_t<double> out({n, py::ssize_t{2}});
    auto w = out.mutable_unchecked<2>();
    for (py::ssize_t i = 0; i < n; ++i) {
      w(i, 0) = a[i] + (a0 ? (*a0)[i] : 0.0);
      w(i, 1) = b[i] + (b0 ? (*b0)[i] : 0.0);
    }
    return out;
  }

  const State& state() {
    if (live_state_) return *live_state_;
    ensure_engine();
    return engine_->state();
  }
  const Model& model() {
    if (live_model_) return *live_model_;
    ensure_engine();
    return engine_->model();
  }
  double dt() {
    if (running_) throw std::runtime_error("dt: not known to a callback during run() (summary.json dt_s has it)");
    ensure_engine();
    return engine_->dt();
  }
  double platen_speed() {
    if (running_) return spec_.loading.velocity;
    ensure_engine();
    return engine_->spec().loading.velocity;
  }
  void set_platen_speed(double v) {
    if (running_) throw std::runtime_error("platen_speed: a run() keeps the case's loading; set it between step() calls");
    if (!std::isfinite(v)) throw CaseError("platen_speed must be a finite speed in m/s, e.g. 0.05; got " + std::to_string(v));
    ensure_engine();
    engine_->set_platen_speed(v);
  }
  // ---- loading.groups between steps ----

  Simulation& engine() {
    if (running_) throw std::runtime_error("group(): a run() keeps the case's loading; change a group's load between step() calls");
    ensure_engine();
    return *engine_;
  }
  std::vector<int> group_particles(const std::string& name) {
    const auto it = std::find_if(spec_.groups.begin(), spec_.groups.end(), [&](const GroupSpec& g) { return g.name == name; });
    if (it == spec_.groups.end()) throw CaseError("group(\"" + name + "\"): the case has no such group; `groups` names " + group_names());
    return resolve_groups(model(), spec_)[static_cast<size_t>(it - spec_.groups.begin())];
  }
  std::string group_names() const {
    std::string out;
    for (const GroupSpec& g : spec_.groups) out += (out.empty() ? "" : ", ") + g.name;
    return out.empty() ? "none" : out;
  }
  GroupLoadSpec& group_load(const std::string& name, int* index = nullptr) {
    group_particles(name);  // a group of the case
    GroupLoadSpec* l = engine().group_load(name, index);
    if (!l) throw CaseError("group(\"" + name + "\"): loading.groups has no load on it; give it one in the case (which components are "
                            "prescribed is fixed when the specimen is built)");
    return *l;
  }
  // velocity or force: (x, y), None for a component the case leaves free; a prescribed one takes a
  // new constant value from the next step
  py::tuple group_value(const std::string& name, bool force) {
    const GroupLoadSpec& l = group_load(name);
    const double t = state().time;
    py::list out;
    for (int a = 0; a < 2; ++a) {
      const bool given = force ? l.force_given[a] : l.velocity_given[a];
      out.append(given ? py::object(py::float_((force ? l.force[a] : l.velocity[a]).at(t))) : py::object(py::none()));
    }
    return py::tuple(out);
  }
  void set_group_value(const std::string& name, bool force, py::sequence v) {
    const char* what = force ? "force" : "velocity";
    const std::string key = "group(\"" + name + "\")." + what;
    if (py::len(v) != 2) throw CaseError(key + " takes (x, y), None for a free component, e.g. (0, -0.05)");
    GroupLoadSpec& l = group_load(name);
    for (int a = 0; a < 2; ++a) {
      const bool given = force ? l.force_given[a] : l.velocity_given[a];
      const char* axis = a == 0 ? "x" : "y";
      if (v[a].is_none()) {
        if (given) throw CaseError(key + ": the " + axis + " component is prescribed by the case and stays so; give a value");
        continue;
      }
      if (!given)
        throw CaseError(key + ": the " + axis + " component is free in the case (loading.groups." + name + "." + what +
                        "); only a component the case prescribes takes a new value (None keeps it free)");
      const double x = py::cast<double>(v[a]);
      if (!std::isfinite(x)) throw CaseError(key + ": the " + axis + " component must be finite");
      TimeSeries& series = force ? l.force[a] : l.velocity[a];
      series.t = {0.0}, series.v = {x};  // a constant from here on
    }
  }
  // curve.csv's group columns of the last force pass: fx, fy [N], ux, uy [m]
  std::vector<double> group_columns(const std::string& name) {
    int k = 0;
    group_load(name, &k);
    const std::vector<double>& all = engine_->group_values();
    return {all.begin() + 4 * k, all.begin() + 4 * k + 4};
  }

  nlohmann::json case_json() const { return to_json(spec_); }
  const CaseSpec& spec() const { return spec_; }
  bool finished() const { return finished_; }

 private:
  void ensure_engine() {
    if (finished_)
      throw std::runtime_error("this Simulation has run to its end; its outputs are in " + out_dir_ +
                               " (bp2d.read_run reads them); make a new bp2d.Simulation(case) to step");
    if (engine_) return;
    if (spec_.solver.type == SolverType::static_lattice)
      throw CaseError("solver.type \"static\" has no time steps to take from Python; use run(), or solver.type \"dynamic\"");
    SimulationOptions so;
    so.force_dt = force_;
    engine_ = std::make_unique<Simulation>(build_specimen(spec_), spec_, so);
    check_platen_travel(spec_, engine_->dt());  // the run's own check (engine/run/dynamic_run.cpp)
  }
  bool due(int64_t at) const {
    for (const Callback& c : callbacks_)
      if (at % c.every == 0) return true;
    return false;
  }
  void fire(int64_t at) {
    py::object self = py::cast(this, py::return_value_policy::reference);
    for (const Callback& c : callbacks_)
      if (at % c.every == 0) c.fn(self);
  }

  CaseSpec spec_;
  bool force_ = false;
  std::string source_;                 // the case file, if one
  std::unique_ptr<Simulation> engine_;  // built at the first step or look at the state
  std::vector<Callback> callbacks_;
  bool running_ = false, finished_ = false;
  std::string out_dir_;
  const Model* live_model_ = nullptr;  // during run(): the run's, for its callbacks
  const State* live_state_ = nullptr;
};

}  // namespace
}  // namespace bp2d

PYBIND11_MODULE(_core, m) {
  using namespace bp2d;
  m.doc() = "bp2d's engine in process (tools/python/bp2d imports it as bp2d.Simulation)";
  m.attr("version") = BP2D_VERSION;
  static py::exception<CaseError> case_error(m, "CaseError", PyExc_ValueError);
  static py::exception<OutputError> output_error(m, "OutputError", PyExc_OSError);
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const CaseError& e) {
      // as the command line says it (bp2d_cli's bad_input): one line
      case_error(CaseError(e.what()).what());
    } catch (const OutputError& e) {
      output_error(CaseError(e.what()).what());
    }
  });

  struct Group {
    py::object sim;  // keeps the simulation alive
    std::string name;
    PySimulation& s() const { return sim.cast<PySimulation&>(); }
  };
  py::class_<Group>(m, "Group", "A particle group of the case's `groups` (sim.group(name)); its load of loading.groups between steps.")
      .def_property("velocity", [](const Group& g) { return g.s().group_value(g.name, false); },
                    [](const Group& g, py::sequence v) { g.s().set_group_value(g.name, false, v); },
                    "(vx, vy) [m/s] now; None for a free component. Set: a prescribed component's new constant speed from the next step.")
      .def_property("force", [](const Group& g) { return g.s().group_value(g.name, true); },
                    [](const Group& g, py::sequence v) { g.s().set_group_value(g.name, true, v); },
                    "(fx, fy) [N] on the group now (shared by its particles); None for a component with no force. Set: as velocity.")
      .def_property_readonly("particles", [](const Group& g) { return g.s().group_particles(g.name); }, "the particles' indices")
      .def_property_readonly("reaction", [](const Group& g) {
        const auto v = g.s().group_columns(g.name);
        return py::make_tuple(v[0], v[1]);
      }, "(fx, fy) [N]: the reaction of the last force pass (curve.csv's <group>_fx_N, _fy_N)")
      .def_property_readonly("displacement", [](const Group& g) {
        const auto v = g.s().group_columns(g.name);
        return py::make_tuple(v[2], v[3]);
      }, "(ux, uy) [m]: the group's mean displacement (curve.csv's <group>_ux_m, _uy_m)")
      .def_property_readonly("name", [](const Group& g) { return g.name; });

  py::class_<PySimulation>(m, "Simulation", R"(A bp2d case in process.

Simulation(case, seed=None, overrides=None, force=False, threads=0): case a path or a dict (the
case file's keys); overrides {"key.path": value} (or "key=value" strings) as --set takes them;
force as --force; threads as --threads (0: the case's solver.threads). Bad input raises
bp2d.CaseError (a ValueError) with the command line's one-line message.)")
      .def(py::init<py::object, py::object, py::object, bool, int>(), py::arg("case"), py::arg("seed") = py::none(),
           py::arg("overrides") = py::none(), py::arg("force") = false, py::arg("threads") = 0)
      .def("step", &PySimulation::step, py::arg("n") = 1,
           "Takes n time steps (the GIL released), calling the callbacks due after each.")
      .def("add_callback", &PySimulation::add_callback, py::arg("every"), py::arg("fn"),
           "fn(sim) after every step whose number is a multiple of `every`, in step() and run().")
      .def("run", &PySimulation::run, py::arg("out") = py::none(), py::arg("overwrite") = false, py::arg("quiet") = false,
           "The whole run from step 0 by the command line's run object: the folder `bp2d CASE --out DIR` writes "
           "(images too when the case asks and the renderer is built). Returns bp2d.Run(out).")
      .def_property_readonly("positions", [](PySimulation& s) {
        const Model& m = s.model();
        const State& st = s.state();
        return PySimulation::pairs(st.ux, st.uy, &m.p_x0, &m.p_y0);
      }, "(n, 2) particle centres [m]: a copy (rest centre + displacement; the engine keeps x and y apart)")
      .def_property_readonly("displacements", [](PySimulation& s) { return PySimulation::pairs(s.state().ux, s.state().uy); },
                             "(n, 2) displacements from the rest centres [m]: a copy")
      .def_property_readonly("velocities", [](PySimulation& s) { return PySimulation::pairs(s.state().vx, s.state().vy); },
                             "(n, 2) velocities [m/s] (at the half step, leapfrog): a copy")
      .def_property_readonly("ux", [](py::object self) { auto& s = self.cast<PySimulation&>(); return s.view(s.state().ux, self); },
                             "(n,) displacement x [m]: a read-only view")
      .def_property_readonly("uy", [](py::object self) { auto& s = self.cast<PySimulation&>(); return s.view(s.state().uy, self); },
                             "(n,) displacement y [m]: a read-only view")
      .def_property_readonly("vx", [](py::object self) { auto& s = self.cast<PySimulation&>(); return s.view(s.state().vx, self); },
                             "(n,) velocity x [m/s]: a read-only view")
      .def_property_readonly("vy", [](py::object self) { auto& s = self.cast<PySimulation&>(); return s.view(s.state().vy, self); },
                             "(n,) velocity y [m/s]: a read-only view")
      .def_property_readonly("rotations", [](py::object self) { auto& s = self.cast<PySimulation&>(); return s.view(s.state().theta, self); },
                             "(n,) rotation from rest [rad]: a read-only view")
      .def_property_readonly("angular_velocities", [](py::object self) { auto& s = self.cast<PySimulation&>(); return s.view(s.state().omega, self); },
                             "(n,) [rad/s]: a read-only view")
      .def_property_readonly("beam_status", [](py::object self) {
        auto& s = self.cast<PySimulation&>();
        const auto& v = s.state().beam_status;
        static_assert(sizeof(BeamStatus) == 1);
        // the enum's bytes as uint8 (0 intact, 1 broken in tension, 2 in compression, 3 prebroken)
        return s.view(reinterpret_cast<const uint8_t*>(v.data()), v.size(), self);
      }, "(nb,) uint8: 0 intact, 1 broken in tension, 2 in compression, 3 prebroken: a read-only view")
      .def_property_readonly("radii", [](py::object self) { auto& s = self.cast<PySimulation&>(); return s.view(s.model().p_radius, self); },
                             "(n,) particle radii [m]: a read-only view")
      .def_property_readonly("beams", [](PySimulation& s) {
        const Model& m = s.model();
        py::array_t<int32_t> out({static_cast<py::ssize_t>(m.nb()), py::ssize_t{2}});
        auto w = out.mutable_unchecked<2>();
        for (int b = 0; b < m.nb(); ++b) w(b, 0) = m.b_i[b], w(b, 1) = m.b_j[b];
        return out;
      }, "(nb, 2) int32: each beam's two particles: a copy")
      .def_property("platen_speed", &PySimulation::platen_speed, &PySimulation::set_platen_speed,
                    "the top platen's speed in the loading sense for the steps to come [m/s] (loading.velocity; "
                    "0 holds it, negative unloads); set between step() calls")
      .def("group", [](py::object self, const std::string& name) {
        self.cast<PySimulation&>().group_particles(name);  // refuses a name the case does not have
        return Group{self, name};
      }, py::arg("name"), "The group `name` of the case's `groups`: .velocity, .force (settable between steps), .particles, .reaction, .displacement")
      .def_property_readonly("step_count", [](PySimulation& s) { return s.state().step; }, "steps taken")
      .def_property_readonly("time", [](PySimulation& s) { return s.state().time; }, "[s]")
      .def_property_readonly("load", [](PySimulation& s) { return s.state().load; },
                             "reaction on the top platen, positive in the loading sense [N] (curve.csv load_N)")
      .def_property_readonly("displacement", [](PySimulation& s) { return s.state().platen_displacement; },
                             "the top platen's displacement in the loading sense [m] (curve.csv displacement_m)")
      .def_property_readonly("broken_beams", [](PySimulation& s) { return s.state().broken_beams; },
                             "beams broken by the loading (prebroken ones not counted)")
      .def_property_readonly("dt", &PySimulation::dt, "the time step [s]")
      .def_property_readonly("particles", [](PySimulation& s) { return s.model().np(); })
      .def_property_readonly("beam_count", [](PySimulation& s) { return s.model().nb(); })
      .def_property_readonly("name", [](const PySimulation& s) { return s.spec().name; })
      .def_property_readonly("case", [](const PySimulation& s) {
        return py::module_::import("json").attr("loads")(s.case_json().dump());
      }, "the effective case, every default filled in (case.json of a run)");
}
