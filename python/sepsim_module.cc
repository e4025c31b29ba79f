// sepsim._core: the C++ half of the Python package (python/sepsim/__init__.py is the
// other). Each function calls the library functions the command line calls (cli/*.cc):
// io::LoadScenario, sim::BuildModel and sim::Simulate, io::RunSummary, optimize::LoadStudy
// and RunMonteCarlo, the calibration and design studies and their output writers, and the
// gradient driver. Long work runs on its own thread with the GIL released while the calling
// thread watches for Ctrl-C (PyErr_CheckSignals): a Monte Carlo study stops cleanly through
// MonteCarloOptions::cancel, a run, gradient, calibration or design study through
// sim::RequestCancel (sim/core/cancel.h), writing nothing.
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <filesystem>
#include <fstream>
#include <future>
#include <memory>
#include <mutex>
#include <optional>
#include <sstream>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

#include <glog/logging.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include "io/run_output.h"
#include "io/scenario.h"
#include "io/yaml_reader.h"
#include "optimize/batch.h"
#include "optimize/calibrate.h"
#include "optimize/calibration_outputs.h"
#include "optimize/calibration_study.h"
#include "optimize/design.h"
#include "optimize/design_outputs.h"
#include "optimize/design_study.h"
#include "optimize/gradient.h"
#include "optimize/montecarlo_study.h"
#include "optimize/summary_figures.h"
#include "sim/core/cancel.h"
#include "sim/dynamics/multibody_system.h"
#include "sim/dynamics/simulate.h"

namespace py = pybind11;
using namespace pybind11::literals;

namespace sepsim::python {
namespace {

// Invalid input (what the command line reports with exit status 2): becomes
// sepsim.InputError, whose text is the CLI's and whose `errors` are its locations.
struct InputError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// A loaded scenario: the Problem, and where it came from.
struct Scenario {
  sim::Problem problem;
  std::string source;                  ///< the file (or the name given to a dict)
  std::vector<std::string> overrides;  ///< PATH=VALUE, in order
};

// One run: the trajectory (kept: the history DataFrame is a view of its buffer) and the
// summary as summary.json holds it.
struct RunResult {
  sim::Trajectory<double> trajectory;
  std::string summary_json;
  std::string status;
  std::string message;
  std::string resolved_json;
  double wall_time = 0.0;
  double core_time = 0.0;  ///< [s] the C++ work of Run: build, simulate, summary (benchmarks)
  sim::OutputProblem::Units output_units = sim::OutputProblem::Units::kSi;
};

// The SI unit of a channel's stored values: its SI display unit, with degrees for the
// radians that are stored (the only scaled SI display unit: channels_impl.h).
std::string StoredUnit(const sim::Channel& c) {
  std::string u = c.si_unit;
  if (c.si_scale == 1.0) return u;
  const size_t k = u.find("deg");
  if (k == std::string::npos || std::abs(c.si_scale - 180.0 / M_PI) > 1e-12)
    throw std::logic_error("channel " + c.name + ": stored unit unknown");
  return u.replace(k, 3, "rad");
}

template <typename F>
auto Loading(const std::string& where, F f) -> decltype(f()) {
  try {
    return f();
  } catch (const io::LoadError& e) {
    throw InputError(e.what());
  } catch (const optimize::StudyError& e) {
    throw InputError(e.what());
  } catch (const std::invalid_argument& e) {
    throw InputError(where.empty() ? std::string(e.what()) : where + ": " + e.what());
  }
}

Scenario LoadFile(const std::string& path, const std::vector<std::string>& overrides) {
  Scenario s;
  s.problem = Loading("", [&] { return io::LoadScenario(path, overrides); });
  s.source = path;
  s.overrides = overrides;
  return s;
}

Scenario LoadText(const std::string& text, const std::string& name,
                  const std::vector<std::string>& overrides) {
  Scenario s;
  s.problem = Loading("", [&] { return io::LoadScenarioFromString(text, name, overrides); });
  s.source = name;
  s.overrides = overrides;
  return s;
}

// Runs `work` on its own thread with the GIL released; the calling thread checks for
// signals every 50 ms and calls `tick` (with the GIL); on a Python exception (Ctrl-C) it
// calls `interrupt`, waits for the work to stop and re-raises (the work's own result or
// error is dropped).
template <typename R>
R Watched(std::function<R()> work, const std::function<void()>& interrupt, const std::function<void()>& tick) {
  std::packaged_task<R()> task(std::move(work));
  std::future<R> done = task.get_future();
  std::thread worker;
  {
    py::gil_scoped_release release;
    worker = std::thread(std::move(task));
  }
  std::optional<py::error_already_set> interrupted;
  for (;;) {
    std::future_status st;
    {
      py::gil_scoped_release release;
      st = done.wait_for(std::chrono::milliseconds(50));
    }
    if (st == std::future_status::ready) break;
    if (interrupted) continue;
    try {
      if (PyErr_CheckSignals() != 0) throw py::error_already_set();
      if (tick) tick();
    } catch (py::error_already_set& e) {
      interrupted.emplace(std::move(e));
      interrupt();
    }
  }
  {
    py::gil_scoped_release release;
    worker.join();
  }
  if (tick && !interrupted) tick();
  if (interrupted) throw std::move(*interrupted);
  return done.get();
}

// A run, gradient, calibration or design study that Ctrl-C stops: on KeyboardInterrupt
// every simulation is asked to stop at its next step (sim::RequestCancel, sim/core/cancel.h)
// and the interrupt is raised once the work has ended. Work that writes files calls
// NotCancelled() first, so an interrupted study writes nothing.
struct Cancelled : std::runtime_error {
  Cancelled() : std::runtime_error("cancelled") {}
};
void NotCancelled() {
  if (sim::CancelRequested()) throw Cancelled();
}
template <typename R>
R Interruptible(std::function<R()> work) {
  sim::ClearCancel();
  struct ClearAfter {  // also when interrupted: later work (a Monte Carlo study) runs
    ~ClearAfter() { sim::ClearCancel(); }
  } clear_after;
  return Watched<R>(std::move(work), [] { sim::RequestCancel(); }, nullptr);
}

std::shared_ptr<RunResult> Run(const Scenario& sc, const std::string& units) {
  sim::Problem problem = sc.problem;
  if (units == "si") problem.output.units = sim::OutputProblem::Units::kSi;
  if (units == "us") problem.output.units = sim::OutputProblem::Units::kUs;
  auto r = std::make_shared<RunResult>();
  Interruptible<int>([&] {
    const auto start = std::chrono::steady_clock::now();
    const sim::Model<double> model =
        Loading(sc.source, [&] { return sim::BuildModel(problem, sim::Parameters<double>()); });
    sim::SimulationResult<double> result = sim::Simulate(model);
    r->summary_json = io::RunSummary(model, result, SEPSIM_VERSION).dump(2);
    r->status = result.integration.status == sim::IntegrationStatus::kReachedEnd ? "reached_end"
                : result.integration.status == sim::IntegrationStatus::kStoppedByEvent
                    ? "stopped_by_event"
                    : "failed";
    r->message = result.integration.message;
    r->wall_time = result.wall_time;
    r->output_units = model.output_units;
    r->resolved_json = io::ResolvedScenarioJson(problem);
    r->trajectory = std::move(result.trajectory);
    r->core_time = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    return 0;
  });
  return r;
}


py::dict MonteCarlo(const std::string& study_file, const std::string& out_dir,
                    std::optional<uint64_t> samples, std::optional<uint64_t> seed, int threads,
                    bool resume, const std::vector<std::string>& overrides, py::object progress) {
  optimize::StudyOptions so;
  so.samples = samples;
  so.seed = seed;
  so.extra_overrides = overrides;
  const optimize::Study study = Loading("", [&] {
    py::gil_scoped_release release;
    return optimize::LoadStudy(study_file, so);
  });
  std::atomic<bool> cancel{false};
  std::mutex m;
  std::optional<optimize::BatchProgress> latest;
  optimize::MonteCarloOptions mo;
  mo.out_dir = out_dir;
  mo.threads = threads;
  mo.resume = resume;
  mo.keep_records = false;  // the Python result names the output folder, not the records
  mo.cancel = &cancel;
  mo.progress = [&](const optimize::BatchProgress& p) {
    std::lock_guard<std::mutex> lock(m);
    latest = p;
  };
  std::function<void()> tick;
  if (!progress.is_none()) {
    tick = [&] {
      std::optional<optimize::BatchProgress> p;
      {
        std::lock_guard<std::mutex> lock(m);
        p.swap(latest);
      }
      if (p)
        progress(py::dict("done"_a = p->done, "total"_a = p->total, "failed"_a = p->failed,
                          "elapsed_s"_a = p->elapsed_s, "rate"_a = p->rate, "eta_s"_a = p->eta_s));
    };
  }
  const optimize::MonteCarloResult r = Watched<optimize::MonteCarloResult>(
      [&] {
        try {
          return optimize::RunMonteCarlo(study, mo);
        } catch (const std::runtime_error& e) {
          throw InputError(e.what());
        }
      },
      [&] { cancel.store(true); }, tick);
  return py::dict("name"_a = study.problem.name, "samples"_a = study.samples, "seed"_a = study.seed,
                  "ran"_a = r.batch.ran, "resumed"_a = r.resumed, "elapsed_s"_a = r.batch.elapsed_s,
                  "complete"_a = r.complete, "out_dir"_a = out_dir);
}

py::dict Calibrate(const std::string& study_file, const std::string& out_dir) {
  struct Out {
    optimize::CalibrationOutputs out;
    bool converged = false;
  };
  const Out o = Interruptible<Out>([&] {
    optimize::StudyFile s;
    optimize::CalibrationStudy study;
    Loading("", [&] {
      s = optimize::ReadStudyFile(study_file);
      study = optimize::LoadStudy(s);
      return 0;
    });
    const optimize::CalibrationResult r = Loading("", [&] { return optimize::Calibrate(study); });
    NotCancelled();
    return Out{optimize::WriteCalibrationOutputs(s, study, r, out_dir), r.converged};
  });
  return py::dict("out_dir"_a = out_dir, "report"_a = o.out.report, "tables"_a = o.out.tables,
                  "converged"_a = o.converged);
}

py::dict Optimize(const std::string& study_file, const std::string& out_dir,
                  const std::vector<std::string>& overrides, const std::string& algorithm,
                  int max_evaluations) {
  struct Out {
    optimize::DesignOutputs out;
    bool feasible = false;
    std::string message;
  };
  const Out o = Interruptible<Out>([&] {
    optimize::DesignStudy study =
        Loading("", [&] { return optimize::LoadDesignStudy(study_file, overrides); });
    if (!algorithm.empty() && !optimize::ParseAlgorithm(algorithm, &study.options.algorithm))
      throw InputError("algorithm: unknown algorithm '" + algorithm + "'");
    if (max_evaluations > 0) study.options.max_evaluations = max_evaluations;
    const optimize::DesignResult result = Loading("", [&] { return optimize::OptimizeDesign(study); });
    NotCancelled();
    std::filesystem::create_directories(out_dir);
    return Out{optimize::WriteDesignOutputs(study, result, study_file, out_dir, SEPSIM_VERSION),
               result.feasible, result.message};
  });
  return py::dict("out_dir"_a = out_dir, "feasible"_a = o.feasible, "message"_a = o.message,
                  "runs_written"_a = o.out.runs, "run_error"_a = o.out.run_error);
}

py::dict Gradient(const Scenario& sc, const std::vector<std::string>& figures,
                  const std::vector<std::string>& wrt, const std::string& method) {
  optimize::GradientOptions go;
  if (method == "jet") go.method = optimize::DerivativeMethod::kJet;
  else if (method == "central") go.method = optimize::DerivativeMethod::kCentralDifference;
  else throw InputError("method: 'jet' or 'central', not '" + method + "'");
  optimize::GradientResult g;
  std::vector<std::string> paths;
  Interruptible<int>([&] {
    auto f = Loading(sc.source, [&] { return optimize::SummaryFigureFunction(sc.problem, figures); });
    const optimize::GradientDriver driver =
        Loading("", [&] { return optimize::GradientDriver(sc.problem, wrt, f, sc.source); });
    g = driver.Evaluate(driver.Nominal(), go);
    paths = driver.paths();
    return 0;
  });
  py::array_t<double> values(g.values.size(), g.values.data());
  py::array_t<double> jac({g.jacobian.rows(), g.jacobian.cols()});
  auto j = jac.mutable_unchecked<2>();
  for (Eigen::Index r = 0; r < g.jacobian.rows(); ++r)
    for (Eigen::Index c = 0; c < g.jacobian.cols(); ++c) j(r, c) = g.jacobian(r, c);
  return py::dict("values"_a = values, "jacobian"_a = jac, "figures"_a = figures, "wrt"_a = paths,
                  "jet_passes"_a = g.jet_passes, "double_runs"_a = g.double_runs,
                  "wall_time_s"_a = g.wall_time);
}

}  // namespace
}  // namespace sepsim::python

PYBIND11_MODULE(_core, m) {
  using namespace sepsim::python;
  namespace sim = sepsim::sim;
  m.doc() = "sepsim's C++ core (use the sepsim package)";
  m.attr("__version__") = SEPSIM_VERSION;
  // Diagnostics as the command has them without -v: warnings and errors, on stderr.
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 1;
  if (!google::IsGoogleLoggingInitialized()) google::InitGoogleLogging("sepsim");
  py::register_exception_translator([](std::exception_ptr p) {
    try {
      if (p) std::rethrow_exception(p);
    } catch (const InputError& e) {
      py::object cls = py::module_::import("sepsim").attr("InputError");
      PyErr_SetObject(cls.ptr(), cls(e.what()).ptr());
    } catch (const sepsim::optimize::SimulationError& e) {
      PyErr_SetString(PyExc_RuntimeError, e.what());
    }
  });

  py::class_<Scenario, std::shared_ptr<Scenario>>(m, "Scenario")
      .def_property_readonly("name", [](const Scenario& s) { return s.problem.name; })
      .def_property_readonly("source", [](const Scenario& s) { return s.source; })
      .def_property_readonly("overrides", [](const Scenario& s) { return s.overrides; })
      .def("parameters",
           [](const Scenario& s) {
             py::gil_scoped_release release;
             sim::Parameters<double> p;
             Loading(s.source, [&] { return sim::BuildModel(s.problem, p); });
             return p.Known();
           },
           "Every numeric input by dotted path, SI (as `sepsim params`)")
      .def("resolved", [](const Scenario& s) { return sepsim::io::ResolvedScenarioJson(s.problem); },
           "The scenario as it runs, JSON text (resolved.json)");

  m.def("load_file", &LoadFile, "path"_a, "overrides"_a);
  m.def("load_text", &LoadText, "text"_a, "name"_a, "overrides"_a);

  py::class_<RunResult, std::shared_ptr<RunResult>>(m, "RunResult")
      .def_property_readonly("summary_json", [](const RunResult& r) { return r.summary_json; })
      .def_property_readonly("resolved_json", [](const RunResult& r) { return r.resolved_json; })
      .def_property_readonly("status", [](const RunResult& r) { return r.status; })
      .def_property_readonly("message", [](const RunResult& r) { return r.message; })
      .def_property_readonly("wall_time_s", [](const RunResult& r) { return r.wall_time; })
      .def_property_readonly("core_time_s", [](const RunResult& r) { return r.core_time; })
      .def_property_readonly("columns",
                             [](const RunResult& r) {
                               std::vector<std::string> n;
                               for (const auto& c : r.trajectory.channels) n.push_back(c.name);
                               return n;
                             })
      .def_property_readonly("units",
                             [](const RunResult& r) {
                               std::vector<std::string> u;
                               for (const auto& c : r.trajectory.channels) u.push_back(StoredUnit(c));
                               return u;
                             })
      // The recorded samples (rows: output times and event samples; columns: channels),
      // read-only, a view of the run's one buffer (kept alive by this object).
      .def_property_readonly("values",
                             [](py::object self) {
                               const RunResult& r = self.cast<const RunResult&>();
                               const auto& s = r.trajectory.samples;
                               const py::ssize_t rows = static_cast<py::ssize_t>(s.size());
                               const py::ssize_t cols = static_cast<py::ssize_t>(r.trajectory.channels.size());
                               static const double kEmpty = 0.0;
                               const double* data = rows > 0 ? s[0].data() : &kEmpty;
                               py::array_t<double> a({rows, cols},
                                                     {cols * static_cast<py::ssize_t>(sizeof(double)),
                                                      static_cast<py::ssize_t>(sizeof(double))},
                                                     data, self);
                               a.attr("flags").attr("writeable") = false;
                               return a;
                             })
      .def("history_csv",
           [](const RunResult& r, const std::string& units) {
             std::ostringstream out;
             sim::OutputProblem::Units u = r.output_units;
             if (units == "si") u = sim::OutputProblem::Units::kSi;
             if (units == "us") u = sim::OutputProblem::Units::kUs;
             sepsim::io::WriteTimeHistoryCsv(r.trajectory, u, out);
             return out.str();
           },
           "units"_a = "", "history.csv as `sepsim run` writes it");

  m.def("run", &Run, "scenario"_a, "units"_a = "");
  m.def("gradient", &Gradient, "scenario"_a, "figures"_a, "wrt"_a, "method"_a = "jet");
  m.def("montecarlo", &MonteCarlo, "study"_a, "out_dir"_a, "samples"_a = py::none(),
        "seed"_a = py::none(), "threads"_a = 0, "resume"_a = false,
        "overrides"_a = std::vector<std::string>{}, "progress"_a = py::none());
  m.def("calibrate", &Calibrate, "study"_a, "out_dir"_a);
  m.def("optimize", &Optimize, "study"_a, "out_dir"_a, "overrides"_a = std::vector<std::string>{},
        "algorithm"_a = "", "max_evaluations"_a = 0);
}
