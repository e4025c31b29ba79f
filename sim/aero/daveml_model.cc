// DavemlModel: flattening, topological sort and check cases (scalar-independent parts).
#include "sim/aero/daveml_model.h"

#include <cmath>
#include <limits>
#include <sstream>
#include <stdexcept>

namespace sepsim::sim {

int DavemlModel::FindVariable(const std::string& id_or_name) const {
  for (size_t i = 0; i < variables.size(); ++i)
    if (variables[i].var_id == id_or_name) return static_cast<int>(i);
  for (size_t i = 0; i < variables.size(); ++i)
    if (variables[i].name == id_or_name) return static_cast<int>(i);
  return -1;
}

int DavemlModel::FindVariableByName(const std::string& name_or_id) const {
  for (size_t i = 0; i < variables.size(); ++i)
    if (variables[i].name == name_or_id) return static_cast<int>(i);
  for (size_t i = 0; i < variables.size(); ++i)
    if (variables[i].var_id == name_or_id) return static_cast<int>(i);
  return -1;
}

void DavemlModel::Finalize() {
  const int nv = static_cast<int>(variables.size());
  std::vector<int> defined_by(nv, -1);
  for (size_t b = 0; b < blocks.size(); ++b) {
    const int v = blocks[b].variable;
    if (v < 0 || v >= nv) throw std::invalid_argument(file + ": " + blocks[b].what + " defines no known variable");
    if (defined_by[v] >= 0)
      throw std::invalid_argument(file + ": variable '" + variables[v].var_id + "' is defined twice (" +
                                  blocks[defined_by[v]].what + " and " + blocks[b].what + ")");
    if (variables[v].is_input)
      throw std::invalid_argument(file + ": variable '" + variables[v].var_id +
                                  "' is an input (isInput) and is also computed by " + blocks[b].what);
    defined_by[v] = static_cast<int>(b);
  }
  // Depth-first topological sort of the blocks (0 new, 1 on the stack, 2 done).
  std::vector<int> state(blocks.size(), 0), order;
  std::vector<int> stack_path;
  const auto visit = [&](auto&& self, int b) -> void {
    if (state[b] == 2) return;
    if (state[b] == 1) {
      std::string cycle;
      for (int p : stack_path) cycle += variables[blocks[p].variable].var_id + " -> ";
      throw std::invalid_argument(file + ": circular definition: " + cycle +
                                  variables[blocks[b].variable].var_id);
    }
    state[b] = 1;
    stack_path.push_back(b);
    for (int v : blocks[b].reads)
      if (v >= 0 && v < nv && defined_by[v] >= 0) self(self, defined_by[v]);
    stack_path.pop_back();
    state[b] = 2;
    order.push_back(b);
  };
  for (size_t b = 0; b < blocks.size(); ++b) visit(visit, static_cast<int>(b));

  const double inf = std::numeric_limits<double>::infinity();
  const auto limit = [&](int v) {
    DavemlInstruction ins;
    ins.op = DavemlOp::kLimit;
    ins.dst = v;
    ins.lo = variables[v].min_value.value_or(-inf);
    ins.hi = variables[v].max_value.value_or(inf);
    return ins;
  };
  AssignAxisKeys();
  program.clear();
  for (int v = 0; v < nv; ++v)
    if (defined_by[v] < 0 && (variables[v].min_value || variables[v].max_value))
      program.push_back(limit(v));
  for (int b : order) {
    program.insert(program.end(), blocks[b].code.begin(), blocks[b].code.end());
    const int v = blocks[b].variable;
    if (variables[v].min_value || variables[v].max_value) program.push_back(limit(v));
  }
}

void DavemlModel::AssignAxisKeys() {
  struct Key {
    const DavemlFunction* f;
    int k;
  };
  std::vector<Key> keys;
  const auto same = [](const DavemlFunction& a, int i, const DavemlFunction& b, int j) {
    const DavemlFunction::Input &x = a.inputs[i], &y = b.inputs[j];
    const TableAxis &p = a.table.axes()[i], &q = b.table.axes()[j];
    return x.variable == y.variable && x.snap == y.snap && x.lo == y.lo && x.hi == y.hi &&
           p.breakpoints == q.breakpoints && p.extrapolate_below == q.extrapolate_below &&
           p.extrapolate_above == q.extrapolate_above &&
           a.table.interpolation() == b.table.interpolation() &&
           a.table.out_of_range() == b.table.out_of_range();
  };
  for (DavemlFunction& f : functions) {
    f.keyed = f.gridded && !f.inputs.empty() &&
              f.inputs.size() == f.table.axes().size() &&
              f.inputs.size() <= static_cast<size_t>(kMaxTableAxes);
    if (!f.keyed) continue;
    for (int i = 0; i < static_cast<int>(f.inputs.size()); ++i) {
      int key = -1;
      for (size_t m = 0; m < keys.size() && key < 0; ++m)
        if (same(*keys[m].f, keys[m].k, f, i)) key = static_cast<int>(m);
      if (key < 0) {
        key = static_cast<int>(keys.size());
        keys.push_back({&f, i});
      }
      f.inputs[i].axis_key = key;
    }
  }
  num_axis_keys = static_cast<int>(keys.size());
}

std::vector<DavemlCheckCaseResult> RunDavemlCheckCases(const DavemlModel& model,
                                                       double default_tolerance) {
  std::vector<DavemlCheckCaseResult> results;
  for (const DavemlCheckCase& cc : model.check_cases) {
    DavemlCheckCaseResult r;
    r.name = cc.name;
    DavemlWorkspace<double> ws(model);
    const auto find = [&](const DavemlCheckSignal& s) {
      return s.is_var_id ? model.FindVariable(s.name) : model.FindVariableByName(s.name);
    };
    for (const DavemlCheckSignal& s : cc.inputs) {
      const int v = find(s);
      if (v < 0) {
        r.pass = false;
        r.error += "unknown input signal '" + s.name + "'; ";
        continue;
      }
      ws.slots[v] = s.value;
    }
    const DavemlStatus st = model.Evaluate(&ws);
    if (!st.ok) {
      r.pass = false;
      r.error += st.message + "; ";
    }
    const auto compare = [&](const DavemlCheckSignal& s, bool internal) {
      DavemlCheckLine line;
      line.signal = s.name;
      line.internal = internal;
      line.expected = s.value;
      line.tolerance = s.tolerance.value_or(default_tolerance);
      const int v = find(s);
      if (v < 0) {
        if (!internal) {
          r.pass = false;
          r.error += "unknown output signal '" + s.name + "'; ";
        }
        line.pass = false;
        line.actual = std::nan("");
      } else {
        line.actual = ws.slots[v];
        line.pass = std::abs(line.actual - line.expected) <= line.tolerance;
        if (!internal && !line.pass) r.pass = false;
      }
      r.lines.push_back(line);
    };
    for (const DavemlCheckSignal& s : cc.outputs) compare(s, false);
    for (const DavemlCheckSignal& s : cc.internals) compare(s, true);
    results.push_back(std::move(r));
  }
  return results;
}

}  // namespace sepsim::sim
