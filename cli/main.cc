// sepsim — command-line front end. Thin: parse arguments, call the libraries.
#include <csignal>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include <CLI/CLI.hpp>
#include <glog/logging.h>

#include "cli/calibrate_command.h"
#include "cli/commands.h"
#include "cli/synth_command.h"
#include "cli/optimize_command.h"
#include "cli/aero_command.h"
#include "cli/montecarlo_command.h"
#include "cli/sweep_command.h"
#include "cli/report_command.h"
#include "sim/core/cancel.h"

namespace {
int Main(int argc, char** argv);

// Ctrl-C during `run`, `calibrate` or `optimize`: the first SIGINT asks every simulation to
// stop at its next step (sim/core/cancel.h) and the command exits with 130 without writing
// its results; a second one ends the process at once (the default action, restored here).
// Other commands keep the default: their outputs are written whole or not at all anyway, and
// a Monte Carlo study's sample log resumes.
void OnInterrupt(int) {
  sepsim::sim::RequestCancel();
  std::signal(SIGINT, SIG_DFL);
}
}  // namespace

// Every command reports its own errors (file:line:column, exit 2; a failed run, exit 1). What
// still escapes — a fault nothing anticipated — ends here in one line, never in an abort.
int main(int argc, char** argv) {
  try {
    return Main(argc, argv);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "sepsim: internal error: %s\n", e.what());
  } catch (...) {
    std::fprintf(stderr, "sepsim: internal error (an exception of unknown type)\n");
  }
  return 1;
}

namespace {
int Main(int argc, char** argv) {
  FLAGS_logtostderr = true;
  FLAGS_minloglevel = 1;  // warnings and errors only, unless -v
  google::InitGoogleLogging(argv[0]);

  CLI::App app{
      "sepsim — separation dynamics of clustered launch vehicles.\n"
      "Simulates a core and its auxiliaries in six degrees of freedom each, with joints,\n"
      "release events, aerodynamics, thrust and control; writes time histories (CSV with\n"
      "units), a JSON summary and the resolved scenario.",
      "sepsim"};
  app.set_version_flag("--version", std::string("sepsim ") + SEPSIM_VERSION);
  app.require_subcommand(1);
  int verbosity = 0;
  app.add_flag("-v,--verbose", verbosity, "More diagnostics on stderr (repeat for more)");

  sepsim::cli::RunOptions run;
  CLI::App* run_cmd = app.add_subcommand(
      "run", "Run one scenario: writes DIR/history.csv, DIR/summary.json, DIR/resolved.json");
  run_cmd->add_option("scenario", run.scenario, "Scenario file (YAML), or a study file with --sample")
      ->required()->check(CLI::ExistingFile);
  run_cmd->add_option_function<uint64_t>(
      "--sample", [&run](const uint64_t& i) { run.sample = i; },
      "Replay sample I of the Monte Carlo study given as the file (e.g. DIR/study.yaml)");
  run_cmd->add_option_function<uint64_t>(
      "--seed", [&run](const uint64_t& s) { run.seed = s; }, "With --sample: the study's master seed");
  run_cmd->add_option("-o,--out", run.out_dir, "Output folder (created)")->capture_default_str();
  run_cmd->add_option("-s,--set", run.overrides,
                      "Override an input: PATH=VALUE, e.g. --set 'bodies.ball.mass=2 slug'; repeatable");
  run_cmd->add_option("--units", run.units, "Units of the CSV: si or us (default: the scenario's)")
      ->check(CLI::IsMember({"si", "us"}));

  sepsim::cli::ParamsOptions params;
  CLI::App* params_cmd = app.add_subcommand(
      "params", "List every numeric input of a scenario by dotted path, with its SI value");
  params_cmd->add_option("scenario", params.scenario, "Scenario file (YAML)")->required()->check(CLI::ExistingFile);
  params_cmd->add_option("-s,--set", params.overrides, "Override an input: PATH=VALUE; repeatable");

  // sepsim calibrate / sepsim synth (cli/calibrate_command.h, cli/synth_command.h)
  sepsim::cli::CalibrateOptions calibrate;
  CLI::App* calibrate_cmd = app.add_subcommand(
      "calibrate", "Fit unknown inputs (dotted paths) to traverse and captive-trajectory data (Ceres): "
                   "writes DIR/estimates.csv, covariance.csv, fit.json, overrides.txt, report.txt, fit_<data set>.csv");
  calibrate_cmd->add_option("study", calibrate.study, "Study file (YAML, optimize/STUDY.md)")->required()->check(CLI::ExistingFile);
  calibrate_cmd->add_option("-o,--out", calibrate.out_dir, "Output folder (created)")->capture_default_str();
  sepsim::cli::SynthOptions synth;
  CLI::App* synth_cmd = app.add_subcommand(
      "synth", "Make the synthetic data sets of a study's synth section (truth + seeded noise)");
  synth_cmd->add_option("study", synth.study, "Study file (YAML) with a synth section")->required()->check(CLI::ExistingFile);
  synth_cmd->add_option("-o,--out", synth.out_dir, "Output folder (default: the data files the study names)");
  sepsim::cli::OptimizeOptions optimize_opt;
  CLI::App* optimize_cmd = app.add_subcommand(
      "optimize", "Design optimization of a study (NLopt): writes DIR/history.csv, DIR/result.json");
  optimize_cmd->add_option("study", optimize_opt.study, "Study file (YAML)")->required()->check(CLI::ExistingFile);
  optimize_cmd->add_option("-o,--out", optimize_opt.out_dir, "Output folder (created)")->capture_default_str();
  optimize_cmd->add_option("-s,--set", optimize_opt.overrides, "Override a scenario input: PATH=VALUE; repeatable");
  optimize_cmd->add_option("--algorithm", optimize_opt.algorithm, "Replace the study's algorithm");
  optimize_cmd->add_option("--max-evaluations", optimize_opt.max_evaluations, "Replace the study's limit");
  optimize_cmd->footer(sepsim::cli::OptimizeHelpFooter());
  // sepsim aero check / export (cli/aero_command.h)
  CLI::App* aero_cmd = app.add_subcommand("aero", "DAVE-ML models: run their check cases, tabulate them");
  aero_cmd->require_subcommand(1);
  sepsim::cli::AeroCheckOptions aero_check;
  CLI::App* aero_check_cmd = aero_cmd->add_subcommand(
      "check", "Run a DAVE-ML model's own check cases (<checkData> staticShots) and report each");
  aero_check_cmd->add_option("file", aero_check.file, "DAVE-ML file (.dml)")->required()->check(CLI::ExistingFile);
  aero_check_cmd->add_option("--tolerance", aero_check.tolerance,
                             "Absolute tolerance for outputs without their own <tol>")->capture_default_str();
  aero_check_cmd->add_flag("--all", aero_check.verbose, "Print every compared signal, not only failures");
  aero_check_cmd->footer("Example:\n  sepsim aero check ../shared/data/hl20/HL20_aero.dml\n"
                         "Exit status: 0 all cases pass, 1 a case fails, 2 unreadable file or no cases.");
  sepsim::cli::AeroExportOptions aero_export;
  CLI::App* aero_export_cmd = aero_cmd->add_subcommand(
      "export", "Evaluate a DAVE-ML model on a grid into a sepsim table file (provenance written in it)");
  aero_export_cmd->add_option("file", aero_export.file, "DAVE-ML file (.dml)")->required()->check(CLI::ExistingFile);
  aero_export_cmd->add_option("--grid", aero_export.grids,
                              "Axis INPUT=START:STOP:STEP or INPUT=v1,v2,... in the input's units; "
                              "repeat, first = slowest")->required();
  aero_export_cmd->add_option("--output", aero_export.outputs,
                              "Model output to tabulate (default: CL CD CY Cl Cm Cn); repeat");
  aero_export_cmd->add_option("--fix", aero_export.fixed, "Fixed input INPUT=VALUE (model units); repeat");
  aero_export_cmd->add_option("--increment", aero_export.increments,
                              "A --grid INPUT whose effect alone is tabulated (the model minus the model "
                              "with that axis off the grid): a table that adds to one exported without it "
                              "(a body's aero.increments); repeat");
  aero_export_cmd->add_option("--damping-reference", aero_export.damping_reference,
                              "SPAN,CHORD: model variables holding the lengths its rate derivatives are "
                              "normalised by (HL-20: BSPAN,CBAR), written as the table's damping_reference");
  aero_export_cmd->add_option("--interpolation", aero_export.interpolation, "linear or cubic")
      ->capture_default_str();
  aero_export_cmd->add_option("-o,--out", aero_export.out, "Table file to write (.yaml)")->required();
  aero_export_cmd->footer(
      "Example:\n  sepsim aero export ../shared/data/hl20/HL20_aero.dml \\\n"
      "      --grid angleOfAttack=-10:40:2 --grid mach=0.3:4:0.1 --fix heightOfCgWrtRwy=50000 \\\n"
      "      --out hl20_table.yaml\n"
      "Inputs not on a grid or fixed keep the model's initial values. Axes and outputs get the\n"
      "short names a table-model body binds by default (alpha, beta, mach, CL, CD, Cm, ...).\n"
      "--grid DWFL+DWFR=-30:30:15 is one axis that moves both inputs together (named DWFL+DWFR).\n"
      "The HL-20 tables in data/aero/ were made by scripts/export_hl20_tables.sh.");
  sepsim::cli::MonteCarloOptions montecarlo;
  CLI::App* montecarlo_cmd = sepsim::cli::AddMonteCarloCommand(&app, &montecarlo);
  sepsim::cli::SweepOptions sweep;
  CLI::App* sweep_cmd = sepsim::cli::AddSweepCommand(&app, &sweep);
  sepsim::cli::ReportOptions report;
  CLI::App* report_cmd = sepsim::cli::AddReportCommand(&app, &report);

  app.footer(
      "Examples:\n"
      "  sepsim run problems/nesc/atmos_09_eastward_cannonball.yaml --out out/case09\n"
      "  sepsim run SCENARIO.yaml --set 'bodies.ball.mass=2 slug' --units us\n"
      "  sepsim params SCENARIO.yaml\n"
      "  sepsim optimize problems/examples/design_hinge.yaml --out out/design_hinge\n"
      "  sepsim montecarlo problems/examples/montecarlo_nesc.yaml --out out/mc\n"
      "  sepsim sweep SCENARIO.yaml --vary 'bodies.ball.mass=0.5:1.5:0.25 slug' --out out/sweep\n"
      "  sepsim report out/case09\n"
      "Run 'sepsim COMMAND --help' for a command's options.");

  CLI11_PARSE(app, argc, argv);
  if (verbosity > 0) {
    FLAGS_minloglevel = 0;
    FLAGS_v = verbosity - 1;
  }
  if (*run_cmd || *calibrate_cmd || *optimize_cmd) std::signal(SIGINT, OnInterrupt);
  if (*run_cmd) return sepsim::cli::RunCommand(run);
  if (*params_cmd) return sepsim::cli::ParamsCommand(params);
  if (*calibrate_cmd) return sepsim::cli::CalibrateCommand(calibrate);
  if (*synth_cmd) return sepsim::cli::SynthCommand(synth);
  if (*optimize_cmd) return sepsim::cli::OptimizeCommand(optimize_opt);
  if (*aero_check_cmd) return sepsim::cli::AeroCheckCommand(aero_check);
  if (*aero_export_cmd) return sepsim::cli::AeroExportCommand(aero_export);
  if (*montecarlo_cmd) return sepsim::cli::MonteCarloCommand(montecarlo);
  if (*sweep_cmd) return sepsim::cli::SweepCommand(sweep);
  if (*report_cmd) return sepsim::cli::ReportCommand(report);
  return 2;
}
}  // namespace
