// DavemlModel::Specialized: constant folding, slicing of tables along constant inputs,
// dead-code removal and banks of functions on shared lookups (daveml_model.h).
//
// A body binds some of a DAVE-ML model's inputs (α, β, Mach, rates, its control
// surfaces); the others keep their initial values for the whole run (the HL-20's body
// flaps, rudder, gear). Everything downstream of constants alone is a constant; a table
// with a constant input is, along that axis, a fixed combination of its node values
// (the interpolation is a tensor product, y = Σ_nodes Π_k w_k(x_k) v_node), so it is
// replaced by the table of its other inputs with those combinations as values. What is
// left is evaluated on every call. On the HL-20 with a body's bindings, most of the 241
// gridded functions are functions of Mach alone on one breakpoint set after that, and a
// bank evaluates them in one pass.
#include <algorithm>
#include <array>
#include <map>
#include <utility>
#include <vector>

#include "sim/aero/daveml_eval_impl.h"  // daveml_detail::FunctionInput
#include "sim/aero/daveml_model.h"

namespace sepsim::sim {

namespace {

// Strides of a row-major table (last axis fastest).
std::vector<int> Strides(const std::vector<TableAxis>& axes) {
  const int d = static_cast<int>(axes.size());
  std::vector<int> stride(d, 1);
  for (int k = d - 2; k >= 0; --k)
    stride[k] = stride[k + 1] * static_cast<int>(axes[k + 1].breakpoints.size());
  return stride;
}

// f restricted to its varying inputs: the constant inputs (is_const[k]) located at their
// values x[k] once. False when a constant input cannot be located (then f is kept).
bool SliceFunction(const DavemlFunction& f, const std::vector<char>& is_const,
                   const std::vector<double>& x, DavemlFunction* out) {
  const int d = static_cast<int>(f.inputs.size());
  const std::vector<TableAxis>& axes = f.table.axes();
  std::vector<TableAxisWeights<double>> w(d);
  std::vector<int> kept;
  for (int k = 0; k < d; ++k) {
    if (!is_const[k]) {
      kept.push_back(k);
      continue;
    }
    if (!f.table.LocateAxis(k, x[k], &w[k]).ok) return false;
  }
  const std::vector<int> stride = Strides(axes);
  std::vector<TableAxis> new_axes;
  for (int k : kept) new_axes.push_back(axes[k]);
  int n_new = 1;
  for (const TableAxis& a : new_axes) n_new *= static_cast<int>(a.breakpoints.size());
  std::vector<double> values(n_new, 0.0);
  const std::vector<double>& v = f.table.values();
  std::vector<int> kept_idx(kept.size(), 0);
  for (int r = 0; r < n_new; ++r) {
    // Flat offset of the kept axes' node, then the sum over the constant axes' nodes.
    int base = 0;
    for (size_t i = 0; i < kept.size(); ++i) base += kept_idx[i] * stride[kept[i]];
    std::array<int, kMaxTableAxes> idx{};
    double sum = 0.0;
    while (true) {
      int flat = base;
      double weight = 1.0;
      for (int k = 0; k < d; ++k) {
        if (!is_const[k]) continue;
        flat += (w[k].first + idx[k]) * stride[k];
        weight *= w[k].w[idx[k]];
      }
      sum += weight * v[flat];
      int k = d - 1;
      while (k >= 0 && (!is_const[k] || ++idx[k] == w[k].count)) {
        if (is_const[k]) idx[k] = 0;
        --k;
      }
      if (k < 0) break;
    }
    values[r] = sum;
    for (int i = static_cast<int>(kept.size()) - 1; i >= 0; --i) {
      if (++kept_idx[i] < static_cast<int>(new_axes[i].breakpoints.size())) break;
      kept_idx[i] = 0;
    }
  }
  *out = f;
  out->inputs.clear();
  for (int k : kept) out->inputs.push_back(f.inputs[k]);
  out->table = GriddedTable::Create(f.table.name(), std::move(new_axes), std::move(values),
                                    f.table.interpolation(), f.table.out_of_range());
  return true;
}

// The argument slots an instruction reads (kFunction: its inputs' variables; kLimit: dst).
template <typename Visit>
void ForEachRead(const DavemlModel& m, const DavemlInstruction& ins, Visit&& visit) {
  if (ins.op == DavemlOp::kFunction) {
    for (const DavemlFunction::Input& in : m.functions[ins.function].inputs) visit(in.variable);
  } else if (ins.op == DavemlOp::kLimit) {
    visit(ins.dst);
  } else {
    for (int i = 0; i < ins.nargs; ++i) visit(m.args[ins.arg0 + i]);
  }
}

}  // namespace

DavemlModel DavemlModel::Specialized(const std::vector<int>& varying,
                                     const std::vector<std::pair<int, double>>& constants,
                                     const std::vector<int>& needed) const {
  DavemlModel s = *this;
  // Every slot at the initial inputs: the constants' values (they do not depend on the
  // varying inputs, whatever these are).
  DavemlWorkspace<double> ws(*this);
  for (const auto& [slot, value] : constants)
    if (slot >= 0 && slot < num_slots) ws.slots[slot] = value;
  // (A constant that is NaN or infinite stays so: folding stores the value the original
  // computes on every call, and a table is not sliced at a non-finite input.)
  if (!Evaluate(&ws).ok) return s;

  std::vector<char> var(num_slots, 0);
  for (int v : varying)
    if (v >= 0 && v < num_slots) var[v] = 1;
  DavemlSpecialization& stats = s.specialization;
  stats.instructions_before = static_cast<int>(program.size());

  // 1. Forward: which slots vary; fold the rest; slice tables with constant inputs.
  std::vector<DavemlInstruction> kept;
  for (const DavemlInstruction& ins : program) {
    if (ins.op == DavemlOp::kFunction) ++stats.functions_before;
    bool any = false;
    ForEachRead(*this, ins, [&](int slot) { any |= var[slot] != 0; });
    if (!any) {  // constant: its value is in ws.slots
      if (ins.op == DavemlOp::kFunction) ++stats.folded_functions;
      continue;
    }
    var[ins.dst] = 1;
    if (ins.op == DavemlOp::kFunction) {
      const DavemlFunction& f = functions[ins.function];
      const int d = static_cast<int>(f.inputs.size());
      std::vector<char> is_const(d, 0);
      std::vector<double> x(d, 0.0);
      bool some_const = false;
      for (int k = 0; k < d; ++k) {
        if (var[f.inputs[k].variable]) continue;
        is_const[k] = 1;
        some_const = true;
        x[k] = daveml_detail::FunctionInput(f, ws.slots, k);
      }
      DavemlFunction sliced;
      if (some_const && f.gridded && f.inputs.size() == f.table.axes().size() &&
          SliceFunction(f, is_const, x, &sliced)) {
        s.functions[ins.function] = std::move(sliced);
        ++stats.sliced_functions;
      }
    }
    kept.push_back(ins);
  }

  // 2. Backward: keep what the needed slots depend on.
  std::vector<char> live(num_slots, 0);
  for (int v : needed)
    if (v >= 0 && v < num_slots) live[v] = 1;
  std::vector<DavemlInstruction> used;
  for (auto it = kept.rbegin(); it != kept.rend(); ++it) {
    const DavemlInstruction& ins = *it;
    if (!live[ins.dst]) continue;
    if (ins.op != DavemlOp::kLimit) live[ins.dst] = 0;  // defined here (a limit reads it)
    ForEachRead(s, ins, [&](int slot) { live[slot] = 1; });
    used.push_back(ins);
  }
  std::reverse(used.begin(), used.end());

  // 3. Banks: functions with the same tuple of axis lookups, evaluated where the first of
  // them was (their inputs are the same variables, so all are available there).
  s.AssignAxisKeys();
  std::map<std::vector<int>, std::vector<int>> groups;  // key tuple → positions in used
  for (size_t p = 0; p < used.size(); ++p) {
    if (used[p].op != DavemlOp::kFunction) continue;
    const DavemlFunction& f = s.functions[used[p].function];
    if (!f.keyed) continue;
    std::vector<int> key;
    for (const DavemlFunction::Input& in : f.inputs) key.push_back(in.axis_key);
    groups[key].push_back(static_cast<int>(p));
  }
  std::vector<char> drop(used.size(), 0);
  for (const auto& [key, members] : groups) {
    if (members.size() < 2) continue;
    DavemlBank bank;
    bank.function = used[members[0]].function;
    const int m = static_cast<int>(members.size());
    const std::vector<double>& v0 = s.functions[bank.function].table.values();
    bank.values.assign(v0.size() * m, 0.0);
    for (int j = 0; j < m; ++j) {
      const DavemlFunction& f = s.functions[used[members[j]].function];
      bank.outputs.push_back(f.output);
      const std::vector<double>& v = f.table.values();
      for (size_t node = 0; node < v.size(); ++node) bank.values[node * m + j] = v[node];
      if (j > 0) drop[members[j]] = 1;
    }
    DavemlInstruction& first = used[members[0]];
    first.op = DavemlOp::kBank;
    first.function = static_cast<int>(s.banks.size());
    s.max_bank_size = std::max(s.max_bank_size, m);
    s.banks.push_back(std::move(bank));
    ++stats.banks;
    stats.banked_functions += m;
  }
  s.program.clear();
  for (size_t p = 0; p < used.size(); ++p) {
    if (drop[p]) continue;
    s.program.push_back(used[p]);
    if (used[p].op == DavemlOp::kFunction) ++stats.functions_after;
  }
  Peephole(&s, needed);
  stats.instructions_after = static_cast<int>(s.program.size());
  s.initial_slots = ws.slots;
  return s;
}

void DavemlModel::Peephole(DavemlModel* s, const std::vector<int>& needed) {
  std::vector<DavemlInstruction>& prog = s->program;
  const int n = s->num_slots;
  // Reads of every slot, and the slots a limit changes in place (never aliased or fused).
  std::vector<int> reads(n, 0);
  std::vector<char> pinned(n, 0), read_by_function(n, 0);
  for (int v : needed)
    if (v >= 0 && v < n) pinned[v] = 1;
  for (const DavemlInstruction& ins : prog) {
    if (ins.op == DavemlOp::kLimit) pinned[ins.dst] = 1;
    if (ins.op == DavemlOp::kBank) {
      for (const DavemlFunction::Input& in : s->functions[s->banks[ins.function].function].inputs) {
        read_by_function[in.variable] = 1;
        ++reads[in.variable];
      }
      continue;
    }
    ForEachRead(*s, ins, [&](int slot) {
      ++reads[slot];
      if (ins.op == DavemlOp::kFunction) read_by_function[slot] = 1;
    });
  }
  // Copies: dst = src with neither changed by a limit, dst not needed and not a function
  // input: later reads of dst read src.
  std::vector<int> alias(n);
  for (int v = 0; v < n; ++v) alias[v] = v;
  std::vector<int> producer(n, -1);  // position in out of the instruction defining a slot
  std::vector<int> new_args;
  std::vector<DavemlInstruction> out;
  std::vector<char> dead;
  for (DavemlInstruction ins : prog) {
    if (ins.op != DavemlOp::kFunction && ins.op != DavemlOp::kBank && ins.op != DavemlOp::kLimit) {
      const int first = static_cast<int>(new_args.size());
      for (int i = 0; i < ins.nargs; ++i) new_args.push_back(alias[s->args[ins.arg0 + i]]);
      ins.arg0 = first;
    }
    if (ins.op == DavemlOp::kCopy) {
      const int src = new_args[ins.arg0];
      if (!pinned[ins.dst] && !pinned[src] && !read_by_function[ins.dst]) {
        alias[ins.dst] = src;
        reads[src] += reads[ins.dst] - 1;
        ++s->specialization.copies_removed;
        continue;
      }
    }
    if (ins.nargs == 2 && (ins.op == DavemlOp::kPlus || ins.op == DavemlOp::kTimes)) {
      ins.op = ins.op == DavemlOp::kPlus ? DavemlOp::kAdd2 : DavemlOp::kMul2;
      if (ins.op == DavemlOp::kAdd2) {
        // x + t or t + x with t = a·b read here only: x + a·b (the sum commutes exactly).
        for (int side = 1; side >= 0; --side) {
          const int t = new_args[ins.arg0 + side];
          const int p = producer[t];
          if (p < 0 || dead[p] || out[p].op != DavemlOp::kMul2 || reads[t] != 1 || pinned[t]) continue;
          const int x = new_args[ins.arg0 + 1 - side];
          const int first = static_cast<int>(new_args.size());
          new_args.push_back(x);
          new_args.push_back(new_args[out[p].arg0]);
          new_args.push_back(new_args[out[p].arg0 + 1]);
          ins.op = DavemlOp::kMulAdd;
          ins.arg0 = first;
          ins.nargs = 3;
          dead[p] = 1;
          ++s->specialization.products_fused;
          break;
        }
      }
    }
    producer[ins.dst] = static_cast<int>(out.size());
    out.push_back(ins);
    dead.push_back(0);
  }
  prog.clear();
  for (size_t p = 0; p < out.size(); ++p)
    if (!dead[p]) prog.push_back(out[p]);
  s->args = std::move(new_args);
  Schedule(s);
}

void DavemlModel::Schedule(DavemlModel* s) {
  // Level of an instruction: 1 + the highest level of the instructions whose results it
  // reads (a limit reads and rewrites its slot: its readers depend on it). Slots are
  // assigned once (plus their limit), so any order that keeps these dependencies computes
  // the same values; ordering by level puts independent instructions side by side.
  std::vector<DavemlInstruction>& prog = s->program;
  std::vector<int> slot_level(s->num_slots, 0), level(prog.size(), 0);
  const auto reads_of = [&](const DavemlInstruction& ins, auto&& visit) {
    if (ins.op == DavemlOp::kBank) {
      for (const DavemlFunction::Input& in : s->functions[s->banks[ins.function].function].inputs)
        visit(in.variable);
    } else {
      ForEachRead(*s, ins, visit);
    }
  };
  for (size_t p = 0; p < prog.size(); ++p) {
    int l = 0;
    reads_of(prog[p], [&](int slot) { l = std::max(l, slot_level[slot]); });
    level[p] = l + 1;
    if (prog[p].op == DavemlOp::kBank) {
      for (int out : s->banks[prog[p].function].outputs) slot_level[out] = level[p];
    } else {
      slot_level[prog[p].dst] = level[p];
    }
  }
  std::vector<int> order(prog.size());
  for (size_t p = 0; p < order.size(); ++p) order[p] = static_cast<int>(p);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return level[a] < level[b]; });
  std::vector<DavemlInstruction> sorted;
  for (size_t i = 0; i < order.size();) {
    const DavemlInstruction& ins = prog[order[i]];
    size_t j = i + 1;
    if (ins.op == DavemlOp::kMulAdd) {
      while (j < order.size() && level[order[j]] == level[order[i]] &&
             prog[order[j]].op == DavemlOp::kMulAdd)
        ++j;
    }
    if (j - i < 2) {
      sorted.push_back(ins);
      i = j;
      continue;
    }
    DavemlInstruction batch;
    batch.op = DavemlOp::kMulAddBatch;
    batch.dst = ins.dst;
    batch.arg0 = static_cast<int>(s->args.size());
    for (size_t q = i; q < j; ++q) {
      const DavemlInstruction& m = prog[order[q]];
      const int entry[4] = {m.dst, s->args[m.arg0], s->args[m.arg0 + 1], s->args[m.arg0 + 2]};
      s->args.insert(s->args.end(), entry, entry + 4);
    }
    batch.nargs = static_cast<int>(4 * (j - i));
    sorted.push_back(batch);
    ++s->specialization.batches;
    i = j;
  }
  prog = std::move(sorted);
}

}  // namespace sepsim::sim
