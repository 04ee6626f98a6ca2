// python/module.cpp — the extension `arenite._arenite` (pybind11): the error kinds as
// Python exceptions and the commands (commands/commands.hpp) as functions. The package
// python/arenite/__init__.py wraps these into the public API (docs/python.md).
//
// Promise: every function releases the GIL while it works; summaries cross as JSON text
// (the Python side parses them with json.loads, so a summary is exactly the file the
// command wrote). Errors map to Python exceptions: InputError → arenite.InputError
// (a ValueError; a configuration error also carries `.issues`, one dict per problem with
// file, line, column, key and message), InstabilityError → arenite.InstabilityError,
// InterruptedError → arenite.Interrupted (a KeyboardInterrupt with `.signal`),
// std::invalid_argument → ValueError, anything else → RuntimeError; the message is the
// one the command line prints after "arenite: error: " (or its other prefixes).
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <memory>
#include <string>
#include <tuple>
#include <vector>

#include "arenite/commands/commands.hpp"
#include "arenite/io/config.hpp"
#include "arenite/io/errors.hpp"
#include "arenite/python/bindings.hpp"
#include "arenite/report/gnuplot.hpp"
#include "arenite/report/lab_test_plots.hpp"
#include "arenite/sample/specimen.hpp"

namespace py = pybind11;

namespace arenite::python {
namespace {

// Created once and never freed: they must outlive every exception the interpreter holds.
py::handle g_input_error, g_instability_error, g_interrupted;

void translate(std::exception_ptr p) {
  try {
    if (p) std::rethrow_exception(p);
  } catch (const io::ConfigError& e) {
    py::object exc = py::reinterpret_borrow<py::object>(g_input_error)(e.what());
    py::list issues;
    for (const auto& i : e.issues()) {
      py::dict d;
      d["file"] = i.file;
      d["line"] = i.line;
      d["column"] = i.column;
      d["key"] = i.key_path;
      d["message"] = i.message;
      issues.append(d);
    }
    exc.attr("issues") = issues;
    PyErr_SetObject(g_input_error.ptr(), exc.ptr());
  } catch (const InputError& e) {
    py::object exc = py::reinterpret_borrow<py::object>(g_input_error)(e.what());
    exc.attr("issues") = py::list();
    PyErr_SetObject(g_input_error.ptr(), exc.ptr());
  } catch (const InstabilityError& e) {
    PyErr_SetString(g_instability_error.ptr(), e.what());
  } catch (const InterruptedError& e) {
    py::object exc = py::reinterpret_borrow<py::object>(g_interrupted)(e.what());
    exc.attr("signal") = e.signal_number();
    PyErr_SetObject(g_interrupted.ptr(), exc.ptr());
  }
}

using Strings = std::vector<std::string>;

void bind_commands(py::module_& m) {
  m.def(
      "run",
      [](const std::string& config, const std::string& out, const Strings& overrides, int threads,
         const std::string& specimen_dir, const std::string& lab_curve, bool force, bool overwrite,
         std::shared_ptr<sample::Specimen> specimen) {
        commands::RunRequest r;
        r.config = config;
        r.out = out;
        r.overrides = overrides;
        r.threads = threads;
        r.specimen_dir = specimen_dir;
        r.lab_curve = lab_curve;
        r.force = force;
        r.overwrite = overwrite;
        r.specimen = std::move(specimen);
        py::gil_scoped_release nogil;
        return commands::run(r).dump();
      },
      py::arg("config"), py::arg("out"), py::arg("overrides"), py::arg("threads"),
      py::arg("specimen_dir"), py::arg("lab_curve"), py::arg("force"), py::arg("overwrite"),
      py::arg("specimen"));
  m.def("resume", [](const std::string& dir, int threads) {
    py::gil_scoped_release nogil;
    return commands::resume(dir, threads).dump();
  });
  m.def("sample", [](const std::string& config, const std::string& out, const Strings& overrides,
                     int threads, bool force, bool skeleton_check) {
    commands::SampleRequest r{config, out, overrides, threads, force, skeleton_check};
    py::gil_scoped_release nogil;
    return commands::sample(r).dump();
  });
  m.def("lab", [](const std::string& file, const std::string& out, const Strings& overrides) {
    commands::LabRequest r{file, out, overrides};
    py::gil_scoped_release nogil;
    return commands::lab(r).dump();
  });
  m.def("calibrate", [](const std::string& file, const std::string& out, const Strings& overrides,
                        const std::string& executable) {
    commands::CalibrateRequest r{file, out, overrides, executable};
    py::gil_scoped_release nogil;
    const auto res = commands::calibrate(r);
    return std::pair{res.exit_code, res.summary.dump()};
  });
  m.def("check", [](const std::string& config, const std::string& kind, const Strings& overrides,
                    bool print) {
    commands::CheckRequest r{config, kind, overrides, print};
    commands::CheckResult res;
    {
      py::gil_scoped_release nogil;
      res = commands::check(r);
    }
    py::dict d;
    d["kind"] = res.kind;
    d["description"] = res.description;
    d["effective_toml"] = res.effective_toml;
    return d;
  });
  m.def("reproduce", [](const std::string& out, bool quick, int jobs, std::size_t grains,
                        const std::string& lab_curve, const std::string& specimen,
                        const Strings& overrides, const std::string& executable, int seeds) {
    commands::ReproduceRequest r{quick,    out,       jobs,       grains, lab_curve,
                                 specimen, overrides, executable, seeds};
    py::gil_scoped_release nogil;
    const auto res = commands::reproduce(r);
    return std::pair{res.exit_code, res.summary.dump()};
  });
}

/// The project's gnuplot line plots (report/lab_test_plots.hpp), for the examples.
void bind_plots(py::module_& m) {
  m.def("gnuplot_available", &report::gnuplot_available);
  m.def(
      "plot_curves",
      [](const std::string& png, const std::string& title, const std::string& xlabel,
         const std::string& ylabel,
         const std::vector<std::tuple<std::string, std::vector<double>, std::vector<double>,
                                      std::string>>& series) {
        std::vector<report::CurveSeries> s;
        for (const auto& [label, x, y, style] : series) s.push_back({label, x, y, style});
        py::gil_scoped_release nogil;
        report::plot_curves(png, title, xlabel, ylabel, s);
      },
      py::arg("png"), py::arg("title"), py::arg("xlabel"), py::arg("ylabel"), py::arg("series"));
}

}  // namespace
}  // namespace arenite::python

PYBIND11_MODULE(_arenite, m) {
  using namespace arenite::python;
  m.doc() = "Arenite's engine and commands (the public API is the package arenite)";
  m.attr("version") = ARENITE_VERSION;
  m.attr("default_executable") = ARENITE_EXECUTABLE;
  g_input_error = PyErr_NewException("arenite.InputError", PyExc_ValueError, nullptr);
  g_instability_error = PyErr_NewException("arenite.InstabilityError", PyExc_RuntimeError, nullptr);
  g_interrupted = PyErr_NewException("arenite.Interrupted", PyExc_KeyboardInterrupt, nullptr);
  m.attr("InputError") = py::reinterpret_borrow<py::object>(g_input_error);
  m.attr("InstabilityError") = py::reinterpret_borrow<py::object>(g_instability_error);
  m.attr("Interrupted") = py::reinterpret_borrow<py::object>(g_interrupted);
  py::register_exception_translator(&translate);
  bind_commands(m);
  bind_plots(m);
  bind_objects(m);
}
