// Calibration outputs: the estimates and covariance tables, the overrides of the calibrated
// values and the report text.
#include <iomanip>
#include <ostream>
#include <sstream>

#include "io/text.h"
#include "optimize/calibrate.h"

namespace sepsim::optimize {

// ---------------------------------------------------------------------------------------
// Outputs.

void WriteEstimatesCsv(const CalibrationResult& result, std::ostream& out,
                       const std::vector<std::string>& comments) {
  for (const std::string& c : comments) out << "# " << c << "\n";
  out << "# estimates in SI units (angles in rad); sigma from the covariance (nan: none)\n";
  out << "path,initial,estimate,sigma,at_bound\n";
  for (const UnknownEstimate& e : result.unknowns)
    out << e.path << "," << io::Num(e.initial, 17) << "," << io::Num(e.estimate, 17) << ","
        << io::Num(e.sigma, 17) << "," << (e.at_bound ? 1 : 0) << "\n";
}

void WriteCovarianceCsv(const CalibrationResult& result, std::ostream& out,
                        const std::vector<std::string>& comments) {
  if (!result.covariance_ok) throw std::logic_error("WriteCovarianceCsv: no covariance");
  for (const std::string& c : comments) out << "# " << c << "\n";
  out << "# covariance of the calibrated unknowns, SI units (rad for angles): header = paths,\n"
         "# then row i = C(i, 0..P-1). Mean (the estimate) and sigma of each path:\n";
  for (const UnknownEstimate& e : result.unknowns)
    out << "#   " << e.path << " mean " << io::Num(e.estimate, 17) << " sigma " << io::Num(e.sigma, 17) << "\n";
  const int P = static_cast<int>(result.unknowns.size());
  for (int j = 0; j < P; ++j) out << (j ? "," : "") << result.unknowns[j].path;
  out << "\n";
  for (int i = 0; i < P; ++i) {
    for (int j = 0; j < P; ++j) out << (j ? "," : "") << io::Num(result.covariance(i, j), 17);
    out << "\n";
  }
}

std::vector<std::string> CalibratedOverrides(
    const CalibrationResult& result, const std::function<std::string(const std::string&)>& unit_of) {
  std::vector<std::string> lines;
  for (const UnknownEstimate& e : result.unknowns) {
    const std::string unit = unit_of ? unit_of(e.path) : "";
    lines.push_back(e.path + "=" + io::Num(e.estimate, 17) + (unit.empty() ? "" : " " + unit));
  }
  return lines;
}

std::string FormatReport(const CalibrationResult& r) {
  std::ostringstream o;
  o << "unknowns (SI):\n";
  size_t w = 4;
  for (const auto& e : r.unknowns) w = std::max(w, e.path.size());
  for (const auto& e : r.unknowns) {
    o << "  " << std::left << std::setw(static_cast<int>(w)) << e.path << std::right << "  "
      << std::setw(14) << io::Num(e.estimate, 8) << " ± " << std::setw(10) << io::Num(e.sigma, 3)
      << "   (start " << io::Num(e.initial, 6) << ")" << (e.at_bound ? "  AT BOUND" : "") << "\n";
  }
  if (!r.unidentifiable.empty()) {
    o << "NOT IDENTIFIABLE:\n";
    for (const auto& m : r.unidentifiable) o << "  " << m << "\n";
  }
  if (!r.covariance_message.empty()) o << r.covariance_message << "\n";
  if (r.covariance_ok && r.unknowns.size() > 1) {
    o << "correlation:\n";
    for (int i = 0; i < r.correlation.rows(); ++i) {
      o << "  ";
      for (int j = 0; j < r.correlation.cols(); ++j) {
        char cell[16];
        std::snprintf(cell, sizeof cell, " %6.3f", r.correlation(i, j));
        o << cell;
      }
      o << "   " << r.unknowns[i].path << "\n";
    }
  }
  o << "fit (RMS of measured − model, SI):\n";
  for (const auto& c : r.channels)
    o << "  " << c.data_set << " / " << c.channel << ": " << io::Num(c.rms_initial, 4) << " → "
      << io::Num(c.rms, 4) << "  (σ " << io::Num(c.sigma, 4) << ", " << c.count << " points)\n";
  o << "chi2 " << io::Num(r.chi2_initial, 6) << " → " << io::Num(r.chi2, 6) << ", dof " << r.dof
    << ", chi2/dof " << io::Num(r.chi2_per_dof, 4) << "\n"
    << "iterations " << r.iterations << (r.converged ? " (converged)" : " (NOT converged)") << ": "
    << r.termination << "\n"
    << "simulations " << r.simulations << " double + " << r.jet_passes << " Jet8, solver "
    << io::Num(r.solve_time, 3) << " s, total " << io::Num(r.total_time, 3) << " s\n";
  return o.str();
}

}  // namespace sepsim::optimize
