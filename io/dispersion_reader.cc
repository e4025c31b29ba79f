#include "io/dispersion_reader.h"

#include <algorithm>
#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

#include "io/text.h"
#include "io/units.h"

namespace sepsim::io {

namespace {


const std::vector<std::string>& DistributionNames() {
  static const std::vector<std::string> names = {
      "normal", "uniform", "truncated_normal", "discrete", "multivariate_normal", "derived"};
  return names;
}

std::string Format(double x) {
  std::ostringstream s;
  s.precision(6);
  s << x;
  return s.str();
}

// Probability that a truncated normal's sample exhausts its redraws; above this the reader
// rejects the window (a study of 1e6 samples then fails a sample with probability ≤ 1e-3).
constexpr double kMaxRedrawFailureProbability = 1e-9;

// A scalar quantity as written, before its dimension is known.
struct RawQuantity {
  std::string text;
  YAML::Mark mark;
  std::string path;
};

// Reads the parameters of one entry, resolving one dimension for all its quantities.
class EntryReader {
 public:
  EntryReader(ReadContext* context, const std::string& name, const YAML::Node& params,
              const std::string& params_path, const PathLookup& lookup)
      : context_(context),
        name_(name),
        reader_(context, params, params_path),
        lookup_(lookup) {}

  MapReader& reader() { return reader_; }
  ReadContext* context() { return context_; }

  // Picks `base` or `base_delta`; records whether the entry is relative. Returns the key
  // used, or "" if neither is present.
  std::string LocationKey(const std::string& base) {
    const bool absolute = reader_.Has(base);
    const bool delta = reader_.Has(base + "_delta");
    if (absolute && delta) {
      reader_.Error(base, ChildPath(reader_.path(), base) + ": give " + base + " or " + base +
                              "_delta, not both");
      return base;
    }
    if (!absolute && !delta) return "";
    const int mode = delta ? 1 : 0;
    if (relative_mode_ >= 0 && relative_mode_ != mode) {
      reader_.Error(delta ? base + "_delta" : base,
                    ChildPath(reader_.path(), delta ? base + "_delta" : base) +
                        ": mixes absolute and _delta (relative to the nominal) keys; use one "
                        "convention in an entry");
    }
    relative_mode_ = mode;
    return delta ? base + "_delta" : base;
  }
  bool relative() const { return relative_mode_ == 1; }

  // Registers a scalar quantity of the entry's dimension (parsed by Resolve()).
  int Scalar(const std::string& key, bool required) {
    if (key.empty() || !reader_.Has(key)) {
      if (required && !key.empty()) reader_.MissingKey(key);
      return -1;
    }
    return AddRaw(reader_.Node(key), ChildPath(reader_.path(), key));
  }
  int AddRaw(const YAML::Node& node, const std::string& path) {
    if (!node.IsScalar()) {
      context_->Error(node.Mark(), path, path + ": expected a quantity such as '10 kg'");
      return -1;
    }
    raws_.push_back({node.Scalar(), node.Mark(), path});
    return static_cast<int>(raws_.size()) - 1;
  }
  // Registers a list of quantities; returns their raw indices (empty on error).
  std::vector<int> List(const std::string& key, bool required) {
    std::vector<int> out;
    if (key.empty() || !reader_.Has(key)) {
      if (required && !key.empty()) reader_.MissingKey(key);
      return out;
    }
    const YAML::Node node = reader_.Node(key);
    const std::string path = ChildPath(reader_.path(), key);
    if (!node.IsSequence() || node.size() == 0) {
      context_->Error(node.Mark(), path, path + ": expected a non-empty list");
      return out;
    }
    for (size_t i = 0; i < node.size(); ++i) {
      out.push_back(AddRaw(node[i], path + "[" + std::to_string(i) + "]"));
    }
    return out;
  }

  // Decides the dimension of the entry and parses every registered quantity.
  void Resolve() {
    std::optional<Dimension> dimension;
    if (lookup_) {
      if (std::optional<PathInfo> info = lookup_(name_)) dimension = info->dimension;
    }
    if (!dimension) {
      std::string first_path;
      for (const RawQuantity& raw : raws_) {
        std::string error;
        std::optional<Quantity> q = ParseAnyQuantity(raw.text, &error);
        if (!q || q->dimension == dim::kDimensionless) continue;
        if (!dimension) {
          dimension = q->dimension;
          first_path = raw.path;
        } else if (q->dimension != *dimension) {
          context_->Error(raw.mark, raw.path,
                          raw.path + ": '" + raw.text + "' is " +
                              DimensionName(q->dimension) + " but " + first_path +
                              " is " + DimensionName(*dimension));
        }
      }
    }
    dimension_ = dimension.value_or(dim::kDimensionless);
    values_.assign(raws_.size(), 0.0);
    ok_.assign(raws_.size(), false);
    for (size_t i = 0; i < raws_.size(); ++i) {
      QuantityOptions options;
      if (dimension_ == dim::kAngle && context_->bare_angle_unit == "rad") {
        options.bare_unit = "rad";
      }
      const QuantityResult r = ParseQuantity(raws_[i].text, dimension_, options);
      if (!r) {
        context_->Error(raws_[i].mark, raws_[i].path, raws_[i].path + ": " + r.error);
        continue;
      }
      values_[i] = *r.value;
      ok_[i] = true;
    }
  }

  const Dimension& dimension() const { return dimension_; }
  bool ok(int i) const { return i >= 0 && ok_[i]; }
  double value(int i, double fallback = 0.0) const { return ok(i) ? values_[i] : fallback; }
  const RawQuantity& raw(int i) const { return raws_[i]; }
  bool all_ok(const std::vector<int>& indices) const {
    return !indices.empty() &&
           std::all_of(indices.begin(), indices.end(), [&](int i) { return ok(i); });
  }
  std::vector<double> values(const std::vector<int>& indices) const {
    std::vector<double> out;
    for (int i : indices) out.push_back(value(i));
    return out;
  }

 private:
  ReadContext* context_;
  std::string name_;
  MapReader reader_;
  const PathLookup& lookup_;
  int relative_mode_ = -1;  // -1 unknown, 0 absolute, 1 relative
  std::vector<RawQuantity> raws_;
  std::vector<double> values_;
  std::vector<bool> ok_;
  Dimension dimension_;
};

// A plain number (dimensionless), e.g. a weight or a covariance entry.
std::optional<double> ReadNumber(ReadContext* context, const YAML::Node& node,
                                 const std::string& path) {
  if (!node.IsScalar()) {
    context->Error(node.Mark(), path, path + ": expected a number");
    return std::nullopt;
  }
  const QuantityResult r = ParseQuantity(node.Scalar(), dim::kDimensionless);
  if (!r) {
    context->Error(node.Mark(), path, path + ": " + r.error);
    return std::nullopt;
  }
  return r.value;
}

// Numeric matrix from a text file: rows of numbers separated by commas, spaces or tabs;
// '#' starts a comment; an optional first row of path names must equal `paths`.
std::string ReadMatrixFile(const std::string& file, const std::vector<std::string>& paths,
                           Eigen::MatrixXd* matrix) {
  std::ifstream in(file);
  if (!in) return "cannot open covariance file '" + file + "'";
  std::vector<std::vector<double>> rows;
  std::string line;
  int line_number = 0;
  bool header_seen = false;
  while (std::getline(in, line)) {
    ++line_number;
    line = line.substr(0, line.find('#'));
    std::replace(line.begin(), line.end(), ',', ' ');
    std::istringstream fields(line);
    std::vector<std::string> tokens;
    for (std::string t; fields >> t;) tokens.push_back(t);
    if (tokens.empty()) continue;
    std::vector<double> row;
    bool numeric = true;
    for (const std::string& t : tokens) {
      char* end = nullptr;
      const double v = std::strtod(t.c_str(), &end);
      if (end == t.c_str() || *end != '\0') {
        numeric = false;
        break;
      }
      row.push_back(v);
    }
    if (!numeric) {
      if (rows.empty() && !header_seen) {
        header_seen = true;
        if (tokens != paths) {
          return file + ":" + std::to_string(line_number) +
                 ": header names do not match the entry's paths (same names, same order)";
        }
        continue;
      }
      return file + ":" + std::to_string(line_number) + ": expected numbers";
    }
    rows.push_back(std::move(row));
  }
  const size_t n = paths.size();
  if (rows.size() != n) {
    return file + ": expected " + std::to_string(n) + " rows, found " +
           std::to_string(rows.size());
  }
  matrix->resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  for (size_t i = 0; i < n; ++i) {
    if (rows[i].size() != n) {
      return file + ": row " + std::to_string(i + 1) + " has " +
             std::to_string(rows[i].size()) + " numbers, expected " + std::to_string(n);
    }
    for (size_t j = 0; j < n; ++j) (*matrix)(i, j) = rows[i][j];
  }
  return "";
}

std::string JoinDirectory(const std::string& base_dir, const std::string& file) {
  if (file.empty() || file[0] == '/' || base_dir.empty() || base_dir == ".") return file;
  return base_dir + "/" + file;
}

struct DerivedReference {
  std::string path;
  YAML::Mark mark;
  std::string where;
  size_t entry;  // index of the derived entry that refers to `path`
};

// Registers a path as dispersed by an entry; false (with an error) if it already is, or is
// not a scenario path.
using ClaimPath = std::function<bool(const std::string& path, const YAML::Mark& mark,
                                     const std::string& where, size_t entry_index)>;

// normal: mean (or mean_delta) and sigma.
bool ReadNormal(EntryReader& e, const std::string& params_path, Dispersion& d) {
  MapReader& r = e.reader();
  bool ok = true;
  const std::string mean_key = e.LocationKey("mean");
  if (mean_key.empty()) r.MissingKey("mean' or 'mean_delta");
  const int mean = e.Scalar(mean_key, false);
  const int sigma = e.Scalar("sigma", true);
  e.Resolve();
  NormalDistribution n;
  n.mean = e.value(mean);
  n.sigma = e.value(sigma);
  ok = e.ok(mean) && e.ok(sigma);
  if (e.ok(sigma) && n.sigma < 0.0) {
    r.Error("sigma", params_path + ".sigma: must be ≥ 0");
    ok = false;
  }
  d.distribution = n;
  return ok;
}

// uniform: lower and upper (or their _delta).
bool ReadUniform(ReadContext* context, EntryReader& e, const std::string& params_path,
                 Dispersion& d) {
  MapReader& r = e.reader();
  bool ok = true;
  const std::string lower_key = e.LocationKey("lower");
  const std::string upper_key = e.LocationKey("upper");
  if (lower_key.empty()) r.MissingKey("lower' or 'lower_delta");
  if (upper_key.empty()) r.MissingKey("upper' or 'upper_delta");
  const int lower = e.Scalar(lower_key, false);
  const int upper = e.Scalar(upper_key, false);
  e.Resolve();
  UniformDistribution u{e.value(lower), e.value(upper)};
  ok = e.ok(lower) && e.ok(upper);
  if (ok && !(u.lower <= u.upper)) {
    context->Error(e.raw(upper).mark, params_path,
                   params_path + ": upper (" + Format(u.upper) + ") is below lower (" +
                       Format(u.lower) + ") [SI]");
    ok = false;
  }
  d.distribution = u;
  return ok;
}

// truncated_normal: mean, sigma, the window [lower, upper] and max_redraws.
bool ReadTruncatedNormal(ReadContext* context, EntryReader& e, const YAML::Node& params,
                         const std::string& params_path,
                         const std::function<double(double)>& normal_cdf, Dispersion& d) {
  MapReader& r = e.reader();
  bool ok = true;
  int location[3] = {-1, -1, -1};
  const char* location_names[3] = {"mean", "lower", "upper"};
  for (int k = 0; k < 3; ++k) {
    const std::string key = e.LocationKey(location_names[k]);
    if (key.empty()) {
      r.MissingKey(std::string(location_names[k]) + "' or '" + location_names[k] + "_delta");
    }
    location[k] = e.Scalar(key, false);
  }
  const int mean = location[0], lower = location[1], upper = location[2];
  const int sigma = e.Scalar("sigma", true);
  TruncatedNormalDistribution t;
  t.max_redraws = static_cast<int>(r.Integer("max_redraws", 1000, 0, 1000000000));
  e.Resolve();
  t.mean = e.value(mean);
  t.sigma = e.value(sigma);
  t.lower = e.value(lower);
  t.upper = e.value(upper);
  ok = e.ok(mean) && e.ok(sigma) && e.ok(lower) && e.ok(upper);
  if (ok && !(t.sigma > 0.0)) {
    r.Error("sigma", params_path + ".sigma: must be > 0");
    ok = false;
  }
  if (ok && !(t.lower < t.upper)) {
    context->Error(e.raw(upper).mark, params_path,
                   params_path + ": upper (" + Format(t.upper) + ") must exceed lower (" +
                       Format(t.lower) + ") [SI]");
    ok = false;
  }
  if (ok && normal_cdf) {
    const double p = normal_cdf((t.upper - t.mean) / t.sigma) -
                     normal_cdf((t.lower - t.mean) / t.sigma);
    const double fail = std::pow(1.0 - p, t.max_redraws + 1.0);
    if (!(fail <= kMaxRedrawFailureProbability)) {
      context->Error(params.Mark(), params_path,
                     params_path + ": the window holds only " + Format(p) +
                         " of the normal; with " + std::to_string(t.max_redraws + 1) +
                         " draws a sample fails with probability " + Format(fail) +
                         " (limit 1e-9): widen the window or raise max_redraws");
      ok = false;
    }
  }
  d.distribution = t;
  return ok;
}

// discrete: values (or values_delta) and optional weights.
bool ReadDiscrete(ReadContext* context, EntryReader& e, const std::string& params_path,
                  Dispersion& d) {
  MapReader& r = e.reader();
  bool ok = true;
  const std::string values_key = e.LocationKey("values");
  if (values_key.empty()) r.MissingKey("values' or 'values_delta");
  const std::vector<int> values = e.List(values_key, false);
  e.Resolve();
  DiscreteDistribution c;
  ok = e.all_ok(values);
  c.values = e.values(values);
  if (r.Has("weights")) {
    const YAML::Node w = r.Node("weights");
    const std::string wpath = params_path + ".weights";
    if (!w.IsSequence() || w.size() != values.size()) {
      r.Error("weights", wpath + ": expected a list of " + std::to_string(values.size()) +
                             " weights, one per value");
      ok = false;
    } else {
      double total = 0.0;
      for (size_t i = 0; i < w.size(); ++i) {
        const std::string ipath = wpath + "[" + std::to_string(i) + "]";
        std::optional<double> x = ReadNumber(context, w[i], ipath);
        if (!x) {
          ok = false;
          continue;
        }
        if (!(*x >= 0.0) || !std::isfinite(*x)) {
          context->Error(w[i].Mark(), ipath, ipath + ": a weight must be ≥ 0");
          ok = false;
        }
        total += *x;
        c.weights.push_back(*x);
      }
      if (ok && !(total > 0.0)) {
        r.Error("weights", wpath + ": the weights sum to zero");
        ok = false;
      }
    }
  } else {
    c.weights.assign(values.size(), 1.0);
  }
  d.distribution = c;
  return ok;
}

// multivariate_normal's mean: one quantity per path, each of its own path's dimension.
void ReadMeanVector(ReadContext* context, EntryReader& e, const std::string& params_path,
                    const PathLookup& lookup, MultivariateNormalDistribution& m, bool& ok) {
  MapReader& r = e.reader();
  const size_t n = m.paths.size();
  const std::string mean_key = e.LocationKey("mean");
  m.mean = Eigen::VectorXd::Zero(static_cast<Eigen::Index>(n));
  if (mean_key.empty()) {
    r.MissingKey("mean' or 'mean_delta");
    ok = false;
  } else if (ok) {
    const YAML::Node mean = r.Node(mean_key);
    const std::string mpath = params_path + "." + mean_key;
    if (!mean.IsSequence() || mean.size() != n) {
      r.Error(mean_key, mpath + ": expected a list of " + std::to_string(n) +
                            " values, one per path");
      ok = false;
    } else {
      for (size_t i = 0; i < n; ++i) {
        const std::string ipath = mpath + "[" + std::to_string(i) + "]";
        std::optional<Dimension> dim;
        if (lookup) {
          if (std::optional<PathInfo> info = lookup(m.paths[i])) dim = info->dimension;
        }
        if (!mean[i].IsScalar()) {
          context->Error(mean[i].Mark(), ipath, ipath + ": expected a quantity");
          ok = false;
          continue;
        }
        std::string error;
        if (!dim) {
          std::optional<Quantity> q = ParseAnyQuantity(mean[i].Scalar(), &error);
          if (!q) {
            context->Error(mean[i].Mark(), ipath, ipath + ": " + error);
            ok = false;
            continue;
          }
          dim = q->dimension;
        }
        const QuantityResult q = ParseQuantity(mean[i].Scalar(), *dim);
        if (!q) {
          context->Error(mean[i].Mark(), ipath, ipath + ": " + q.error);
          ok = false;
          continue;
        }
        m.mean(static_cast<Eigen::Index>(i)) = *q.value;
      }
    }
  }
}

// multivariate_normal's units: the factor to SI of each path's covariance entries (1 when
// there are no units).
std::vector<double> ReadUnitFactors(ReadContext* context, MapReader& r,
                                    const std::string& params_path, const PathLookup& lookup,
                                    const MultivariateNormalDistribution& m, bool& ok) {
  const size_t n = m.paths.size();
  std::vector<double> unit_factor(n, 1.0);
  if (r.Has("units") && ok) {
    const YAML::Node units = r.Node("units");
    if (!units.IsSequence() || units.size() != n) {
      r.Error("units", params_path + ".units: expected " + std::to_string(n) +
                           " unit expressions, one per path");
      ok = false;
    } else {
      for (size_t i = 0; i < n; ++i) {
        const std::string ipath = params_path + ".units[" + std::to_string(i) + "]";
        std::string error;
        std::optional<Unit> u =
            units[i].IsScalar() ? ParseUnit(units[i].Scalar(), &error) : std::nullopt;
        if (!u) {
          context->Error(units[i].Mark(), ipath,
                         ipath + ": " + (error.empty() ? "expected a unit" : error));
          ok = false;
          continue;
        }
        if (lookup) {
          std::optional<PathInfo> info = lookup(m.paths[i]);
          if (info && info->dimension && *info->dimension != u->dimension) {
            context->Error(units[i].Mark(), ipath,
                           ipath + ": '" + units[i].Scalar() + "' is " +
                               DimensionName(u->dimension) + " but " + m.paths[i] +
                               " is " + DimensionName(*info->dimension));
            ok = false;
          }
        }
        unit_factor[i] = u->factor;
      }
    }
  }
  return unit_factor;
}

// multivariate_normal's covariance (in the entry's units), from the entry or from a file.
// @return whether the entry gives the matrix itself (else the file)
bool ReadCovariance(ReadContext* context, MapReader& r, const YAML::Node& params,
                    const std::string& params_path, const std::string& base_dir,
                    MultivariateNormalDistribution& m, bool& ok) {
  const size_t n = m.paths.size();
  const bool has_matrix = r.Has("covariance"), has_file = r.Has("covariance_file");
  if (has_matrix == has_file) {
    context->Error(params.Mark(), params_path,
                   params_path + ": give exactly one of covariance and covariance_file");
    ok = false;
  } else if (ok && has_matrix) {
    const YAML::Node c = r.Node("covariance");
    const std::string cpath = params_path + ".covariance";
    m.covariance.resize(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
    if (!c.IsSequence() || c.size() != n) {
      r.Error("covariance", cpath + ": expected " + std::to_string(n) + " rows of " +
                                std::to_string(n) + " numbers");
      ok = false;
    } else {
      for (size_t i = 0; i < n && ok; ++i) {
        if (!c[i].IsSequence() || c[i].size() != n) {
          context->Error(c[i].Mark(), cpath,
                         cpath + "[" + std::to_string(i) + "]: expected a row of " +
                             std::to_string(n) + " numbers");
          ok = false;
          break;
        }
        for (size_t j = 0; j < n; ++j) {
          std::optional<double> x = ReadNumber(
              context, c[i][j], cpath + "[" + std::to_string(i) + "][" + std::to_string(j) + "]");
          if (!x) {
            ok = false;
            continue;
          }
          m.covariance(i, j) = *x;
        }
      }
    }
  } else if (ok && has_file) {
    const YAML::Node f = r.Node("covariance_file");
    const std::string file = JoinDirectory(base_dir, f.IsScalar() ? f.Scalar() : "");
    const std::string error = ReadMatrixFile(file, m.paths, &m.covariance);
    if (!error.empty()) {
      r.Error("covariance_file", params_path + ".covariance_file: " + error);
      ok = false;
    }
  }
  return has_matrix;
}

// multivariate_normal: paths, mean, optional units and a covariance (matrix or file).
bool ReadMultivariateNormal(ReadContext* context, EntryReader& e, const YAML::Node& params,
                            const std::string& params_path, const PathLookup& lookup,
                            const std::string& base_dir, size_t entry_index,
                            const ClaimPath& claim, const DispersionDrawRules& rules,
                            Dispersion& d) {
  MapReader& r = e.reader();
  bool ok = true;
  MultivariateNormalDistribution m;
  const YAML::Node paths = r.Node("paths");
  if (!r.Has("paths")) {
    r.MissingKey("paths");
    ok = false;
  } else if (!paths.IsSequence() || paths.size() == 0) {
    r.Error("paths", params_path + ".paths: expected a non-empty list of dotted paths");
    ok = false;
  } else {
    for (size_t i = 0; i < paths.size(); ++i) {
      const std::string p = paths[i].IsScalar() ? paths[i].Scalar() : "";
      if (p.empty()) {
        context->Error(paths[i].Mark(), params_path + ".paths",
                       params_path + ".paths[" + std::to_string(i) + "]: expected a path");
        ok = false;
      }
      m.paths.push_back(p);
    }
  }
  const size_t n = m.paths.size();
  ReadMeanVector(context, e, params_path, lookup, m, ok);
  const std::vector<double> unit_factor = ReadUnitFactors(context, r, params_path, lookup, m, ok);
  const bool has_matrix = ReadCovariance(context, r, params, params_path, base_dir, m, ok);
  if (ok) {
    for (size_t i = 0; i < n; ++i) {
      for (size_t j = 0; j < n; ++j) m.covariance(i, j) *= unit_factor[i] * unit_factor[j];
    }
    const std::string error = rules.factor_covariance ? rules.factor_covariance(&m) : "";
    if (!error.empty()) {
      r.Error(has_matrix ? "covariance" : "covariance_file", params_path + ": " + error);
      ok = false;
    }
  }
  for (size_t i = 0; i < n && ok; ++i) {
    ok = claim(m.paths[i], paths[i].Mark(), params_path + ".paths", entry_index) && ok;
  }
  d.distribution = m;
  return ok;
}

// derived: an offset and linear terms in other dispersed paths (or their deviations).
bool ReadDerived(ReadContext* context, EntryReader& e, const std::string& params_path,
                 const PathLookup& lookup, size_t entry_index,
                 std::vector<DerivedReference>& derived_references, DispersionSpec& spec,
                 Dispersion& d) {
  MapReader& r = e.reader();
  bool ok = true;
  DerivedQuantity q;
  const int offset = e.Scalar(e.LocationKey("offset"), false);
  // Coefficients have the dimension target / source: parsed after Resolve().
  struct PendingTerm {
    YAML::Node coefficient;
    std::string coefficient_path;
    std::string source;
  };
  std::vector<PendingTerm> pending;
  const YAML::Node terms = r.Node("terms");
  const std::string tpath = params_path + ".terms";
  if (!r.Has("terms")) {
    r.MissingKey("terms");
    ok = false;
  } else if (!terms.IsSequence() || terms.size() == 0) {
    r.Error("terms", tpath + ": expected a list of {path: P, coefficient: c} terms");
    ok = false;
  } else {
    for (size_t i = 0; i < terms.size(); ++i) {
      const std::string ipath = tpath + "[" + std::to_string(i) + "]";
      MapReader term(context, terms[i], ipath);
      LinearTerm t;
      const bool by_value = term.Has("path"), by_deviation = term.Has("deviation_of");
      if (by_value == by_deviation) {
        context->Error(terms[i].Mark(), ipath,
                       ipath + ": give exactly one of 'path' and 'deviation_of'");
        ok = false;
        term.Known({"coefficient"});
        term.CheckUnknownKeys();
        continue;
      }
      t.deviation = by_deviation;
      const std::string key = by_value ? "path" : "deviation_of";
      t.path = term.String(key, "");
      derived_references.push_back({t.path, term.MarkOf(key), ipath, entry_index});
      if (t.deviation && lookup) {
        if (std::optional<PathInfo> info = lookup(t.path)) spec.nominal[t.path] = info->nominal;
      }
      pending.push_back({term.Node("coefficient"), ipath + ".coefficient", t.path});
      term.CheckUnknownKeys();
      q.terms.push_back(t);
    }
  }
  e.Resolve();
  if (offset >= 0) {
    ok = ok && e.ok(offset);
    q.offset = e.value(offset);
  }
  for (size_t i = 0; i < pending.size(); ++i) {
    const PendingTerm& p = pending[i];
    if (!p.coefficient.IsDefined() || p.coefficient.IsNull()) continue;  // default 1
    if (!p.coefficient.IsScalar()) {
      context->Error(p.coefficient.Mark(), p.coefficient_path,
                     p.coefficient_path + ": expected a number or quantity");
      ok = false;
      continue;
    }
    std::optional<Dimension> source_dimension;
    if (lookup) {
      if (std::optional<PathInfo> info = lookup(p.source)) {
        source_dimension = info->dimension;
      }
    }
    if (source_dimension) {
      const QuantityResult c =
          ParseQuantity(p.coefficient.Scalar(), e.dimension() / *source_dimension);
      if (!c) {
        context->Error(p.coefficient.Mark(), p.coefficient_path,
                       p.coefficient_path + ": " + c.error);
        ok = false;
        continue;
      }
      q.terms[i].coefficient = *c.value;
    } else {
      std::string error;
      std::optional<Quantity> c = ParseAnyQuantity(p.coefficient.Scalar(), &error);
      if (!c) {
        context->Error(p.coefficient.Mark(), p.coefficient_path,
                       p.coefficient_path + ": " + error);
        ok = false;
        continue;
      }
      q.terms[i].coefficient = c->value;
    }
  }
  d.distribution = q;
  return ok;
}

// A derived quantity may use any drawn path and derived paths listed before it.
void CheckDerivedReferences(ReadContext* context,
                            const std::vector<DerivedReference>& derived_references,
                            const std::map<std::string, size_t>& entry_of_path,
                            const DispersionSpec& spec) {
  for (const DerivedReference& ref : derived_references) {
    auto it = entry_of_path.find(ref.path);
    const std::string where = ref.where;
    if (it == entry_of_path.end()) {
      context->Error(ref.mark, where,
                     where + ": '" + ref.path + "' is not a dispersed path of this study");
      continue;
    }
    const Dispersion& source = spec.dispersions[it->second];
    if (std::holds_alternative<DerivedQuantity>(source.distribution) &&
        it->second >= ref.entry) {
      context->Error(ref.mark, where,
                     where + ": '" + ref.path +
                         "' is derived later in the file (or is this entry); list it first");
    }
  }
}

}  // namespace

// ---------------------------------------------------------------------------------- reader

DispersionSpec ReadDispersionSpec(ReadContext* context, const YAML::Node& section,
                                  const std::string& section_path, const PathLookup& lookup,
                                  const std::string& base_dir,
                                  const DispersionDrawRules& rules) {
  DispersionSpec spec;
  if (!section.IsDefined() || section.IsNull()) return spec;
  if (!section.IsMap()) {
    context->Error(section.Mark(), section_path,
                   section_path + ": expected entries 'path: {distribution: parameters}'");
    return spec;
  }
  std::set<std::string> assigned;                  // every path given a value so far
  std::map<uint32_t, std::string> stream_owners;   // stream id → entry name
  std::vector<DerivedReference> derived_references;
  std::map<std::string, size_t> entry_of_path;     // path → index of its entry

  // Registers a path as dispersed; false (with an error) if it is already, or unknown.
  auto claim = [&](const std::string& path, const YAML::Mark& mark, const std::string& where,
                   size_t entry_index) {
    if (!assigned.insert(path).second) {
      context->Error(mark, where, where + ": path '" + path + "' is dispersed twice");
      return false;
    }
    entry_of_path[path] = entry_index;
    if (lookup) {
      std::optional<PathInfo> info = lookup(path);
      if (!info) {
        context->Error(mark, where, where + ": '" + path + "' is not a scenario path");
        return false;
      }
      spec.nominal[path] = info->nominal;
    }
    return true;
  };

  for (YAML::const_iterator it = section.begin(); it != section.end(); ++it) {
    const std::string name = it->first.Scalar();
    const YAML::Mark key_mark = it->first.Mark();
    const YAML::Node value = it->second;
    const std::string entry_path = ChildPath(section_path, name);
    if (!value.IsMap() || value.size() != 1) {
      context->Error(value.IsDefined() ? value.Mark() : key_mark, entry_path,
                     entry_path + ": expected exactly one distribution (normal, uniform, "
                                  "truncated_normal, discrete, multivariate_normal, derived)");
      continue;
    }
    const std::string kind = value.begin()->first.Scalar();
    const YAML::Mark kind_mark = value.begin()->first.Mark();
    const YAML::Node params = value.begin()->second;
    const std::string params_path = ChildPath(entry_path, kind);
    const auto& names = DistributionNames();
    if (std::find(names.begin(), names.end(), kind) == names.end()) {
      std::string message = entry_path + ": unknown distribution '" + kind + "'";
      const std::string guess = ClosestMatch(kind, names);
      if (!guess.empty()) message += "; did you mean '" + guess + "'?";
      context->Error(kind_mark, entry_path, message);
      continue;
    }
    if (!params.IsMap()) {
      context->Error(params.IsDefined() ? params.Mark() : kind_mark, params_path,
                     params_path + ": expected a section of parameters");
      continue;
    }
    const uint32_t id = rules.stream_id ? rules.stream_id(name) : 0;
    if (auto owner = stream_owners.find(id); rules.stream_id && owner != stream_owners.end()) {
      context->Error(key_mark, entry_path,
                     entry_path + ": its stream id collides with '" + owner->second +
                         "' (FNV-1a hash); rename the entry");
      continue;
    }
    stream_owners[id] = name;

    const size_t entry_index = spec.dispersions.size();
    Dispersion d;
    d.name = name;
    EntryReader e(context, name, params, params_path, lookup);
    MapReader& r = e.reader();
    bool ok = true;

    if (kind == "normal") {
      ok = ReadNormal(e, params_path, d);
    } else if (kind == "uniform") {
      ok = ReadUniform(context, e, params_path, d);
    } else if (kind == "truncated_normal") {
      ok = ReadTruncatedNormal(context, e, params, params_path, rules.normal_cdf, d);
    } else if (kind == "discrete") {
      ok = ReadDiscrete(context, e, params_path, d);
    } else if (kind == "multivariate_normal") {
      ok = ReadMultivariateNormal(context, e, params, params_path, lookup, base_dir, entry_index,
                                  claim, rules, d);
    } else {  // derived
      ok = ReadDerived(context, e, params_path, lookup, entry_index, derived_references, spec, d);
    }

    d.relative_to_nominal = e.relative();
    r.CheckUnknownKeys();
    if (!std::holds_alternative<MultivariateNormalDistribution>(d.distribution)) {
      ok = claim(name, key_mark, entry_path, entry_index) && ok;
    }
    if (ok) {
      spec.dispersions.push_back(std::move(d));
    } else {
      // Keep the indices of later entries meaningful for the derived-reference check.
      spec.dispersions.push_back(Dispersion{name, DerivedQuantity{}, false});
    }
  }

  CheckDerivedReferences(context, derived_references, entry_of_path, spec);
  return spec;
}

DispersionSpec LoadDispersionSpec(const std::string& file, const PathLookup& lookup,
                                  const DispersionDrawRules& rules) {
  ReadContext context(file);
  YAML::Node root = LoadYamlFile(file, "the file");
  const size_t slash = file.find_last_of('/');
  const std::string base_dir = slash == std::string::npos ? "." : file.substr(0, slash);
  YAML::Node section = root.IsMap() ? root["dispersions"] : YAML::Node();
  DispersionSpec spec =
      ReadDispersionSpec(&context, section, "dispersions", lookup, base_dir, rules);
  context.ThrowIfErrors();
  return spec;
}

std::vector<std::string> DispersedPaths(const DispersionSpec& spec) {
  std::vector<std::string> out;
  for (const Dispersion& d : spec.dispersions) {
    if (const auto* m = std::get_if<MultivariateNormalDistribution>(&d.distribution)) {
      out.insert(out.end(), m->paths.begin(), m->paths.end());
    } else {
      out.push_back(d.name);
    }
  }
  return out;
}

}  // namespace sepsim::io
