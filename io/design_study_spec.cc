#include "io/design_study_spec.h"

#include <cmath>
#include <utility>

#include "io/text.h"
#include "sim/core/name_table.h"

namespace sepsim::io {

namespace {

const NameTable<DesignAlgorithm>& AlgorithmTable() {
  static const NameTable<DesignAlgorithm> table = {
      {"slsqp", DesignAlgorithm::kSlsqp},         {"mma", DesignAlgorithm::kMma},
      {"cobyla", DesignAlgorithm::kCobyla},       {"nelder_mead", DesignAlgorithm::kNelderMead},
      {"direct_l", DesignAlgorithm::kDirectL},    {"isres", DesignAlgorithm::kIsres},
      {"multistart", DesignAlgorithm::kMultistart}};
  return table;
}

}  // namespace

std::string AlgorithmName(DesignAlgorithm a) { return NameOf(AlgorithmTable(), a); }

bool ParseAlgorithm(const std::string& name, DesignAlgorithm* a) { return ParseName(AlgorithmTable(), name, a); }

std::vector<std::string> AlgorithmNames() {
  std::vector<std::string> names;
  for (const auto& [n, value] : AlgorithmTable()) names.push_back(n);
  return names;
}

std::string FigureSpec::Describe() const {
  std::string s;
  switch (measure) {
    case Measure::kMax:
    case Measure::kMin: {
      s = (measure == Measure::kMax ? "max " : "min ") + channel;
      if (!also.empty()) {
        s = (measure == Measure::kMax ? "max over {" : "min over {") + channel;
        for (const std::string& a : also) s += ", " + a;
        s += "}";
      }
      break;
    }
    case Measure::kFinal: s = "final " + channel; break;
    case Measure::kValueAt: s = channel + " at t = " + io::Num(time) + " s"; break;
    case Measure::kTimeTo:
      s = "time for " + channel + " to reach " + io::Num(value) + " (SI)" +
          (direction > 0 ? " rising" : direction < 0 ? " falling" : "");
      break;
  }
  if (std::isfinite(from) || std::isfinite(to))
    s += " over [" + (std::isfinite(from) ? io::Num(from) : std::string("start")) + ", " +
         (std::isfinite(to) ? io::Num(to) : std::string("end")) + "] s";
  if (!until_event.empty()) s += " until " + until_event;
  return s;
}

}  // namespace sepsim::io
