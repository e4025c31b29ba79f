#include "cli/report_command.h"

#include <fcntl.h>
#include <spawn.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <iostream>
#include <optional>
#include <vector>

#include "cli/montecarlo_command.h"

extern char** environ;

namespace sepsim::cli {

namespace fs = std::filesystem;

namespace {

// The interpreter: Debian's, whose matplotlib and numpy come from apt (scripts/setup.sh);
// SEPSIM_REPORT_PYTHON overrides it (tests, other systems).
std::string Python() {
  const char* p = std::getenv("SEPSIM_REPORT_PYTHON");
  return p && *p ? p : "/usr/bin/python3";
}

// Runs argv[0] with argv (no shell, so no quoting of paths); returns the exit status, or
// -1 if it could not be started or did not exit normally. quiet: stdout/stderr to /dev/null.
int Spawn(const std::vector<std::string>& args, bool quiet) {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  posix_spawn_file_actions_t actions;
  posix_spawn_file_actions_init(&actions);
  if (quiet) {
    posix_spawn_file_actions_addopen(&actions, 1, "/dev/null", O_WRONLY, 0);
    posix_spawn_file_actions_addopen(&actions, 2, "/dev/null", O_WRONLY, 0);
  }
  pid_t pid = 0;
  const int rc = posix_spawn(&pid, argv[0], &actions, nullptr, argv.data(), environ);
  posix_spawn_file_actions_destroy(&actions);
  if (rc != 0) return -1;
  int status = 0;
  if (waitpid(pid, &status, 0) < 0 || !WIFEXITED(status)) return -1;
  return WEXITSTATUS(status);
}

}  // namespace

std::string DetectOutputKind(const std::string& dir) {
  const fs::path d(dir);
  if (fs::exists(d / "result.json") && fs::exists(d / "history.csv")) return "optimize";  // sepsim optimize
  if (fs::exists(d / "sweep.csv")) return "sweep";
  if (fs::exists(d / "samples.csv") && fs::exists(d / "statistics.json")) return "montecarlo";
  if (fs::exists(d / "fit.json") && fs::exists(d / "estimates.csv")) return "calibrate";  // sepsim calibrate
  if (fs::exists(d / "history.csv")) return "run";
  return "";
}

std::string ReportScriptPath() {
  const char* s = std::getenv("SEPSIM_REPORT_SCRIPT");
  if (s && *s) return s;
  return (fs::path(SEPSIM_SOURCE_DIR) / "reports" / "make_report.py").string();
}

CLI::App* AddReportCommand(CLI::App* app, ReportOptions* opt) {
  CLI::App* cmd = app->add_subcommand(
      "report",
      "HTML report with PNG figures of a run, sweep or Monte Carlo folder:\n"
      "writes REPORTDIR/report.html (default OUTDIR/report/)");
  cmd->add_option("outdir", opt->out_dir, "Folder written by sepsim run, sweep or montecarlo")->required();
  cmd->add_option("-o,--out", opt->report_dir, "Report folder (created; default OUTDIR/report)");
  cmd->add_option("--run", opt->run, "A sweep's run (its number K, folder run_K) shown in the 3-D replay\n"
                                     "(default: the first that completed)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--sample", opt->sample,
                  "A Monte Carlo study's sample shown in the 3-D replay (default: the first\n"
                  "re-simulated that completed)")
      ->check(CLI::NonNegativeNumber);
  cmd->add_option("--trails", opt->trails,
                  "Monte Carlo: how many samples (0 … N−1) are re-simulated for the overlaid\n"
                  "trails of the replay (default 50; 0: the replayed sample only)")
      ->check(CLI::NonNegativeNumber);
  cmd->footer(
      "The kind of folder is detected: history.csv (run), sweep.csv (sweep), samples.csv +\n"
      "statistics.json (Monte Carlo). A run's report: relative position, angle of attack,\n"
      "pitch rate, link loads and hinge reactions, clearances and pilot accelerations against\n"
      "time; core-relative time-lapse stills of the outlines and an animated GIF. A sweep's:\n"
      "the summary table and overlaid trajectories per value. A Monte Carlo study's:\n"
      "histograms, scatter against the most influential inputs, running estimates.\n"
      "A calibration's (fit.json + estimates.csv, sepsim calibrate): data vs model before\n"
      "and after, residuals in units of sigma, the correlation matrix of the estimates.\n"
      "A design optimization's (result.json + history.csv): convergence history, the variables,\n"
      "initial vs optimized clearances, angle of attack and link loads, stills of the optimum.\n"
      "A run's and a sweep's report also write replay.html, an interactive 3-D replay (opens\n"
      "from disk: bodies, joints, plumes, trails, time slider, camera presets; a sweep's shows\n"
      "the trails of every run, --run K replayed); it needs the page script that\n"
      "scripts/setup.sh builds with node and npm, and the report says so without it.\n"
      "A Monte Carlo folder keeps no time histories: its report re-simulates samples\n"
      "0 … N−1 (--trails N, default 50) and the replayed one (--sample I) from the study as\n"
      "run (DIR/study.yaml; a sample depends only on the seed and its index) into\n"
      "REPORTDIR/samples/sample_<i>/, checks each against its samples.csv row, and draws\n"
      "their core-relative trails overlaid in the replay, the replayed sample highlighted.\n"
      "Needs Debian's /usr/bin/python3 with matplotlib and numpy (python3-pil for the GIF;\n"
      "scripts/setup.sh installs them). Environment: SEPSIM_REPORT_SCRIPT (the script,\n"
      "default SOURCE/reports/make_report.py), SEPSIM_REPORT_PYTHON (the interpreter).\n"
      "Exit status: 0 written, 1 could not be made, 2 not a sepsim output folder.\n"
      "Examples:\n"
      "  sepsim run problems/examples/simple_hinge.yaml -o out/hinge && sepsim report out/hinge\n"
      "  sepsim report out/sweep --out out/sweep_report");
  return cmd;
}

int ReportCommand(const ReportOptions& opt) {
  if (!fs::is_directory(opt.out_dir)) {
    std::cerr << "sepsim report: '" << opt.out_dir << "' is not a folder\n";
    return 2;
  }
  const std::string kind = DetectOutputKind(opt.out_dir);
  if (kind.empty()) {
    std::cerr << "sepsim report: '" << opt.out_dir
              << "' is not a sepsim output folder: it has none of history.csv (sepsim run), "
                 "sweep.csv (sepsim sweep), samples.csv + statistics.json (sepsim montecarlo), "
                 "fit.json + estimates.csv (sepsim calibrate)\n";
    return 2;
  }
  const std::string python = Python();
  if (::access(python.c_str(), X_OK) != 0) {
    std::cerr << "sepsim report: " << python
              << " not found: the report needs Debian's Python 3 with matplotlib "
                 "(apt-get install python3-matplotlib python3-numpy python3-pil; see scripts/setup.sh)\n";
    return 1;
  }
  if (Spawn({python, "-c", "import matplotlib, numpy"}, true) != 0) {
    std::cerr << "sepsim report: " << python
              << " has no matplotlib/numpy (apt-get install python3-matplotlib python3-numpy "
                 "python3-pil; see scripts/setup.sh)\n";
    return 1;
  }
  const std::string script = ReportScriptPath();
  if (!fs::exists(script)) {
    std::cerr << "sepsim report: report script '" << script
              << "' not found (set SEPSIM_REPORT_SCRIPT to reports/make_report.py of the sources)\n";
    return 1;
  }
  std::vector<std::string> args = {python, script, opt.out_dir, "--kind", kind,
                                   "--version", std::string("sepsim ") + SEPSIM_VERSION};
  if (opt.run >= 0 && kind != "sweep") {
    std::cerr << "sepsim report: --run chooses a sweep's run; '" << opt.out_dir << "' is a " << kind
              << " folder" << (kind == "montecarlo" ? " (a sample: --sample I)" : "") << "\n";
    return 2;
  }
  if (opt.sample >= 0 && kind != "montecarlo") {
    std::cerr << "sepsim report: --sample chooses a Monte Carlo study's sample; '" << opt.out_dir
              << "' is a " << kind << " folder\n";
    return 2;
  }
  if (kind == "montecarlo" && fs::exists(fs::path(opt.out_dir) / "study.yaml")) {
    // The samples' runs, re-simulated for the replay and its trails.
    const fs::path report_dir = opt.report_dir.empty() ? fs::path(opt.out_dir) / "report" : fs::path(opt.report_dir);
    const fs::path root = report_dir / "samples";
    std::error_code ec;
    fs::remove_all(root, ec);  // runs of an earlier report must not be mistaken for these
    const std::optional<std::vector<uint64_t>> written =
        WriteSampleRuns((fs::path(opt.out_dir) / "study.yaml").string(),
                        opt.sample >= 0 ? std::optional<uint64_t>(opt.sample) : std::nullopt,
                        static_cast<uint64_t>(opt.trails), root);
    if (!written) return 2;
    std::printf("re-simulated %zu Monte Carlo samples for the replay into %s\n", written->size(),
                root.string().c_str());
    std::fflush(stdout);
    if (opt.sample >= 0) {
      args.push_back("--run");
      args.push_back(std::to_string(opt.sample));
    }
  }
  if (opt.run >= 0) {
    args.push_back("--run");
    args.push_back(std::to_string(opt.run));
  }
  if (!opt.report_dir.empty()) {
    args.push_back("--out");
    args.push_back(opt.report_dir);
  }
  const int status = Spawn(args, false);
  if (status < 0) {
    std::cerr << "sepsim report: could not run " << python << " " << script << "\n";
    return 1;
  }
  return status == 0 ? 0 : status == 2 ? 2 : 1;
}

}  // namespace sepsim::cli
