// Definitions of DavemlModel::Evaluate<T>; included by one .cc per scalar type.
#pragma once

#include <algorithm>
#include <array>
#include <cmath>
#include <cstddef>
#include <limits>

#include "sim/aero/daveml_model.h"

namespace sepsim::sim {

template <typename T>
DavemlWorkspace<T>::DavemlWorkspace(const DavemlModel& model)
    : slots(model.num_slots, T(0.0)),
      axis_weights(model.num_axis_keys),
      axis_stamp(model.num_axis_keys, 0u),
      bank_sums(model.max_bank_size, T(0.0)) {
  if (model.initial_slots.size() == slots.size()) {
    for (size_t v = 0; v < slots.size(); ++v) slots[v] = T(model.initial_slots[v]);
    return;
  }
  for (size_t v = 0; v < model.variables.size(); ++v)
    if (model.variables[v].initial_value) slots[v] = T(*model.variables[v].initial_value);
}

namespace daveml_detail {

inline double Truth(double v) { return v != 0.0 ? 1.0 : 0.0; }

// x^n for a constant integer n by repeated multiplication (finite derivative at x = 0).
template <typename T>
T IntegerPower(const T& x, int n) {
  T r(1.0);
  const int m = n < 0 ? -n : n;
  for (int i = 0; i < m; ++i) r *= x;
  return n < 0 ? T(1.0) / r : r;
}

// The input k of f as the function sees it: snapped to a breakpoint if asked, then clamped.
template <typename T>
T FunctionInput(const DavemlFunction& f, const std::vector<T>& s, int k) {
  const DavemlFunction::Input& in = f.inputs[k];
  T xk = s[in.variable];
  const double v = ValueOf(xk);
  if (in.snap != DavemlFunction::Input::Snap::kNone && f.gridded) {
    const std::vector<double>& bp = f.table.axes()[k].breakpoints;
    const auto up = std::upper_bound(bp.begin(), bp.end(), v);  // first > v
    const double below = up == bp.begin() ? bp.front() : *(up - 1);
    const double above = up == bp.end() ? bp.back() : *up;
    const double at = in.snap == DavemlFunction::Input::Snap::kFloor     ? below
                      : in.snap == DavemlFunction::Input::Snap::kCeiling ? (v == below ? below : above)
                      : (v - below <= above - v ? below : above);
    xk = T(at);
  }
  if (ValueOf(xk) < in.lo) xk = T(in.lo);
  else if (ValueOf(xk) > in.hi) xk = T(in.hi);
  return xk;
}

}  // namespace daveml_detail

template <typename T>
DavemlStatus DavemlModel::LocateKeyed(const DavemlFunction& f, DavemlWorkspace<T>* ws,
                                      const TableAxisWeights<T>** weights) const {
  // Each input's lookup is made once per evaluation and shared by every function with the
  // same axis key (AssignAxisKeys); the table then only combines the weights.
  const int d = static_cast<int>(f.inputs.size());
  for (int k = 0; k < d; ++k) {
    const int key = f.inputs[k].axis_key;
    TableAxisWeights<T>& w = ws->axis_weights[key];
    if (ws->axis_stamp[key] != ws->stamp) {
      const TableStatus ts = f.table.LocateAxis(k, daveml_detail::FunctionInput(f, ws->slots, k), &w);
      if (!ts.ok)
        return {false, file + ": function '" + f.name + "': " + ts.Message(f.table.name(), f.table.axes())};
      ws->axis_stamp[key] = ws->stamp;
    }
    weights[k] = &w;
  }
  return {};
}

template <typename T>
DavemlStatus DavemlModel::EvaluateBank(const DavemlBank& bank, DavemlWorkspace<T>* ws) const {
  const DavemlFunction& f = functions[bank.function];
  const TableAxisWeights<T>* weights[kMaxTableAxes];
  {
    DavemlStatus st = LocateKeyed(f, ws, weights);
    if (!st.ok) return st;
  }
  const int m = static_cast<int>(bank.outputs.size());
  std::vector<T>& s = ws->slots;
  // The outputs are consecutive slots (Specialized places every bank: PlaceBankOutputs).
  T* dst = s.data() + bank.first_output;
  const int* add = bank.addends.data();  // empty, or one per member
  if (f.table.dimension() == 1 && weights[0]->count == 2) {
    // One linear cell (nearly every bank): one pass, the sum formed as in the loop below.
    const T w0 = T(1.0) * weights[0]->w[0], w1 = T(1.0) * weights[0]->w[1];
    const double* v0 = bank.values.data() + static_cast<std::ptrdiff_t>(weights[0]->first) * m;
    const double* v1 = v0 + m;
    if (bank.addends.empty()) {
      for (int j = 0; j < m; ++j) dst[j] = T(0.0) + w0 * v0[j] + w1 * v1[j];
    } else {
      for (int j = 0; j < m; ++j) dst[j] = s[add[j]] + (T(0.0) + w0 * v0[j] + w1 * v1[j]);
    }
    return {};
  }
  const double* values = bank.values.data();
  if (f.table.dimension() == 2 && weights[0]->count == 2 && weights[1]->count == 2) {
    // One bilinear cell (the flap tables): each member's sum over the 4 nodes in one pass,
    // nodes, weights and order as in the loop below.
    const int stride0 = static_cast<int>(f.table.axes()[1].breakpoints.size());
    const auto node = [&](int a, int b, T* w) {
      T weight(1.0);
      weight *= weights[0]->w[a];
      weight *= weights[1]->w[b];
      *w = weight;
      const int flat = (weights[0]->first + a) * stride0 + weights[1]->first + b;
      return values + static_cast<std::ptrdiff_t>(flat) * m;
    };
    T w00, w01, w10, w11;
    const double *v00 = node(0, 0, &w00), *v01 = node(0, 1, &w01);
    const double *v10 = node(1, 0, &w10), *v11 = node(1, 1, &w11);
    const auto cell = [&](int j) {
      T sum(0.0);
      sum += w00 * v00[j];
      sum += w01 * v01[j];
      sum += w10 * v10[j];
      sum += w11 * v11[j];
      return sum;
    };
    if (bank.addends.empty()) {
      for (int j = 0; j < m; ++j) dst[j] = cell(j);
    } else {
      for (int j = 0; j < m; ++j) dst[j] = s[add[j]] + cell(j);
    }
    return {};
  }
  T* sum = ws->bank_sums.data();
  for (int j = 0; j < m; ++j) sum[j] = T(0.0);
  // The node box in GriddedTable::Combine's order (last axis fastest), each node's weight
  // formed as there (1 · w_0 · w_1 …), then added to every member's sum.
  const std::vector<TableAxis>& axes = f.table.axes();
  const int d = static_cast<int>(axes.size());
  std::array<int, kMaxTableAxes> stride{}, idx{};
  stride[d - 1] = 1;
  for (int k = d - 2; k >= 0; --k) stride[k] = stride[k + 1] * static_cast<int>(axes[k + 1].breakpoints.size());
  while (true) {
    int flat = 0;
    T weight(1.0);
    for (int k = 0; k < d; ++k) {
      flat += (weights[k]->first + idx[k]) * stride[k];
      weight *= weights[k]->w[idx[k]];
    }
    const double* v = values + static_cast<std::ptrdiff_t>(flat) * m;
    for (int j = 0; j < m; ++j) sum[j] += weight * v[j];
    int k = d - 1;
    while (k >= 0 && ++idx[k] == weights[k]->count) idx[k--] = 0;
    if (k < 0) break;
  }
  if (bank.addends.empty()) {
    for (int j = 0; j < m; ++j) dst[j] = sum[j];
  } else {
    for (int j = 0; j < m; ++j) dst[j] = s[add[j]] + sum[j];
  }
  return {};
}

template <typename T>
DavemlStatus DavemlModel::EvaluateFunction(const DavemlFunction& f, DavemlWorkspace<T>* ws) const {
  std::vector<T>& s = ws->slots;
  const int d = static_cast<int>(f.inputs.size());
  const auto input = [&](int k) { return daveml_detail::FunctionInput(f, s, k); };
  const auto failed = [&](const TableStatus& ts) {
    return DavemlStatus{false, file + ": function '" + f.name + "': " +
                                   ts.Message(f.table.name(), f.table.axes())};
  };
  if (f.keyed) {
    const TableAxisWeights<T>* weights[kMaxTableAxes];
    DavemlStatus st = LocateKeyed(f, ws, weights);
    if (!st.ok) return st;
    s[f.output] = f.table.Combine(weights, f.table.values().data());
    return {};
  }
  T x[kMaxTableAxes];
  for (int k = 0; k < d; ++k) x[k] = input(k);
  if (f.gridded) {
    const TableStatus ts = f.table.Evaluate(x, &s[f.output]);
    if (!ts.ok) return failed(ts);
    return {};
  }
  // Ungridded: the nearest data point in coordinates scaled by each axis' data range.
  const int n = static_cast<int>(f.point_values.size());
  int best = -1;
  double best_d2 = std::numeric_limits<double>::infinity();
  for (int p = 0; p < n; ++p) {
    double d2 = 0.0;
    for (int k = 0; k < d; ++k) {
      const double dk = (ValueOf(x[k]) - f.points[p * d + k]) * f.point_scale[k];
      d2 += dk * dk;
    }
    if (d2 < best_d2) {
      best_d2 = d2;
      best = p;
    }
  }
  if (best < 0) return {false, file + ": function '" + f.name + "': no data point is finite-distance from the inputs"};
  s[f.output] = T(f.point_values[best]);
  return {};
}

template <typename T>
DavemlStatus DavemlModel::Evaluate(DavemlWorkspace<T>* ws) const {
  using std::abs; using std::acos; using std::asin; using std::atan; using std::atan2;
  using std::ceil; using std::cos; using std::exp; using std::floor; using std::log;
  using std::log10; using std::pow; using std::sin; using std::tan;
  using daveml_detail::Truth;
  std::vector<T>& s = ws->slots;
  if (ws->axis_stamp.size() != static_cast<size_t>(num_axis_keys)) {  // a workspace of another model
    ws->axis_weights.assign(num_axis_keys, TableAxisWeights<T>{});
    ws->axis_stamp.assign(num_axis_keys, 0u);
    ws->stamp = 0;
  }
  if (ws->bank_sums.size() < static_cast<size_t>(max_bank_size)) ws->bank_sums.assign(max_bank_size, T(0.0));
  if (++ws->stamp == 0) {  // wrapped after 2^32 evaluations: forget every lookup
    std::fill(ws->axis_stamp.begin(), ws->axis_stamp.end(), 0u);
    ws->stamp = 1;
  }
  for (const DavemlInstruction& ins : program) {
    const int* a = args.data() + ins.arg0;
    T& out = s[ins.dst];
    switch (ins.op) {
      case DavemlOp::kConst: out = T(ins.k); break;
      case DavemlOp::kCopy: out = s[a[0]]; break;
      case DavemlOp::kPlus: {
        T r = s[a[0]];
        for (int i = 1; i < ins.nargs; ++i) r += s[a[i]];
        out = r;
        break;
      }
      case DavemlOp::kMinus: out = s[a[0]] - s[a[1]]; break;
      case DavemlOp::kNeg: out = -s[a[0]]; break;
      case DavemlOp::kTimes: {
        T r = s[a[0]];
        for (int i = 1; i < ins.nargs; ++i) r *= s[a[i]];
        out = r;
        break;
      }
      case DavemlOp::kDivide: out = s[a[0]] / s[a[1]]; break;
      case DavemlOp::kPow: out = pow(s[a[0]], s[a[1]]); break;
      case DavemlOp::kPowConst: {
        const double k = ins.k;
        if (k == std::round(k) && std::abs(k) <= 16) out = daveml_detail::IntegerPower(s[a[0]], static_cast<int>(k));
        else if (k == 0.5) out = SafeSqrt(s[a[0]]);
        else out = pow(s[a[0]], k);
        break;
      }
      case DavemlOp::kSin: out = sin(s[a[0]]); break;
      case DavemlOp::kCos: out = cos(s[a[0]]); break;
      case DavemlOp::kTan: out = tan(s[a[0]]); break;
      case DavemlOp::kAsin: out = asin(s[a[0]]); break;
      case DavemlOp::kAcos: out = acos(s[a[0]]); break;
      case DavemlOp::kAtan: out = atan(s[a[0]]); break;
      case DavemlOp::kAtan2: out = atan2(s[a[0]], s[a[1]]); break;
      case DavemlOp::kAbs: out = ValueOf(s[a[0]]) < 0.0 ? T(-s[a[0]]) : s[a[0]]; break;
      case DavemlOp::kExp: out = exp(s[a[0]]); break;
      case DavemlOp::kLn: out = log(s[a[0]]); break;
      case DavemlOp::kLog10: out = log10(s[a[0]]); break;
      case DavemlOp::kSqrt: out = SafeSqrt(s[a[0]]); break;
      case DavemlOp::kFloor: out = T(std::floor(ValueOf(s[a[0]]))); break;
      case DavemlOp::kCeil: out = T(std::ceil(ValueOf(s[a[0]]))); break;
      case DavemlOp::kMax: {
        int best = a[0];
        for (int i = 1; i < ins.nargs; ++i) if (ValueOf(s[a[i]]) > ValueOf(s[best])) best = a[i];
        out = s[best];
        break;
      }
      case DavemlOp::kMin: {
        int best = a[0];
        for (int i = 1; i < ins.nargs; ++i) if (ValueOf(s[a[i]]) < ValueOf(s[best])) best = a[i];
        out = s[best];
        break;
      }
      case DavemlOp::kLt: out = T(ValueOf(s[a[0]]) < ValueOf(s[a[1]]) ? 1.0 : 0.0); break;
      case DavemlOp::kLeq: out = T(ValueOf(s[a[0]]) <= ValueOf(s[a[1]]) ? 1.0 : 0.0); break;
      case DavemlOp::kGt: out = T(ValueOf(s[a[0]]) > ValueOf(s[a[1]]) ? 1.0 : 0.0); break;
      case DavemlOp::kGeq: out = T(ValueOf(s[a[0]]) >= ValueOf(s[a[1]]) ? 1.0 : 0.0); break;
      case DavemlOp::kEq: out = T(ValueOf(s[a[0]]) == ValueOf(s[a[1]]) ? 1.0 : 0.0); break;
      case DavemlOp::kNeq: out = T(ValueOf(s[a[0]]) != ValueOf(s[a[1]]) ? 1.0 : 0.0); break;
      case DavemlOp::kAnd: {
        double r = 1.0;
        for (int i = 0; i < ins.nargs; ++i) r *= Truth(ValueOf(s[a[i]]));
        out = T(r);
        break;
      }
      case DavemlOp::kOr: {
        double r = 0.0;
        for (int i = 0; i < ins.nargs; ++i) r = std::max(r, Truth(ValueOf(s[a[i]])));
        out = T(r);
        break;
      }
      case DavemlOp::kXor: {
        int count = 0;
        for (int i = 0; i < ins.nargs; ++i) count += Truth(ValueOf(s[a[i]])) > 0.0;
        out = T(count % 2 == 1 ? 1.0 : 0.0);
        break;
      }
      case DavemlOp::kNot: out = T(ValueOf(s[a[0]]) == 0.0 ? 1.0 : 0.0); break;
      case DavemlOp::kPiecewise: {
        // args: value_0, condition_0, value_1, condition_1, …, [otherwise]
        const bool has_otherwise = ins.k != 0.0;
        const int pieces = (ins.nargs - (has_otherwise ? 1 : 0)) / 2;
        int chosen = -1;
        for (int i = 0; i < pieces && chosen < 0; ++i)
          if (ValueOf(s[a[2 * i + 1]]) != 0.0) chosen = a[2 * i];
        if (chosen < 0 && has_otherwise) chosen = a[ins.nargs - 1];
        out = chosen < 0 ? T(std::numeric_limits<double>::quiet_NaN()) : s[chosen];
        break;
      }
      case DavemlOp::kFunction: {
        DavemlStatus st = EvaluateFunction(functions[ins.function], ws);
        if (!st.ok) return st;
        break;
      }
      case DavemlOp::kAdd2: out = s[a[0]] + s[a[1]]; break;
      case DavemlOp::kMul2: out = s[a[0]] * s[a[1]]; break;
      case DavemlOp::kMulAdd: out = s[a[0]] + s[a[1]] * s[a[2]]; break;
      case DavemlOp::kMulAddBatch:
        for (int i = 0; i < ins.nargs; i += 4) s[a[i]] = s[a[i + 1]] + s[a[i + 2]] * s[a[i + 3]];
        break;
      case DavemlOp::kBank: {
        DavemlStatus st = EvaluateBank(banks[ins.function], ws);
        if (!st.ok) return st;
        break;
      }
      case DavemlOp::kLimit:
        if (ValueOf(out) < ins.lo) out = T(ins.lo);
        else if (ValueOf(out) > ins.hi) out = T(ins.hi);
        break;
    }
  }
  return {};
}

}  // namespace sepsim::sim

// Instantiation of the evaluation for one scalar type (daveml_eval_double.cc,
// daveml_eval_jet.cc).
#define SEPSIM_DEFINE_DAVEML_EVAL(T)   \
  template struct DavemlWorkspace<T>; \
  template DavemlStatus DavemlModel::Evaluate(DavemlWorkspace<T>*) const;
