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
#include <optional>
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
  s.initial_slots = ws.slots;
  Peephole(&s, needed, var);
  stats.instructions_after = static_cast<int>(s.program.size());
  return s;
}

void DavemlModel::Peephole(DavemlModel* s, const std::vector<int>& needed,
                           const std::vector<char>& varying) {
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
  Collapse(s, needed, varying);
  Schedule(s);
  PlaceBankOutputs(s);
}

void DavemlModel::PlaceBankOutputs(DavemlModel* s) {
  // A bank's outputs are scattered over the slots (Collapse made most of them one by one),
  // so storing them costs an index per member. Each bank gets a block of new consecutive
  // slots instead: temporaries among its outputs are renamed into the block everywhere
  // they are read; a variable keeps its slot (it is the model's interface) and is copied
  // from the block right after the bank. Values are unchanged.
  const int num_variables = static_cast<int>(s->variables.size());
  std::vector<int> rename(s->num_slots);
  for (int v = 0; v < s->num_slots; ++v) rename[v] = v;
  std::vector<std::vector<std::pair<int, int>>> copies(s->banks.size());  // (block, variable)
  for (size_t b = 0; b < s->banks.size(); ++b) {
    DavemlBank& bank = s->banks[b];
    if (bank.outputs.empty()) continue;
    bank.first_output = s->num_slots;
    for (int& out : bank.outputs) {
      const int slot = s->num_slots++;
      s->initial_slots.push_back(0.0);
      if (out >= num_variables) rename[out] = slot;
      else copies[b].push_back({slot, out});
      out = slot;
    }
  }
  for (int& a : s->args) a = rename[a];
  for (DavemlFunction& f : s->functions)
    for (DavemlFunction::Input& in : f.inputs) in.variable = rename[in.variable];
  for (DavemlBank& bank : s->banks)
    for (int& a : bank.addends) a = rename[a];
  std::vector<DavemlInstruction> placed;
  for (DavemlInstruction ins : s->program) {
    if (ins.op != DavemlOp::kBank) ins.dst = rename[ins.dst];
    placed.push_back(ins);
    if (ins.op != DavemlOp::kBank) continue;
    for (const auto& [from, to] : copies[ins.function]) {
      DavemlInstruction copy;
      copy.op = DavemlOp::kCopy;
      copy.dst = to;
      copy.arg0 = static_cast<int>(s->args.size());
      copy.nargs = 1;
      s->args.push_back(from);
      placed.push_back(copy);
    }
  }
  s->program = std::move(placed);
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
      const DavemlBank& bank = s->banks[ins.function];
      for (const DavemlFunction::Input& in : s->functions[bank.function].inputs) visit(in.variable);
      for (int a : bank.addends) visit(a);  // the chain of a sum over banks (Collapse)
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

namespace {

// A slot as Σ_k x^k L_k: x one slot (−1: none, only k = 0), L_k a constant plus a linear
// combination of bank outputs, (bank, member) → coefficient.
struct LinearForm {
  int x = -1;
  std::vector<std::map<std::pair<int, int>, double>> terms;
  std::vector<double> constant;
  void Resize(size_t k) {
    if (terms.size() < k) {
      terms.resize(k);
      constant.resize(k, 0.0);
    }
  }
  bool HasTerms() const {
    for (const auto& t : terms)
      if (!t.empty()) return true;
    return false;
  }
  // this += c · x^shift · o; false if the two forms are in different x.
  bool AddScaled(const LinearForm& o, double c, int shift, int x_of_shift) {
    const int ox = shift > 0 ? x_of_shift : o.x;
    if (shift > 0 && o.x >= 0 && o.x != x_of_shift) return false;
    if (ox >= 0 && x >= 0 && ox != x) return false;
    if (ox >= 0) x = ox;
    Resize(o.terms.size() + shift);
    for (size_t k = 0; k < o.terms.size(); ++k) {
      for (const auto& [key, v] : o.terms[k]) terms[k + shift][key] += c * v;
      constant[k + shift] += c * o.constant[k];
    }
    return true;
  }
};

constexpr size_t kMaxFormDegree = 8;

}  // namespace

void DavemlModel::Collapse(DavemlModel* s, const std::vector<int>& needed,
                           const std::vector<char>& varying_in) {
  // Bank outputs enter linearly (y = Σ_nodes w_node v_node) and the weights of a node box
  // sum to one, so constants times bank outputs plus a constant are one more bank output
  // (its node values the same combination), and a polynomial Σ_k x^k L_k in one variable x
  // with such L_k costs one new output per power (and bank) and a Horner evaluation. The
  // HL-20 builds each coefficient as a sum of a few dozen cubics in α whose coefficients
  // are tables of Mach: each becomes one cubic. Exact in arithmetic; the sums are formed
  // in another order (rounding).
  std::vector<DavemlInstruction>& prog = s->program;
  std::vector<char> varying = varying_in;
  std::vector<std::optional<LinearForm>> form(s->num_slots);
  for (const DavemlInstruction& ins : prog) {
    if (ins.op != DavemlOp::kBank) continue;
    const DavemlBank& bank = s->banks[ins.function];
    for (size_t j = 0; j < bank.outputs.size(); ++j) {
      LinearForm f;
      f.Resize(1);
      f.terms[0][{ins.function, static_cast<int>(j)}] = 1.0;
      form[bank.outputs[j]] = f;
    }
  }
  std::vector<char> done(s->num_slots, 0);  // materialized (or a temporary of it)
  const auto new_temp = [&]() {
    s->initial_slots.push_back(0.0);
    form.emplace_back();
    varying.push_back(1);
    done.push_back(1);
    return s->num_slots++;
  };
  // An operand as a form: its form, a constant, or none (a varying slot of another kind).
  const auto operand = [&](int slot) -> std::optional<LinearForm> {
    if (form[slot]) return form[slot];
    if (varying[slot]) return std::nullopt;
    LinearForm c;
    c.Resize(1);
    c.constant[0] = s->initial_slots[slot];
    return c;
  };
  const auto constant_of = [&](const LinearForm& f, double* c) {
    if (f.HasTerms() || f.x >= 0) return false;
    *c = f.constant.empty() ? 0.0 : f.constant[0];
    return true;
  };
  // a · b as a form (one of them constant, or an x times a form).
  const auto product = [&](int a, int b) -> std::optional<LinearForm> {
    const std::optional<LinearForm> fa = operand(a), fb = operand(b);
    LinearForm r;
    double c = 0.0;
    if (fa && fb) {
      if (constant_of(*fa, &c)) return r.AddScaled(*fb, c, 0, -1) ? std::optional(r) : std::nullopt;
      if (constant_of(*fb, &c)) return r.AddScaled(*fa, c, 0, -1) ? std::optional(r) : std::nullopt;
      return std::nullopt;
    }
    if (fb && !fa) return r.AddScaled(*fb, 1.0, 1, a) ? std::optional(r) : std::nullopt;
    if (fa && !fb) return r.AddScaled(*fa, 1.0, 1, b) ? std::optional(r) : std::nullopt;
    return std::nullopt;
  };
  const auto try_form = [&](const DavemlInstruction& ins) -> std::optional<LinearForm> {
    const int* a = s->args.data() + ins.arg0;
    LinearForm r;
    switch (ins.op) {
      case DavemlOp::kCopy: return operand(a[0]);
      case DavemlOp::kNeg: {
        const auto f = operand(a[0]);
        if (!f || !r.AddScaled(*f, -1.0, 0, -1)) return std::nullopt;
        return r;
      }
      case DavemlOp::kPlus:
      case DavemlOp::kAdd2:
        for (int i = 0; i < ins.nargs; ++i) {
          const auto f = operand(a[i]);
          if (!f || !r.AddScaled(*f, 1.0, 0, -1)) return std::nullopt;
        }
        return r;
      case DavemlOp::kMinus: {
        const auto f = operand(a[0]), g = operand(a[1]);
        if (!f || !g || !r.AddScaled(*f, 1.0, 0, -1) || !r.AddScaled(*g, -1.0, 0, -1)) return std::nullopt;
        return r;
      }
      case DavemlOp::kMul2:
      case DavemlOp::kTimes:
        if (ins.nargs != 2) return std::nullopt;
        return product(a[0], a[1]);
      case DavemlOp::kMulAdd: {
        const auto f = operand(a[0]);
        const auto g = product(a[1], a[2]);
        if (!f || !g || !r.AddScaled(*f, 1.0, 0, -1) || !r.AddScaled(*g, 1.0, 0, -1)) return std::nullopt;
        return r;
      }
      default: return std::nullopt;
    }
  };

  std::vector<DavemlInstruction> out;
  struct NewOutput { int bank, slot; std::vector<double> column; int addend; };
  std::vector<NewOutput> new_outputs;
  std::map<int, int> bank_position;  // bank → its instruction's position in out
  const auto emit = [&](DavemlOp op, int dst, std::initializer_list<int> a, double k = 0.0) {
    DavemlInstruction ins;
    ins.op = op;
    ins.dst = dst;
    ins.k = k;
    ins.arg0 = static_cast<int>(s->args.size());
    ins.nargs = static_cast<int>(a.size());
    s->args.insert(s->args.end(), a.begin(), a.end());
    out.push_back(ins);
  };
  // Writes the value of a slot's form into the slot, here in the program.
  const auto materialize = [&](int slot) {
    if (!form[slot] || done[slot]) return;
    done[slot] = 1;
    const LinearForm f = *form[slot];
    const auto& t0 = f.terms.empty() ? std::map<std::pair<int, int>, double>{} : f.terms[0];
    if (f.terms.size() == 1 && t0.size() == 1 && f.constant[0] == 0.0 && t0.begin()->second == 1.0 &&
        s->banks[t0.begin()->first.first].outputs[t0.begin()->first.second] == slot)
      return;  // a bank output itself: the bank writes it
    std::vector<int> level(f.terms.size(), -1);
    const bool only_l0 = f.terms.size() == 1;
    for (size_t k = 0; k < f.terms.size(); ++k) {
      std::map<int, std::vector<double>> per_bank;
      for (const auto& [key, c] : f.terms[k]) {
        if (c == 0.0) continue;
        const DavemlBank& bank = s->banks[key.first];
        const size_t m = bank.outputs.size(), nodes = bank.values.size() / m;
        std::vector<double>& col = per_bank[key.first];
        col.resize(nodes, 0.0);
        for (size_t node = 0; node < nodes; ++node) col[node] += c * bank.values[node * m + key.second];
      }
      if (per_bank.empty()) {  // a constant level: a constant slot, no instruction
        if (f.constant[k] == 0.0) continue;
        const int t = new_temp();
        varying[t] = 0;
        s->initial_slots[t] = f.constant[k];
        level[k] = t;
        continue;
      }
      for (double& v : per_bank.begin()->second) v += f.constant[k];  // weights sum to one
      // The banks' shares chained in program order of the banks: each adds its share to
      // the previous bank's (its addend), the last writes the level. Every bank of a form
      // is already in out (a form only reads outputs of banks before the reader).
      std::vector<std::pair<int, int>> chain;  // (position in out, bank)
      for (const auto& entry : per_bank) chain.push_back({bank_position.at(entry.first), entry.first});
      std::sort(chain.begin(), chain.end());
      int sum = -1;
      for (size_t c = 0; c < chain.size(); ++c) {
        const int b = chain[c].second;
        const int t = only_l0 && c + 1 == chain.size() ? slot : new_temp();
        new_outputs.push_back({b, t, std::move(per_bank[b]), sum});
        sum = t;
      }
      level[k] = sum;
    }
    int top = static_cast<int>(f.terms.size()) - 1;
    while (top >= 0 && level[top] < 0) --top;
    if (top < 0) {
      emit(DavemlOp::kConst, slot, {}, 0.0);
      return;
    }
    int r = level[top];
    for (int k = top - 1; k >= 0; --k) {
      const int dst = k == 0 ? slot : new_temp();
      if (level[k] < 0) emit(DavemlOp::kMul2, dst, {f.x, r});
      else emit(DavemlOp::kMulAdd, dst, {level[k], f.x, r});
      r = dst;
    }
    if (r != slot) emit(DavemlOp::kCopy, slot, {r});
  };

  for (const DavemlInstruction& ins : prog) {
    if (ins.op == DavemlOp::kBank) {
      bank_position[ins.function] = static_cast<int>(out.size());
      out.push_back(ins);
      continue;
    }
    if (ins.op != DavemlOp::kLimit && ins.op != DavemlOp::kFunction) {
      std::optional<LinearForm> f = try_form(ins);
      // A polynomial of bank outputs, or a polynomial in x with constant coefficients (a
      // plain constant was folded before).
      if (f && (f->HasTerms() || f->x >= 0) && f->terms.size() <= kMaxFormDegree + 1) {
        form[ins.dst] = std::move(f);
        ++s->specialization.collapsed;
        continue;  // computed where (and if) its value is read
      }
      if (ins.op == DavemlOp::kPlus && ins.nargs > 2) {
        // A sum with terms of other kinds: its polynomials collapse into one term.
        LinearForm sum;
        std::vector<int> others;
        int joined = 0;
        bool ok = true;
        for (int i = 0; i < ins.nargs && ok; ++i) {
          const int a = s->args[ins.arg0 + i];
          const std::optional<LinearForm> g = form[a] ? form[a] : std::nullopt;
          if (g && !done[a] && sum.AddScaled(*g, 1.0, 0, -1)) ++joined;
          else others.push_back(a);
        }
        if (joined >= 2) {
          const int t = new_temp();
          done[t] = 0;
          form[t] = sum;
          materialize(t);
          for (int a : others) materialize(a);
          DavemlInstruction plus = ins;
          plus.arg0 = static_cast<int>(s->args.size());
          plus.nargs = static_cast<int>(others.size()) + 1;
          s->args.push_back(t);
          s->args.insert(s->args.end(), others.begin(), others.end());
          form[ins.dst].reset();
          out.push_back(plus);
          s->specialization.collapsed += joined;
          continue;
        }
      }
    }
    ForEachRead(*s, ins, [&](int slot) { materialize(slot); });
    if (ins.op != DavemlOp::kLimit) form[ins.dst].reset();
    out.push_back(ins);
  }
  for (int v : needed)
    if (v >= 0 && v < static_cast<int>(form.size())) materialize(v);

  // The banks: new outputs appended, outputs nothing reads any more dropped.
  std::vector<char> read(s->num_slots, 0);
  for (int v : needed)
    if (v >= 0 && v < s->num_slots) read[v] = 1;
  for (const NewOutput& o : new_outputs)
    if (o.addend >= 0) read[o.addend] = 1;
  int zero = -1;  // the addend of members without one, in banks that have some
  for (const DavemlInstruction& ins : out) {
    if (ins.op == DavemlOp::kBank) {
      for (const DavemlFunction::Input& in : s->functions[s->banks[ins.function].function].inputs)
        read[in.variable] = 1;
      continue;
    }
    ForEachRead(*s, ins, [&](int slot) { read[slot] = 1; });
  }
  s->max_bank_size = 0;
  for (size_t b = 0; b < s->banks.size(); ++b) {
    DavemlBank& bank = s->banks[b];
    const size_t m = bank.outputs.size(), nodes = m > 0 ? bank.values.size() / m : 0;
    std::vector<int> outputs, addends;
    std::vector<std::vector<double>> cols;
    for (size_t j = 0; j < m; ++j) {
      if (!read[bank.outputs[j]]) continue;
      outputs.push_back(bank.outputs[j]);
      addends.push_back(-1);
      std::vector<double> col(nodes);
      for (size_t node = 0; node < nodes; ++node) col[node] = bank.values[node * m + j];
      cols.push_back(std::move(col));
    }
    for (NewOutput& o : new_outputs) {
      if (o.bank != static_cast<int>(b)) continue;
      outputs.push_back(o.slot);
      addends.push_back(o.addend);
      cols.push_back(std::move(o.column));
    }
    if (std::any_of(addends.begin(), addends.end(), [](int a) { return a >= 0; })) {
      if (zero < 0) zero = new_temp();  // initial value 0, never written
      for (int& a : addends)
        if (a < 0) a = zero;
      bank.addends = std::move(addends);
    } else {
      bank.addends.clear();
    }
    const size_t mm = outputs.size();
    bank.values.assign(nodes * mm, 0.0);
    for (size_t j = 0; j < mm; ++j)
      for (size_t node = 0; node < nodes; ++node) bank.values[node * mm + j] = cols[j][node];
    bank.outputs = std::move(outputs);
    s->max_bank_size = std::max(s->max_bank_size, static_cast<int>(mm));
  }
  prog.clear();
  for (const DavemlInstruction& ins : out)
    if (ins.op != DavemlOp::kBank || !s->banks[ins.function].outputs.empty()) prog.push_back(ins);
}

}  // namespace sepsim::sim
