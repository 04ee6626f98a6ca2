// python/objects.cpp — Material, Specimen and Simulation as Python classes (docs/python.md).
//
// Promise:
//   Material: the [material] keys (material_schema(): names with their units, ranges,
//     defaults) as attributes; built and set through the same validation as a file.
//   Specimen: shared, never copied (Python holds it by std::shared_ptr; arenite.run(...,
//     specimen=s) runs on that object). from_arrays validates every array before it builds
//     anything and raises InputError naming the array, the index and the value.
//   Simulation: step(n) releases the GIL (two Python threads step two simulations at once)
//     and reacquires it only to call the callback every `every` steps. Its arrays are
//     read-only numpy views of the engine's own memory (zero-copy); each holds a reference
//     to the Simulation, so it stays valid after the Python name is gone. Their content (and
//     the grain and bond order: spatial re-sorts) changes when the simulation steps; copy
//     what must be kept. Writes go through the set_* methods, which keep the engine's derived
//     data consistent. Units SI.
#include <fmt/format.h>
#include <omp.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>
#include <pybind11/stl/filesystem.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <map>
#include <memory>
#include <mutex>
#include <string>
#include <vector>

#include "arenite/engine/simulation.hpp"
#include "arenite/io/config.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/lab_tests/run_driver.hpp"
#include "arenite/model/material.hpp"
#include "arenite/python/bindings.hpp"
#include "arenite/sample/specimen.hpp"
#include "arenite/sample/specimen_arrays.hpp"

namespace py = pybind11;

namespace arenite::python {
namespace {

// ---- Material ---------------------------------------------------------------------------

model::Material material_from_toml(const std::string& text, const std::string& source) {
  io::Schema schema;
  schema.sections.push_back(model::material_schema());
  const auto cfg = io::Config::parse(text, source, schema);
  return model::material_from_config(cfg.section("material"));
}

std::string toml_number(double v) {
  return fmt::format("{:.17g}", v);
}

model::Material make_material(const py::kwargs& keys) {
  std::string text = "[material]\n";
  for (const auto& [k, v] : keys) {
    const auto key = py::str(k).cast<std::string>();
    if (py::isinstance<py::str>(v))
      text += fmt::format("{} = {}\n", key,
                          py::module_::import("json").attr("dumps")(v).cast<std::string>());
    else
      text += fmt::format("{} = {}\n", key, toml_number(v.cast<double>()));
  }
  return material_from_toml(text, "Material(...)");
}

void bind_material(py::module_& m) {
  auto cls = py::class_<model::Material>(m, "Material",
                                         "Grain and cement parameters; keys as in [material]");
  cls.def(py::init(&make_material),
          "Material(**keys): the [material] keys (e.g. stiffness_ratio=1.0, "
          "contact_modulus_gpa=20); defaults: Table 1 (Niger Delta sandstone)")
      .def_static(
          "load",
          [](const std::filesystem::path& file) {
            io::Schema schema;
            schema.sections.push_back(model::material_schema());
            const auto cfg = io::Config::load(file, schema);
            return model::material_from_config(cfg.section("material"));
          },
          py::arg("file"), "The [material] section of a TOML file (e.g. lab's material.toml)")
      .def("to_toml", [](const model::Material& mat) { return model::material_to_toml(mat); })
      .def("copy", [](const model::Material& mat) { return mat; })
      .def_readwrite("name", &model::Material::name)
      .def("__repr__", [](const model::Material& mat) {
        return fmt::format("<arenite.Material '{}', K = {:g}>", mat.name, mat.stiffness_ratio);
      });
  py::list keys;
  for (const auto& k : model::material_schema().keys) {
    if (k.type != io::ValueType::Float) continue;
    keys.append(k.name);
    const auto lo = k.min, hi = k.max;
    const bool lo_ex = k.min_exclusive, hi_ex = k.max_exclusive;
    const std::string name = k.name;
    cls.def_property(
        k.name.c_str(),
        [name](const model::Material& mat) { return model::material_key_value(mat, name); },
        [name, lo, hi, lo_ex, hi_ex](model::Material& mat, double v) {
          const bool ok = std::isfinite(v) && (!lo || (lo_ex ? v > *lo : v >= *lo)) &&
                          (!hi || (hi_ex ? v < *hi : v <= *hi));
          if (!ok)
            throw InputError(fmt::format("material.{} = {}: out of range (allowed: {}{} .. {}{})",
                                         name, v, lo_ex ? "> " : ">= ", lo ? *lo : -INFINITY,
                                         hi_ex ? "< " : "<= ", hi ? *hi : INFINITY));
          model::set_material_key_value(mat, name, v);
        },
        k.description.c_str());
  }
  cls.attr("keys") = py::tuple(keys);
}

// ---- Specimen ---------------------------------------------------------------------------

using Specimen = sample::Specimen;
using SpecimenPtr = std::shared_ptr<Specimen>;
template <class T>
using Array = py::array_t<T, py::array::c_style | py::array::forcecast>;

[[noreturn]] void refuse(const std::string& what) {
  throw InputError("Specimen.from_arrays: " + what);
}

/// An integer array (refused: floats, which would be truncated silently).
Array<std::int64_t> integers(const py::object& in, const char* what) {
  const py::array raw = py::array::ensure(in);
  if (!raw || (raw.size() > 0 && raw.dtype().kind() != 'i' && raw.dtype().kind() != 'u'))
    refuse(fmt::format("{} must be integers", what));
  return Array<std::int64_t>::ensure(raw);
}

/// The shapes are checked here, the values by sample::specimen_from_arrays.
SpecimenPtr specimen_from_arrays(const py::array& positions_in, const py::array& radii_in,
                                 const py::object& grain_ids_in, const py::object& bonds_in,
                                 const py::object& material_in, std::uint64_t seed,
                                 bool reference_overlaps) {
  const auto positions = Array<double>::ensure(positions_in);
  const auto radii = Array<double>::ensure(radii_in);
  if (!positions || positions.ndim() != 2 || positions.shape(1) != 3)
    refuse("positions must be an (n, 3) array of sphere centres, m");
  const auto n = static_cast<std::size_t>(positions.shape(0));
  if (!radii || radii.ndim() != 1 || static_cast<std::size_t>(radii.shape(0)) != n)
    refuse(fmt::format(
        "radii must be a 1-D array of n = {} radii (one per row of positions), got shape {}", n,
        py::str(radii_in.attr("shape")).cast<std::string>()));
  sample::SpecimenArrays a;
  a.seed = seed;
  a.reference_overlaps = reference_overlaps;
  const auto p = positions.unchecked<2>();
  const auto r = radii.unchecked<1>();
  for (std::size_t i = 0; i < n; ++i) {
    a.positions.emplace_back(p(i, 0), p(i, 1), p(i, 2));
    a.radii.push_back(r(i));
  }
  if (!grain_ids_in.is_none()) {
    const auto g = integers(grain_ids_in, "grain_ids");
    if (g.ndim() != 1 || static_cast<std::size_t>(g.shape(0)) != n)
      refuse(
          fmt::format("grain_ids must be a 1-D integer array of n = {} ids (one per sphere)", n));
    a.grain_ids.assign(g.data(), g.data() + n);
  }
  if (!bonds_in.is_none()) {
    const auto b = integers(bonds_in, "bonds");
    if (!(b.ndim() == 2 && b.shape(1) == 2) && !(b.ndim() == 1 && b.shape(0) == 0))
      refuse("bonds must be an (m, 2) integer array of grain-id pairs");
    for (py::ssize_t k = 0; b.ndim() == 2 && k < b.shape(0); ++k)
      a.bonds.emplace_back(*b.data(k, 0), *b.data(k, 1));
  }
  const model::Material material = material_in.is_none() ? model::Material::niger_delta_sandstone()
                                                         : material_in.cast<model::Material>();
  py::gil_scoped_release nogil;
  return std::make_shared<Specimen>(sample::specimen_from_arrays(a, material));
}

py::array copy_vec3(const std::vector<Vec3>& v) {
  py::array_t<double> a({static_cast<py::ssize_t>(v.size()), py::ssize_t{3}});
  auto m = a.mutable_unchecked<2>();
  for (std::size_t i = 0; i < v.size(); ++i)
    for (int c = 0; c < 3; ++c) m(i, c) = v[i][c];
  return a;
}

void bind_specimen(py::module_& m) {
  py::class_<Specimen, SpecimenPtr>(m, "Specimen", "A built specimen: grains, bonds, structure")
      .def_static(
          "load",
          [](const std::filesystem::path& dir) {
            py::gil_scoped_release nogil;
            return std::make_shared<Specimen>(sample::load_specimen(dir));
          },
          py::arg("dir"), "Reads DIR/specimen.bin (as written by arenite sample or save)")
      .def_static(
          "build",
          [](const std::filesystem::path& config, const std::vector<std::string>& overrides) {
            py::gil_scoped_release nogil;
            const auto in = lab_tests::parse_run_config(config, overrides);
            return std::make_shared<Specimen>(lab_tests::make_specimen(in));
          },
          py::arg("config"), py::arg("overrides"),
          "The specimen a run configuration asks for (built, or loaded from test.specimen_dir)")
      .def_static("from_arrays", &specimen_from_arrays, py::arg("positions"), py::arg("radii"),
                  py::arg("grain_ids") = py::none(), py::arg("bonds") = py::none(),
                  py::arg("material") = py::none(), py::arg("seed") = 42,
                  py::arg("reference_overlaps") = true)
      .def(
          "save",
          [](const Specimen& s, const std::filesystem::path& dir) {
            py::gil_scoped_release nogil;
            sample::save_specimen(s, dir);
          },
          py::arg("dir"), "Writes DIR/specimen.bin and DIR/specimen.json")
      .def("summary_json", [](const Specimen& s) { return s.summary_json().dump(); })
      .def_readwrite("material", &Specimen::material)
      .def_property_readonly("grain_count", [](const Specimen& s) { return s.grains.size(); })
      .def_property_readonly("bond_count", [](const Specimen& s) { return s.bonds.size(); })
      .def_property_readonly("sphere_count",
                             [](const Specimen& s) {
                               std::size_t n = 0;
                               for (const auto& g : s.grains) n += g.spheres.size();
                               return n;
                             })
      .def(
          "sphere_positions",
          [](const Specimen& s) {
            std::vector<Vec3> v;
            for (const auto& g : s.grains)
              for (const auto& sp : g.spheres) v.push_back(g.position + g.orientation * sp.offset);
            return copy_vec3(v);
          },
          "A copy: (spheres, 3), m")
      .def(
          "sphere_radii",
          [](const Specimen& s) {
            std::vector<double> v;
            for (const auto& g : s.grains)
              for (const auto& sp : g.spheres) v.push_back(sp.radius);
            return py::array_t<double>(static_cast<py::ssize_t>(v.size()), v.data());
          },
          "A copy: (spheres,), m")
      .def(
          "bond_spheres",
          [](const Specimen& s) {
            py::array_t<std::uint32_t> a(
                {static_cast<py::ssize_t>(s.bonds.size()), py::ssize_t{2}});
            auto m = a.mutable_unchecked<2>();
            for (std::size_t k = 0; k < s.bonds.size(); ++k)
              m(k, 0) = s.bonds[k].sphere_a, m(k, 1) = s.bonds[k].sphere_b;
            return a;
          },
          "A copy: (bonds, 2) sphere indices");
}

// ---- Simulation -------------------------------------------------------------------------

struct PySimulation {
  PySimulation(const Specimen& s, const model::Material& mat, const engine::EngineOptions& o)
      : sim(s.make_simulation(mat, o)), threads(std::max(1, o.threads)) {}
  engine::Simulation sim;
  int threads;
  std::mutex stepping;  ///< one step() at a time per simulation
};

/// A read-only view of `data` (rows × cols of T, row stride `stride` bytes), owned by `owner`.
template <class T>
py::array view(const T* data, std::size_t rows, std::size_t cols, std::size_t stride,
               py::handle owner) {
  static const T dummy{};
  std::vector<py::ssize_t> shape{static_cast<py::ssize_t>(rows)},
      strides{static_cast<py::ssize_t>(stride)};
  if (cols > 1) shape.push_back(static_cast<py::ssize_t>(cols)), strides.push_back(sizeof(T));
  py::array a(py::dtype::of<T>(), shape, strides, rows ? data : &dummy, owner);
  py::detail::array_proxy(a.ptr())->flags &= ~py::detail::npy_api::NPY_ARRAY_WRITEABLE_;
  return a;
}

py::array vec3_view(const std::vector<Vec3>& v, py::handle owner) {
  static_assert(sizeof(Vec3) == 3 * sizeof(double), "Vec3 must be three packed doubles");
  return view<double>(v.empty() ? nullptr : v.front().data(), v.size(), 3, sizeof(Vec3), owner);
}

template <class T>
py::array vector_view(const std::vector<T>& v, py::handle owner) {
  return view<T>(v.data(), v.size(), 1, sizeof(T), owner);
}

/// values: (grains, 3) finite doubles, or InputError naming `what`.
std::vector<Vec3> grain_vectors(const PySimulation& s, const py::array& in, const char* what) {
  const auto a = Array<double>::ensure(in);
  const auto n = s.sim.grain_count();
  if (!a || a.ndim() != 2 || static_cast<std::size_t>(a.shape(0)) != n || a.shape(1) != 3)
    throw InputError(fmt::format("{}: expected a ({}, 3) array (one row per grain)", what, n));
  std::vector<Vec3> v(n);
  const auto u = a.unchecked<2>();
  for (std::size_t i = 0; i < n; ++i) {
    v[i] = Vec3(u(i, 0), u(i, 1), u(i, 2));
    if (!all_finite(v[i])) throw InputError(fmt::format("{}: row {} is not finite", what, i));
  }
  return v;
}

/// Grain-steps between two looks at Python's pending signals while step() runs without the
/// GIL, so that Ctrl-C stops a long step(n) between two steps: about 0.4 s of engine work at
/// 5e6 particle-steps/s (docs/performance.md), at least 16 and at most 65 536 steps.
constexpr std::uint64_t kSignalCheckGrainSteps = 2'000'000;

/// Steps n times, the GIL released; every `every` steps (0: never) calls callback(sim) with
/// the GIL held; a callback returning False stops early. Returns the steps taken.
std::uint64_t step(py::object self, std::uint64_t n, const py::object& callback,
                   std::uint64_t every) {
  auto& s = self.cast<PySimulation&>();
  std::unique_lock lock(s.stepping, std::try_to_lock);
  if (!lock.owns_lock())
    throw std::runtime_error("Simulation.step: already stepping in another thread");
  const bool calls = !callback.is_none() && every > 0;
  const std::uint64_t piece = std::clamp<std::uint64_t>(
      kSignalCheckGrainSteps / std::max<std::size_t>(1, s.sim.grain_count()), 16, 65536);
  std::uint64_t done = 0, since_call = 0;
  while (done < n) {
    std::uint64_t k = std::min(piece, n - done);
    if (calls) k = std::min(k, every - since_call);
    {
      py::gil_scoped_release nogil;
      // this thread's OpenMP team (the engine's bits do not depend on it)
      omp_set_num_threads(s.threads);
      s.sim.run(k);
    }
    done += k;
    since_call += k;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();  // e.g. KeyboardInterrupt
    if (calls && since_call == every) {
      since_call = 0;
      const py::object r = callback(self);
      if (!r.is_none() && !r.cast<bool>()) break;
    }
  }
  return done;
}

py::dict plane_wall_dict(const model::PlaneWall& w) {
  py::dict d;
  d["name"] = w.name;
  d["point"] = std::vector<double>{w.point.x(), w.point.y(), w.point.z()};
  d["normal"] = std::vector<double>{w.normal.x(), w.normal.y(), w.normal.z()};
  d["velocity"] = std::vector<double>{w.velocity.x(), w.velocity.y(), w.velocity.z()};
  d["force_on_wall"] =
      std::vector<double>{w.force_on_wall.x(), w.force_on_wall.y(), w.force_on_wall.z()};
  d["normal_force"] = w.normal_force();
  d["displacement"] =
      std::vector<double>{w.displacement.x(), w.displacement.y(), w.displacement.z()};
  d["contacts"] = w.contacts;
  return d;
}

Vec3 vec3_arg(const std::vector<double>& v, const char* what) {
  if (v.size() != 3) throw InputError(fmt::format("{}: expected 3 numbers", what));
  const Vec3 r(v[0], v[1], v[2]);
  if (!all_finite(r)) throw InputError(fmt::format("{}: not finite", what));
  return r;
}

void bind_simulation(py::module_& m) {
  using Sim = PySimulation;
  py::class_<Sim>(m, "Simulation", "The engine on a specimen: step it, read and set its state")
      .def(py::init([](const Specimen& s, const py::object& material, int threads,
                       double timestep_safety, double fixed_timestep_s, bool track_energy) {
             engine::EngineOptions o;
             o.threads = std::max(1, threads);
             o.timestep_safety = timestep_safety;
             o.fixed_timestep_s = fixed_timestep_s;
             o.track_energy = track_energy;
             const model::Material mat =
                 material.is_none() ? s.material : material.cast<model::Material>();
             try {
               mat.validate();
             } catch (const std::invalid_argument& e) {
               throw InputError(e.what());
             }
             omp_set_num_threads(o.threads);
             return std::make_unique<Sim>(s, mat, o);
           }),
           py::arg("specimen"), py::arg("material") = py::none(), py::arg("threads") = 1,
           // the engine's own defaults ([engine] in a config file), not copies of them
           py::arg("timestep_safety") = engine::EngineOptions{}.timestep_safety,
           py::arg("fixed_timestep_s") = engine::EngineOptions{}.fixed_timestep_s,
           py::arg("track_energy") = engine::EngineOptions{}.track_energy)
      .def("step", &step, py::arg("n") = 1, py::arg("callback") = py::none(), py::arg("every") = 0,
           "Advance n steps (GIL released); callback(sim) every `every` steps, False stops")
      .def_property_readonly("time", [](const Sim& s) { return s.sim.time(); })
      .def_property_readonly("timestep", [](const Sim& s) { return s.sim.timestep(); })
      .def("update_timestep", [](Sim& s) { return s.sim.update_timestep(); })
      .def_property_readonly("steps", [](const Sim& s) { return s.sim.steps(); })
      .def_property_readonly("grain_count", [](const Sim& s) { return s.sim.grain_count(); })
      .def_property_readonly("sphere_count", [](const Sim& s) { return s.sim.sphere_count(); })
      .def_property_readonly("bond_count", [](const Sim& s) { return s.sim.bond_count(); })
      .def_property_readonly("intact_bond_count",
                             [](const Sim& s) { return s.sim.intact_bond_count(); })
      .def_property_readonly("contact_count", [](const Sim& s) { return s.sim.contact_count(); })
      .def_property_readonly("kinetic_energy", [](const Sim& s) { return s.sim.kinetic_energy(); })
      .def_property_readonly("material", [](const Sim& s) { return s.sim.material(); })
      .def(
          "energy",
          [](const Sim& s) {
            const auto e = s.sim.energy();
            py::dict d;
            d["boundary_work"] = e.boundary_work, d["kinetic"] = e.kinetic,
            d["contact_strain"] = e.contact_strain;
            d["bond_strain"] = e.bond_strain, d["friction"] = e.friction, d["dashpot"] = e.dashpot;
            d["local_damping"] = e.local_damping, d["bond_breakage"] = e.bond_breakage,
            d["initial"] = e.initial;
            d["closure_error"] = e.closure_error();
            return d;
          },
          "The energy budget, J (engine/simulation.hpp EnergyBudget)")
      // zero-copy, read-only views (grain order: index; grain_ids are the stable ids)
      .def_property_readonly(
          "positions",
          [](py::object self) { return vec3_view(self.cast<Sim&>().sim.grain_positions(), self); },
          "(grains, 3) centres of mass, m")
      .def_property_readonly(
          "velocities",
          [](py::object self) { return vec3_view(self.cast<Sim&>().sim.grain_velocities(), self); },
          "(grains, 3) m/s (half-step)")
      .def_property_readonly(
          "angular_velocities",
          [](py::object self) {
            return vec3_view(self.cast<Sim&>().sim.grain_angular_velocities(), self);
          },
          "(grains, 3) rad/s, world frame")
      .def_property_readonly(
          "forces",
          [](py::object self) { return vec3_view(self.cast<Sim&>().sim.grain_forces(), self); },
          "(grains, 3) N, last step")
      .def_property_readonly(
          "torques",
          [](py::object self) { return vec3_view(self.cast<Sim&>().sim.grain_torques(), self); },
          "(grains, 3) N m, last step")
      .def_property_readonly(
          "external_forces",
          [](py::object self) { return vec3_view(self.cast<Sim&>().sim.external_forces(), self); },
          "(grains, 3) N (set_external_forces)")
      .def_property_readonly(
          "masses",
          [](py::object self) { return vector_view(self.cast<Sim&>().sim.grain_masses(), self); },
          "(grains,) kg")
      .def_property_readonly(
          "grain_ids",
          [](py::object self) { return vector_view(self.cast<Sim&>().sim.grain_ids(), self); },
          "(grains,) stable ids (the specimen's grain order)")
      .def_property_readonly(
          "fixed",
          [](py::object self) {
            return vector_view(self.cast<Sim&>().sim.grain_fixed_flags(), self);
          },
          "(grains,) 1 = held")
      .def_property_readonly(
          "sphere_positions",
          [](py::object self) { return vec3_view(self.cast<Sim&>().sim.sphere_positions(), self); },
          "(spheres, 3) m")
      .def_property_readonly(
          "radii",
          [](py::object self) { return vector_view(self.cast<Sim&>().sim.sphere_radii(), self); },
          "(spheres,) m")
      .def_property_readonly(
          "sphere_grains",
          [](py::object self) { return vector_view(self.cast<Sim&>().sim.sphere_grains(), self); },
          "(spheres,) grain index")
      .def_property_readonly(
          "bond_ids",
          [](py::object self) { return vector_view(self.cast<Sim&>().sim.bond_ids(), self); },
          "(bonds,) stable ids")
      .def_property_readonly(
          "bond_sphere_a",
          [](py::object self) { return vector_view(self.cast<Sim&>().sim.bond_spheres_a(), self); },
          "(bonds,) sphere index")
      .def_property_readonly(
          "bond_sphere_b",
          [](py::object self) { return vector_view(self.cast<Sim&>().sim.bond_spheres_b(), self); },
          "(bonds,) sphere index")
      .def_property_readonly(
          "bond_intact",
          [](py::object self) {
            return vector_view(self.cast<Sim&>().sim.bond_intact_flags(), self);
          },
          "(bonds,) 1 intact, 0 broken")
      .def(
          "bond_modes",
          [](const Sim& s) {
            std::vector<std::int8_t> mode(s.sim.bond_count(), -1);
            std::map<std::uint32_t, std::int8_t> broken;
            for (const auto& c : s.sim.cracks())
              broken[c.bond] = c.mode == engine::CrackMode::Shear ? 1 : 0;
            for (std::size_t i = 0; i < mode.size(); ++i) {
              const auto it = broken.find(s.sim.bond_id(i));
              if (it != broken.end()) mode[i] = it->second;
            }
            return py::array_t<std::int8_t>(static_cast<py::ssize_t>(mode.size()), mode.data());
          },
          "A copy, by current bond index: -1 intact (or removed), 0 broke in tension, 1 in shear")
      .def(
          "cracks",
          [](const Sim& s) {
            const auto& c = s.sim.cracks();
            const auto k = static_cast<py::ssize_t>(c.size());
            py::array_t<double> t(k), pos({k, py::ssize_t{3}}), nrm({k, py::ssize_t{3}}), sig(k),
                tau(k), rad(k);
            py::array_t<std::uint64_t> step(k);
            py::array_t<std::uint32_t> bond(k);
            py::array_t<std::int8_t> mode(k);
            for (py::ssize_t i = 0; i < k; ++i) {
              const auto& e = c[static_cast<std::size_t>(i)];
              t.mutable_at(i) = e.time_s, step.mutable_at(i) = e.step, bond.mutable_at(i) = e.bond;
              for (int d = 0; d < 3; ++d)
                pos.mutable_at(i, d) = e.position[d], nrm.mutable_at(i, d) = e.normal[d];
              mode.mutable_at(i) = e.mode == engine::CrackMode::Shear ? 1 : 0;
              sig.mutable_at(i) = e.tensile_stress_pa, tau.mutable_at(i) = e.shear_stress_pa,
              rad.mutable_at(i) = e.radius_m;
            }
            py::dict d;
            d["time_s"] = t, d["step"] = step, d["bond"] = bond, d["position"] = pos,
            d["normal"] = nrm;
            d["mode_shear"] = mode, d["tensile_stress_pa"] = sig, d["shear_stress_pa"] = tau,
            d["radius_m"] = rad;
            return d;
          },
          "Every micro-crack so far (copies)")
      // setters
      .def(
          "set_velocities",
          [](Sim& s, const py::array& v) {
            const auto vs = grain_vectors(s, v, "set_velocities");
            for (std::size_t g = 0; g < vs.size(); ++g) s.sim.set_grain_velocity(g, vs[g]);
          },
          "(grains, 3) m/s")
      .def(
          "set_angular_velocities",
          [](Sim& s, const py::array& v) {
            const auto vs = grain_vectors(s, v, "set_angular_velocities");
            for (std::size_t g = 0; g < vs.size(); ++g) s.sim.set_grain_angular_velocity(g, vs[g]);
          },
          "(grains, 3) rad/s, world frame")
      .def(
          "set_external_forces",
          [](Sim& s, const py::array& v) {
            s.sim.external_forces() = grain_vectors(s, v, "set_external_forces");
          },
          "(grains, 3) N, kept until changed")
      .def(
          "set_fixed",
          [](Sim& s, const py::array& in) {
            const auto a = Array<std::uint8_t>::ensure(in);
            if (!a || a.ndim() != 1 || static_cast<std::size_t>(a.shape(0)) != s.sim.grain_count())
              throw InputError(
                  fmt::format("set_fixed: expected ({},) booleans", s.sim.grain_count()));
            for (std::size_t g = 0; g < s.sim.grain_count(); ++g)
              s.sim.set_grain_fixed(g, *a.data(g) != 0);
          },
          "(grains,) booleans: held grains neither translate nor rotate")
      // walls
      .def(
          "add_plane_wall",
          [](Sim& s, const std::vector<double>& point, const std::vector<double>& normal,
             const std::vector<double>& velocity, double friction, const std::string& name) {
            model::PlaneWall w;
            w.name = name;
            w.point = vec3_arg(point, "add_plane_wall: point");
            const Vec3 nn = vec3_arg(normal, "add_plane_wall: normal");
            if (nn.norm() == 0) throw InputError("add_plane_wall: normal is zero");
            w.normal = nn.normalized();
            w.velocity = vec3_arg(velocity, "add_plane_wall: velocity");
            w.friction_coefficient = friction;
            return s.sim.add_plane_wall(w);
          },
          py::arg("point"), py::arg("normal"), py::arg("velocity") = std::vector<double>{0, 0, 0},
          py::arg("friction") = 0.0, py::arg("name") = "",
          "A rigid plane; normal into the specimen; returns its index")
      .def(
          "plane_wall",
          [](const Sim& s, std::size_t i) {
            if (i >= s.sim.plane_walls().size())
              throw py::index_error("no plane wall " + std::to_string(i));
            return plane_wall_dict(s.sim.plane_walls()[i]);
          },
          "The wall's state: point, normal, velocity, force_on_wall (N), normal_force (N, "
          "compression > 0), displacement, contacts")
      .def("set_plane_wall_velocity",
           [](Sim& s, std::size_t i, const std::vector<double>& v) {
             if (i >= s.sim.plane_walls().size())
               throw py::index_error("no plane wall " + std::to_string(i));
             s.sim.plane_walls()[i].velocity = vec3_arg(v, "set_plane_wall_velocity");
           })
      .def_property_readonly("plane_wall_count",
                             [](const Sim& s) { return s.sim.plane_walls().size(); });
}

}  // namespace

void bind_objects(py::module_& m) {
  bind_material(m);
  bind_specimen(m);
  bind_simulation(m);
}

}  // namespace arenite::python
