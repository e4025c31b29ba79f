// The files of a finished Monte Carlo study: the per-sample table, statistics.json and its
// CSV views.
#include <filesystem>
#include <string>

#include "io/text.h"
#include "io/atomic_write.h"
#include "optimize/montecarlo_study.h"

namespace sepsim::optimize {

namespace fs = std::filesystem;

namespace {

std::string JsonNum(const nlohmann::json& j) {
  return j.is_number() ? FormatExact(j.get<double>()) : std::string("nan");
}

}  // namespace

void WriteStudyOutputs(const Study& study, const std::map<uint64_t, SampleRecord>& records,
                       const std::string& out_dir) {
  WriteStudyOutputs(
      study,
      [&records](const RecordVisitor& visit) {
        for (const auto& [index, record] : records) visit(record);
      },
      out_dir, kExactStatisticsSamples);
}

nlohmann::json WriteStudyOutputs(const Study& study, const RecordSource& records,
                                 const std::string& out_dir, uint64_t exact_samples) {
  const fs::path dir(out_dir);
  WriteSampleTable((dir / "samples.csv").string(), study.Columns(), records);
  const nlohmann::json s = StudyStatistics(study, records, exact_samples);
  io::WriteFileAtomic(dir / "statistics.json", s.dump(2) + "\n");

  std::string csv = "kind,name,count,missing,mean,sigma,min";
  for (const auto& [name, p] : StudyPercentiles()) csv += "," + name;
  csv += ",max\n";
  auto row = [&](const std::string& kind, const std::string& name, const nlohmann::json& m) {
    csv += kind + "," + io::CsvField(name) + "," + std::to_string(m["count"].get<size_t>()) + "," +
           std::to_string(m["missing"].get<size_t>()) + "," + JsonNum(m["mean"]) + "," +
           JsonNum(m["sigma"]) + "," + JsonNum(m["min"]);
    for (const auto& [pname, p] : StudyPercentiles()) csv += "," + JsonNum(m["percentiles"][pname]);
    csv += "," + JsonNum(m["max"]) + "\n";
  };
  for (const std::string& p : study.inputs) row("input", p, s["inputs"][p]);
  for (const std::string& f : study.figures) row("figure", f, s["figures"][f]);
  io::WriteFileAtomic(dir / "statistics.csv", csv);

  std::string prob =
      "name,condition,events,trials,estimate,wilson_95_lower,wilson_95_upper,"
      "clopper_pearson_95_lower,clopper_pearson_95_upper\n";
  auto prow = [&](const std::string& name, const std::string& condition, const nlohmann::json& p) {
    prob += io::CsvField(name) + "," + io::CsvField(condition) + "," +
            std::to_string(p["events"].get<size_t>()) + "," +
            std::to_string(p["trials"].get<size_t>()) + "," + JsonNum(p["estimate"]) + "," +
            JsonNum(p["wilson_95"][0]) + "," + JsonNum(p["wilson_95"][1]) + "," +
            JsonNum(p["clopper_pearson_95"][0]) + "," + JsonNum(p["clopper_pearson_95"][1]) + "\n";
  };
  prow("failed_samples", "sample failed", s["failed_samples"]);
  for (const Condition& c : study.probabilities) prow(c.name, c.text, s["probabilities"][c.name]);
  io::WriteFileAtomic(dir / "probabilities.csv", prob);

  std::string sens = "figure";
  for (const std::string& p : study.inputs) sens += "," + io::CsvField(p);
  sens += "\n";
  for (const std::string& f : study.figures) {
    sens += io::CsvField(f);
    for (const std::string& p : study.inputs) sens += "," + JsonNum(s["figures"][f]["spearman"][p]);
    sens += "\n";
  }
  io::WriteFileAtomic(dir / "sensitivity.csv", sens);

  std::string conv = "statistic,name,count,value,lower,upper\n";
  for (const std::string& f : study.figures) {
    const nlohmann::json& c = s["convergence"]["figures"][f];
    for (size_t k = 0; k < c["count"].size(); ++k) {
      const std::string n = std::to_string(c["count"][k].get<size_t>());
      conv += "mean," + io::CsvField(f) + "," + n + "," + JsonNum(c["mean"][k]) + ",,\n";
      conv += "sigma," + io::CsvField(f) + "," + n + "," + JsonNum(c["sigma"][k]) + ",,\n";
    }
  }
  for (const Condition& c : study.probabilities) {
    const nlohmann::json& p = s["convergence"]["probabilities"][c.name];
    for (size_t k = 0; k < p["count"].size(); ++k) {
      conv += "probability," + io::CsvField(c.name) + "," + std::to_string(p["count"][k].get<size_t>()) +
              "," + JsonNum(p["estimate"][k]) + "," + JsonNum(p["wilson_95_lower"][k]) + "," +
              JsonNum(p["wilson_95_upper"][k]) + "\n";
    }
  }
  io::WriteFileAtomic(dir / "convergence.csv", conv);
  return s;
}

}  // namespace sepsim::optimize
