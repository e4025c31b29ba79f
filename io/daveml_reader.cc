#include "io/daveml_reader.h"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <limits>
#include <map>
#include <sstream>

#include <pugixml.hpp>

#include "io/text.h"

namespace sepsim::io {
namespace {

using sim::DavemlBlock;
using sim::DavemlFunction;
using sim::DavemlInstruction;
using sim::DavemlModel;
using sim::DavemlOp;

// Element name without a namespace prefix ("mathml2:apply" → "apply").
std::string Local(const pugi::xml_node& n) {
  const std::string s = n.name();
  const size_t colon = s.find(':');
  return colon == std::string::npos ? s : s.substr(colon + 1);
}

// All character data directly inside n (comments between numbers are skipped).
std::string Text(const pugi::xml_node& n) {
  std::string s;
  for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling())
    if (c.type() == pugi::node_pcdata || c.type() == pugi::node_cdata) {
      s += c.value();
      s += ' ';
    }
  return s;
}

pugi::xml_node Child(const pugi::xml_node& n, const char* local_name) {
  for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling())
    if (c.type() == pugi::node_element && Local(c) == local_name) return c;
  return {};
}

class Reader {
 public:
  Reader(const std::string& xml, std::string file) : xml_(xml), file_(std::move(file)) {
    for (size_t i = 0; i < xml_.size(); ++i)
      if (xml_[i] == '\n') line_starts_.push_back(i + 1);
  }

  DavemlModel Read() {
    const pugi::xml_parse_result r = doc_.load_buffer(xml_.data(), xml_.size());
    if (!r) Fail(LineOf(r.offset), std::string("malformed XML: ") + r.description());
    const pugi::xml_node root = doc_.document_element();
    if (Local(root) != "DAVEfunc")
      Fail(root, "the root element is <" + std::string(root.name()) + ">, expected <DAVEfunc>");
    m_.file = file_;
    // Pass 1: definitions that others refer to.
    for (pugi::xml_node n : root.children()) {
      if (n.type() != pugi::node_element) continue;
      const std::string e = Local(n);
      if (e == "fileHeader") ReadHeader(n);
      else if (e == "variableDef") ReadVariable(n);
      else if (e == "breakpointDef") ReadBreakpoints(n);
      else if (e == "griddedTableDef") gridded_defs_[Attr(n, "gtID")] = n;
      else if (e == "ungriddedTableDef") ungridded_defs_[Attr(n, "utID")] = n;
    }
    // Pass 2: calculations, functions and check data.
    for (pugi::xml_node n : root.children()) {
      if (n.type() != pugi::node_element) continue;
      const std::string e = Local(n);
      if (e == "variableDef") {
        const pugi::xml_node calc = Child(n, "calculation");
        if (calc) ReadCalculation(n, calc);
      } else if (e == "function") {
        ReadFunction(n);
      } else if (e == "checkData") {
        ReadCheckData(n);
      }
    }
    try {
      m_.Finalize();
    } catch (const std::invalid_argument& e) {
      throw DavemlError(e.what());
    }
    return std::move(m_);
  }

 private:
  int LineOf(ptrdiff_t offset) const {
    if (offset < 0) return 0;
    return static_cast<int>(std::upper_bound(line_starts_.begin(), line_starts_.end(),
                                             static_cast<size_t>(offset)) -
                            line_starts_.begin()) + 1;
  }
  int LineOf(const pugi::xml_node& n) const { return LineOf(n.offset_debug()); }

  [[noreturn]] void Fail(int line, const std::string& message) const {
    std::ostringstream os;
    os << file_;
    if (line > 0) os << ":" << line;
    os << ": ";
    // One line per error: a quoted name from the file may hold line breaks or tabs.
    for (const char c : message) {
      if (c == '\n') os << "\\n";
      else if (c == '\r') os << "\\r";
      else if (c == '\t') os << "\\t";
      else os << c;
    }
    throw DavemlError(os.str());
  }
  [[noreturn]] void Fail(const pugi::xml_node& n, const std::string& message) const {
    Fail(LineOf(n), message);
  }

  std::string Attr(const pugi::xml_node& n, const char* name, bool required = true) const {
    const pugi::xml_attribute a = n.attribute(name);
    if (!a) {
      if (required) Fail(n, "<" + Local(n) + "> has no " + name + " attribute");
      return "";
    }
    return Trim(a.value());
  }

  double Number(const pugi::xml_node& where, const std::string& token) const {
    char* end = nullptr;
    const double v = std::strtod(token.c_str(), &end);
    if (token.empty() || end != token.c_str() + token.size())
      Fail(where, "<" + Local(where) + ">: '" + token + "' is not a number");
    return v;
  }

  std::optional<double> OptNumber(const pugi::xml_node& n, const char* attr) const {
    const std::string s = Attr(n, attr, false);
    if (s.empty()) return std::nullopt;
    return Number(n, s);
  }

  // Numbers separated by commas and/or white space.
  std::vector<double> Numbers(const pugi::xml_node& n) const {
    std::vector<double> out;
    std::string tok;
    const std::string s = Text(n);
    for (size_t i = 0; i <= s.size(); ++i) {
      const char c = i < s.size() ? s[i] : ' ';
      if (c == ',' || c == ';' || std::isspace(static_cast<unsigned char>(c))) {
        if (!tok.empty()) out.push_back(Number(n, tok));
        tok.clear();
      } else {
        tok += c;
      }
    }
    return out;
  }

  void ReadHeader(const pugi::xml_node& n) {
    m_.name = Attr(n, "name", false);
    if (pugi::xml_node v = Child(n, "fileVersion")) m_.file_version = Trim(Text(v));
    if (pugi::xml_node d = Child(n, "description")) m_.description = Trim(Text(d));
  }

  void ReadVariable(const pugi::xml_node& n) {
    sim::DavemlVariable v;
    v.var_id = Attr(n, "varID");
    v.name = Attr(n, "name", false);
    if (v.name.empty()) v.name = v.var_id;
    v.units = Attr(n, "units", false);
    v.initial_value = OptNumber(n, "initialValue");
    v.min_value = OptNumber(n, "minValue");
    v.max_value = OptNumber(n, "maxValue");
    v.is_input = static_cast<bool>(Child(n, "isInput"));
    v.is_output = static_cast<bool>(Child(n, "isOutput"));
    v.is_std_aiaa = static_cast<bool>(Child(n, "isStdAIAA"));
    if (pugi::xml_node d = Child(n, "description")) v.description = Trim(Text(d));
    v.source_line = LineOf(n);
    if (var_index_.count(v.var_id)) Fail(n, "variableDef '" + v.var_id + "' is defined twice");
    var_index_[v.var_id] = static_cast<int>(m_.variables.size());
    m_.variables.push_back(std::move(v));
    m_.num_slots = static_cast<int>(m_.variables.size());
  }

  void ReadBreakpoints(const pugi::xml_node& n) {
    const std::string id = Attr(n, "bpID");
    const pugi::xml_node vals = Child(n, "bpVals");
    if (!vals) Fail(n, "breakpointDef '" + id + "' has no <bpVals>");
    Breakpoints bp;
    bp.values = Numbers(vals);
    bp.units = Attr(n, "units", false);
    bp.line = LineOf(n);
    breakpoints_[id] = bp;
  }

  int Variable(const pugi::xml_node& where, const std::string& id) const {
    const auto it = var_index_.find(id);
    if (it == var_index_.end()) Fail(where, "<" + Local(where) + "> refers to unknown variable '" + id + "'");
    return it->second;
  }

  // ---- MathML ------------------------------------------------------------------------
  int Emit(DavemlBlock* b, DavemlOp op, const std::vector<int>& args, double k = 0.0) {
    DavemlInstruction ins;
    ins.op = op;
    ins.dst = m_.NewTemp();
    ins.arg0 = static_cast<int>(m_.args.size());
    ins.nargs = static_cast<int>(args.size());
    ins.k = k;
    m_.args.insert(m_.args.end(), args.begin(), args.end());
    b->code.push_back(ins);
    return ins.dst;
  }
  int Constant(DavemlBlock* b, double k) {
    const int slot = Emit(b, DavemlOp::kConst, {}, k);
    constants_[slot] = k;
    return slot;
  }

  std::vector<pugi::xml_node> Elements(const pugi::xml_node& n) const {
    std::vector<pugi::xml_node> out;
    for (pugi::xml_node c = n.first_child(); c; c = c.next_sibling())
      if (c.type() == pugi::node_element) out.push_back(c);
    return out;
  }

  int Compile(const pugi::xml_node& n, DavemlBlock* b) {
    const std::string e = Local(n);
    if (e == "ci") {
      const int v = Variable(n, Trim(Text(n)));
      b->reads.push_back(v);
      return v;
    }
    if (e == "cn") {
      const std::vector<pugi::xml_node> kids = Elements(n);
      if (!kids.empty() && Local(kids[0]) == "sep") {  // <cn type="e-notation">m<sep/>e</cn>
        const std::string mant = Trim(n.first_child().value());
        const std::string ex = Trim(kids[0].next_sibling().value());
        return Constant(b, Number(n, mant) * std::pow(10.0, Number(n, ex)));
      }
      return Constant(b, Number(n, Trim(Text(n))));
    }
    if (e == "pi") return Constant(b, M_PI);
    if (e == "exponentiale") return Constant(b, M_E);
    if (e == "true") return Constant(b, 1.0);
    if (e == "false") return Constant(b, 0.0);
    if (e == "piecewise") return CompilePiecewise(n, b);
    if (e == "apply") return CompileApply(n, b);
    if (e == "math") {
      const std::vector<pugi::xml_node> kids = Elements(n);
      if (kids.size() != 1) Fail(n, "<math> must hold exactly one expression");
      return Compile(kids[0], b);
    }
    Fail(n, "unknown MathML element <" + e + "> in " + b->what);
  }

  int CompilePiecewise(const pugi::xml_node& n, DavemlBlock* b) {
    std::vector<int> args;
    bool otherwise = false;
    for (const pugi::xml_node& c : Elements(n)) {
      const std::string e = Local(c);
      const std::vector<pugi::xml_node> kids = Elements(c);
      if (e == "piece") {
        if (otherwise) Fail(c, "<piece> after <otherwise>");
        if (kids.size() != 2) Fail(c, "<piece> needs a value and a condition");
        args.push_back(Compile(kids[0], b));
        args.push_back(Compile(kids[1], b));
      } else if (e == "otherwise") {
        if (kids.size() != 1) Fail(c, "<otherwise> needs one value");
        args.push_back(Compile(kids[0], b));
        otherwise = true;
      } else {
        Fail(c, "unknown MathML element <" + e + "> in <piecewise> of " + b->what);
      }
    }
    return Emit(b, DavemlOp::kPiecewise, args, otherwise ? 1.0 : 0.0);
  }

  int CompileApply(const pugi::xml_node& n, DavemlBlock* b) {
    const std::vector<pugi::xml_node> kids = Elements(n);
    if (kids.empty()) Fail(n, "empty <apply> in " + b->what);
    const pugi::xml_node op = kids[0];
    std::string e = Local(op);
    if (e == "piecewise" && kids.size() == 1) return CompilePiecewise(op, b);
    if (e == "csymbol") {
      const std::string text = Trim(Text(op)) + " " + Attr(op, "definitionURL", false);
      if (text.find("atan2") == std::string::npos)
        Fail(op, "unknown csymbol '" + Trim(Text(op)) + "' in " + b->what + " (only atan2 is known)");
      e = "atan2";
    }
    // Qualifiers (logbase, degree) are not operands.
    std::vector<int> args;
    std::optional<double> logbase, degree;
    for (size_t i = 1; i < kids.size(); ++i) {
      const std::string q = Local(kids[i]);
      if (q == "logbase" || q == "degree") {
        const std::vector<pugi::xml_node> qk = Elements(kids[i]);
        if (qk.size() != 1 || Local(qk[0]) != "cn") Fail(kids[i], "<" + q + "> must hold one <cn>");
        (q == "logbase" ? logbase : degree) = Number(qk[0], Trim(Text(qk[0])));
        continue;
      }
      args.push_back(Compile(kids[i], b));
    }
    const auto need = [&](size_t lo, size_t hi) {
      if (args.size() < lo || args.size() > hi)
        Fail(op, "<" + e + "> takes " + std::to_string(lo) + (hi == lo ? "" : "+") +
                     " operand(s), got " + std::to_string(args.size()) + " in " + b->what);
    };
    static const std::map<std::string, DavemlOp> kUnary = {
        {"sin", DavemlOp::kSin},     {"cos", DavemlOp::kCos},   {"tan", DavemlOp::kTan},
        {"arcsin", DavemlOp::kAsin}, {"arccos", DavemlOp::kAcos}, {"arctan", DavemlOp::kAtan},
        {"abs", DavemlOp::kAbs},     {"exp", DavemlOp::kExp},   {"ln", DavemlOp::kLn},
        {"floor", DavemlOp::kFloor}, {"ceiling", DavemlOp::kCeil}, {"not", DavemlOp::kNot}};
    static const std::map<std::string, DavemlOp> kBinary = {
        {"divide", DavemlOp::kDivide}, {"atan2", DavemlOp::kAtan2}, {"lt", DavemlOp::kLt},
        {"leq", DavemlOp::kLeq},       {"gt", DavemlOp::kGt},       {"geq", DavemlOp::kGeq},
        {"eq", DavemlOp::kEq},         {"neq", DavemlOp::kNeq}};
    static const std::map<std::string, DavemlOp> kNary = {
        {"plus", DavemlOp::kPlus}, {"times", DavemlOp::kTimes}, {"max", DavemlOp::kMax},
        {"min", DavemlOp::kMin},   {"and", DavemlOp::kAnd},     {"or", DavemlOp::kOr},
        {"xor", DavemlOp::kXor}};
    if (auto it = kUnary.find(e); it != kUnary.end()) {
      need(1, 1);
      return Emit(b, it->second, args);
    }
    if (auto it = kBinary.find(e); it != kBinary.end()) {
      need(2, 2);
      return Emit(b, it->second, args);
    }
    if (auto it = kNary.find(e); it != kNary.end()) {
      need(1, 1000000);
      return Emit(b, it->second, args);
    }
    if (e == "minus") {
      need(1, 2);
      return Emit(b, args.size() == 1 ? DavemlOp::kNeg : DavemlOp::kMinus, args);
    }
    if (e == "power") {
      need(2, 2);
      const auto c = constants_.find(args[1]);
      if (c != constants_.end()) return Emit(b, DavemlOp::kPowConst, {args[0]}, c->second);
      return Emit(b, DavemlOp::kPow, args);
    }
    if (e == "log") {
      need(1, 1);
      const int l10 = Emit(b, DavemlOp::kLog10, args);
      if (!logbase || *logbase == 10.0) return l10;
      return Emit(b, DavemlOp::kDivide, {l10, Constant(b, std::log10(*logbase))});
    }
    if (e == "root") {
      need(1, 1);
      if (!degree || *degree == 2.0) return Emit(b, DavemlOp::kSqrt, args);
      return Emit(b, DavemlOp::kPowConst, args, 1.0 / *degree);
    }
    Fail(op, "unknown MathML element <" + e + "> in " + b->what);
  }

  void ReadCalculation(const pugi::xml_node& var, const pugi::xml_node& calc) {
    const std::string id = Attr(var, "varID");
    DavemlBlock b;
    b.variable = var_index_.at(id);
    b.what = "the calculation of '" + id + "'";
    const pugi::xml_node math = Child(calc, "math");
    if (!math) Fail(calc, "<calculation> of '" + id + "' has no <math>");
    const int result = Compile(math, &b);
    DavemlInstruction copy;
    copy.op = DavemlOp::kCopy;
    copy.dst = b.variable;
    copy.arg0 = static_cast<int>(m_.args.size());
    copy.nargs = 1;
    m_.args.push_back(result);
    b.code.push_back(copy);
    m_.blocks.push_back(std::move(b));
  }

  // ---- functions ---------------------------------------------------------------------
  struct Breakpoints {
    std::vector<double> values;
    std::string units;
    int line = 0;
  };
  struct InputRef {
    pugi::xml_node node;
    int variable = -1;
    std::optional<double> min, max;
    std::string extrapolate = "neither";
    std::string interpolate = "linear";
  };

  InputRef ReadInputRef(const pugi::xml_node& n) {
    InputRef r;
    r.node = n;
    r.variable = Variable(n, Attr(n, "varID"));
    r.min = OptNumber(n, "min");
    r.max = OptNumber(n, "max");
    const std::string ex = Attr(n, "extrapolate", false);
    if (!ex.empty()) r.extrapolate = ex;
    const std::string in = Attr(n, "interpolate", false);
    if (!in.empty()) r.interpolate = in;
    if (r.extrapolate != "neither" && r.extrapolate != "min" && r.extrapolate != "max" &&
        r.extrapolate != "both")
      Fail(n, "extrapolate='" + r.extrapolate + "' is not neither, min, max or both");
    return r;
  }

  void ReadFunction(const pugi::xml_node& n) {
    DavemlFunction f;
    f.name = Attr(n, "name", false);
    std::vector<InputRef> refs;
    for (const pugi::xml_node& c : Elements(n))
      if (Local(c) == "independentVarRef" || Local(c) == "independentVarPts") refs.push_back(ReadInputRef(c));
    pugi::xml_node dep = Child(n, "dependentVarRef");
    if (!dep) dep = Child(n, "dependentVarPts");
    if (!dep) Fail(n, "function '" + f.name + "' has no dependentVarRef");
    f.output = Variable(dep, Attr(dep, "varID"));
    if (f.name.empty()) f.name = m_.variables[f.output].var_id;
    if (refs.empty()) Fail(n, "function '" + f.name + "' has no independent variable");
    if (static_cast<int>(refs.size()) > sim::kMaxTableAxes)
      Fail(n, "function '" + f.name + "' has more than " + std::to_string(sim::kMaxTableAxes) + " inputs");

    std::vector<std::vector<double>> axes_bp;
    std::vector<std::string> axes_units;
    std::vector<double> data;
    pugi::xml_node table_node;
    if (Local(dep) == "dependentVarPts") {  // simple 1-D form
      if (refs.size() != 1) Fail(n, "function '" + f.name + "': independentVarPts form needs one input");
      axes_bp.push_back(Numbers(refs[0].node));
      axes_units.push_back("");
      data = Numbers(dep);
      table_node = dep;
    } else {
      const pugi::xml_node defn = Child(n, "functionDefn");
      if (!defn) Fail(n, "function '" + f.name + "' has no functionDefn");
      pugi::xml_node t;
      bool gridded = true;
      for (const pugi::xml_node& c : Elements(defn)) {
        const std::string e = Local(c);
        if (e == "griddedTableRef") {
          const std::string id = Attr(c, "gtID");
          const auto it = gridded_defs_.find(id);
          if (it == gridded_defs_.end()) Fail(c, "function '" + f.name + "': unknown griddedTableDef '" + id + "'");
          t = it->second;
        } else if (e == "griddedTableDef" || e == "griddedTable") {
          t = c;
        } else if (e == "ungriddedTableRef") {
          const std::string id = Attr(c, "utID");
          const auto it = ungridded_defs_.find(id);
          if (it == ungridded_defs_.end()) Fail(c, "function '" + f.name + "': unknown ungriddedTableDef '" + id + "'");
          t = it->second;
          gridded = false;
        } else if (e == "ungriddedTableDef" || e == "ungriddedTable") {
          t = c;
          gridded = false;
        } else if (e != "description" && e != "provenance" && e != "provenanceRef") {
          Fail(c, "function '" + f.name + "': unknown element <" + e + "> in functionDefn");
        }
      }
      if (!t) Fail(defn, "function '" + f.name + "' has no table");
      table_node = t;
      if (!gridded) {
        ReadUngridded(f, refs, t);
        AddFunctionBlock(std::move(f), refs);
        return;
      }
      const pugi::xml_node bprefs = Child(t, "breakpointRefs");
      if (!bprefs) Fail(t, "function '" + f.name + "': table has no breakpointRefs");
      for (const pugi::xml_node& r : Elements(bprefs)) {
        const std::string id = Attr(r, "bpID");
        const auto it = breakpoints_.find(id);
        if (it == breakpoints_.end()) Fail(r, "function '" + f.name + "': unknown breakpoint set '" + id + "'");
        axes_bp.push_back(it->second.values);
        axes_units.push_back(it->second.units);
      }
      const pugi::xml_node dt = Child(t, "dataTable");
      if (!dt) Fail(t, "function '" + f.name + "': table has no dataTable");
      data = Numbers(dt);
    }
    if (axes_bp.size() != refs.size())
      Fail(n, "function '" + f.name + "' has " + std::to_string(refs.size()) +
                  " independent variables but its table has " + std::to_string(axes_bp.size()) + " breakpoint sets");
    // TableInterpolation: linear on all axes, or cubicSpline on all; floor/ceiling/discrete snap.
    int cubic = 0;
    std::vector<sim::TableAxis> axes;
    const double inf = std::numeric_limits<double>::infinity();
    for (size_t k = 0; k < refs.size(); ++k) {
      const InputRef& r = refs[k];
      sim::TableAxis a;
      a.name = m_.variables[r.variable].var_id;
      a.units = axes_units[k];
      a.breakpoints = axes_bp[k];
      DavemlFunction::Input in;
      in.variable = r.variable;
      const std::string& ip = r.interpolate;
      if (ip == "cubicSpline") ++cubic;
      else if (ip == "floor") in.snap = DavemlFunction::Input::Snap::kFloor;
      else if (ip == "ceiling") in.snap = DavemlFunction::Input::Snap::kCeiling;
      else if (ip == "discrete") in.snap = DavemlFunction::Input::Snap::kNearest;
      else if (ip != "linear")
        Fail(r.node, "function '" + f.name + "': interpolate='" + ip + "' is not supported (linear, cubicSpline, floor, ceiling, discrete)");
      const bool ex_lo = r.extrapolate == "min" || r.extrapolate == "both";
      const bool ex_hi = r.extrapolate == "max" || r.extrapolate == "both";
      a.extrapolate_below = ex_lo;
      a.extrapolate_above = ex_hi;
      const double bp0 = a.breakpoints.empty() ? 0.0 : a.breakpoints.front();
      const double bpn = a.breakpoints.empty() ? 0.0 : a.breakpoints.back();
      in.lo = ex_lo ? r.min.value_or(-inf) : (r.min ? std::max(*r.min, bp0) : bp0);
      in.hi = ex_hi ? r.max.value_or(inf) : (r.max ? std::min(*r.max, bpn) : bpn);
      f.inputs.push_back(in);
      axes.push_back(std::move(a));
    }
    if (cubic != 0 && cubic != static_cast<int>(refs.size()))
      Fail(n, "function '" + f.name + "': cubicSpline on some inputs and not others is not supported");
    try {
      f.table = sim::GriddedTable::Create(f.name, std::move(axes), std::move(data),
                                          cubic ? sim::TableInterpolation::kCubic : sim::TableInterpolation::kLinear,
                                          sim::TableOutOfRange::kError);
    } catch (const std::invalid_argument& e) {
      Fail(table_node, e.what());
    }
    AddFunctionBlock(std::move(f), refs);
  }

  void ReadUngridded(DavemlFunction& f, const std::vector<InputRef>& refs, const pugi::xml_node& t) {
    f.gridded = false;
    const size_t d = refs.size();
    for (const InputRef& r : refs) {
      DavemlFunction::Input in;
      in.variable = r.variable;
      in.lo = r.min.value_or(-std::numeric_limits<double>::infinity());
      in.hi = r.max.value_or(std::numeric_limits<double>::infinity());
      f.inputs.push_back(in);
    }
    for (const pugi::xml_node& p : Elements(t)) {
      if (Local(p) != "dataPoint") continue;
      const std::vector<double> v = Numbers(p);
      if (v.size() != d + 1)
        Fail(p, "function '" + f.name + "': dataPoint has " + std::to_string(v.size()) +
                    " numbers, expected " + std::to_string(d + 1) + " (inputs then output)");
      f.points.insert(f.points.end(), v.begin(), v.end() - 1);
      f.point_values.push_back(v.back());
    }
    if (f.point_values.empty()) Fail(t, "function '" + f.name + "': ungridded table has no dataPoint");
    const size_t np = f.point_values.size();
    f.point_scale.assign(d, 1.0);
    for (size_t k = 0; k < d; ++k) {
      double lo = f.points[k], hi = f.points[k];
      for (size_t p = 0; p < np; ++p) {
        lo = std::min(lo, f.points[p * d + k]);
        hi = std::max(hi, f.points[p * d + k]);
      }
      f.point_scale[k] = hi > lo ? 1.0 / (hi - lo) : 1.0;
    }
  }

  void AddFunctionBlock(DavemlFunction f, const std::vector<InputRef>& refs) {
    DavemlBlock b;
    b.variable = f.output;
    b.what = "function '" + f.name + "'";
    for (const InputRef& r : refs) b.reads.push_back(r.variable);
    DavemlInstruction ins;
    ins.op = DavemlOp::kFunction;
    ins.dst = f.output;
    ins.function = static_cast<int>(m_.functions.size());
    b.code.push_back(ins);
    m_.functions.push_back(std::move(f));
    m_.blocks.push_back(std::move(b));
  }

  // ---- check data --------------------------------------------------------------------
  std::vector<sim::DavemlCheckSignal> ReadSignals(const pugi::xml_node& n) {
    std::vector<sim::DavemlCheckSignal> out;
    if (!n) return out;
    for (const pugi::xml_node& s : Elements(n)) {
      if (Local(s) != "signal") continue;
      sim::DavemlCheckSignal sig;
      if (pugi::xml_node name = Child(s, "signalName")) {
        sig.name = Trim(Text(name));
      } else if (pugi::xml_node id = Child(s, "varID")) {
        sig.name = Trim(Text(id));
        sig.is_var_id = true;
      } else if (pugi::xml_node sid = Child(s, "signalID")) {
        sig.name = Trim(Text(sid));
        sig.is_var_id = true;
      } else {
        Fail(s, "<signal> has neither signalName nor varID");
      }
      if (pugi::xml_node u = Child(s, "signalUnits")) sig.units = Trim(Text(u));
      const pugi::xml_node v = Child(s, "signalValue");
      if (!v) Fail(s, "<signal> '" + sig.name + "' has no signalValue");
      sig.value = Number(v, Trim(Text(v)));
      if (pugi::xml_node tol = Child(s, "tol")) sig.tolerance = Number(tol, Trim(Text(tol)));
      out.push_back(sig);
    }
    return out;
  }

  void ReadCheckData(const pugi::xml_node& n) {
    for (const pugi::xml_node& shot : Elements(n)) {
      if (Local(shot) != "staticShot") continue;
      sim::DavemlCheckCase cc;
      cc.name = Attr(shot, "name", false);
      cc.inputs = ReadSignals(Child(shot, "checkInputs"));
      cc.outputs = ReadSignals(Child(shot, "checkOutputs"));
      cc.internals = ReadSignals(Child(shot, "internalValues"));
      m_.check_cases.push_back(std::move(cc));
    }
  }

  const std::string& xml_;
  std::string file_;
  std::vector<size_t> line_starts_;
  pugi::xml_document doc_;
  DavemlModel m_;
  std::map<std::string, int> var_index_;
  std::map<std::string, Breakpoints> breakpoints_;
  std::map<std::string, pugi::xml_node> gridded_defs_, ungridded_defs_;
  std::map<int, double> constants_;
};

}  // namespace

sim::DavemlModel ReadDavemlString(const std::string& xml, const std::string& file_name) {
  return Reader(xml, file_name).Read();
}

sim::DavemlModel ReadDavemlFile(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw DavemlError(path + ": cannot open the file");
  std::ostringstream ss;
  ss << in.rdbuf();
  return ReadDavemlString(ss.str(), path);
}

}  // namespace sepsim::io
