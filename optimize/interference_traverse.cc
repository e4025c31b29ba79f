#include "optimize/interference_traverse.h"

#include <cmath>
#include <cstdlib>
#include <stdexcept>

#include "sim/aero/interference.h"
#include "sim/aero/table.h"

namespace sepsim::optimize {
namespace {

class InterferenceTraverse {
 public:
  InterferenceTraverse(const sim::InterferenceProblem& ip, std::string prefix)
      : ip_(ip), prefix_(std::move(prefix)) {
    for (const sim::TableAxis& a : ip_.table->axes) {
      sim::PlacementCoordinate c;
      if (!sim::ParsePlacementCoordinate(a.name, &c))
        throw std::invalid_argument(prefix_ + ": table axis '" + a.name + "' is not a placement coordinate");
      double scale = 1.0;
      const bool angle = c == sim::PlacementCoordinate::kAlpha || c == sim::PlacementCoordinate::kDeltaAlpha;
      if (!sim::AeroUnitScale(angle ? sim::AeroQuantity::kAlpha : sim::AeroQuantity::kMach, a.units, &scale))
        throw std::invalid_argument(prefix_ + ": table axis '" + a.name + "' has units '" + a.units + "'");
      scale_.push_back(scale);
    }
  }

  template <typename T>
  T operator()(const std::string& channel, const TraversePoint& point, const sim::Parameters<T>& P) const {
    const int o = ip_.table->FindOutput(channel);
    if (o < 0)
      throw std::invalid_argument(prefix_ + ": the table has no output '" + channel +
                                  "' (traverse channel at line " + std::to_string(point.line) + ")");
    const sim::GriddedTable& table = ip_.table->outputs[o].table;
    const std::vector<double>& nominal = table.values();
    std::vector<T> values(nominal.begin(), nominal.end());
    // Only the set paths of this output's values (so a path counts as used when read).
    const std::string vp = prefix_ + "." + channel + ".values[";
    for (const auto& [path, value] : P.Values()) {
      if (path.compare(0, vp.size(), vp) != 0) continue;
      char* end = nullptr;
      const long k = std::strtol(path.c_str() + vp.size(), &end, 10);
      if (*end != ']' || end[1] != '\0' || k < 0 || k >= static_cast<long>(values.size())) continue;
      values[k] = P.Get(path, nominal[k]);
    }
    const int d = table.dimension();
    T x[sim::kMaxTableAxes];
    for (int k = 0; k < d; ++k) x[k] = T(point.Get(table.axes()[k].name) * scale_[k]);
    T y(0.0);
    const sim::TableStatus s = table.EvaluateValues(x, values.data(), &y);
    if (!s.ok)
      throw std::invalid_argument(prefix_ + ": traverse point at line " + std::to_string(point.line) + ": " +
                                  s.Message(table.name(), table.axes()));
    // The entry's scale and bias of this output (sim/aero/interference.h): k · table + b.
    const int c = sim::InterferenceOutputIndex(channel);
    y = P.Get(prefix_ + ".scale." + channel, ip_.scale[c]) * y + P.Get(prefix_ + ".bias." + channel, ip_.bias[c]);
    // Blend weight from the placement.
    const bool has_xyz = point.placement.count("dx_over_l") || point.placement.count("dy_over_l") ||
                         point.placement.count("dz_over_l");
    double dist = -1.0;
    if (has_xyz) {
      double d2 = 0.0;
      for (const char* n : {"dx_over_l", "dy_over_l", "dz_over_l"}) {
        const auto it = point.placement.find(n);
        if (it != point.placement.end()) d2 += it->second * it->second;
      }
      dist = std::sqrt(d2);
    } else if (point.placement.count("distance_over_l")) {
      dist = point.Get("distance_over_l");
    }
    if (dist < 0.0) return y;
    const T inner = P.Get(prefix_ + ".blend.inner", ip_.blend_inner);
    const T outer = P.Get(prefix_ + ".blend.outer", ip_.blend_outer);
    return sim::InterferenceWeight(T(dist), inner, outer) * y;
  }

 private:
  sim::InterferenceProblem ip_;
  std::string prefix_;
  std::vector<double> scale_;
};

}  // namespace

std::shared_ptr<const TraverseModel> MakeInterferenceTraverseModel(const sim::Problem& problem,
                                                                   const std::string& body,
                                                                   const std::string& entry) {
  for (const sim::BodyProblem& b : problem.bodies) {
    if (b.name != body) continue;
    for (const sim::InterferenceProblem& ip : b.aero.interference)
      if (ip.name == entry) {
        if (!ip.table) throw std::invalid_argument("bodies." + body + ".aero.interference." + entry + ": no table loaded");
        return MakeTraverseModel(InterferenceTraverse(ip, "bodies." + body + ".aero.interference." + entry));
      }
    throw std::invalid_argument("scenario '" + problem.name + "': body '" + body +
                                "' has no interference entry '" + entry + "'");
  }
  throw std::invalid_argument("scenario '" + problem.name + "': no body '" + body + "'");
}

}  // namespace sepsim::optimize
