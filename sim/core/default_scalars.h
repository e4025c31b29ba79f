// The scalar types sepsim is instantiated for. This is the only place they are listed:
// every templated component of sim/ declares (`extern template`) and defines its
// explicit instantiations by applying one of these macros to a macro of its own that takes
// the scalar type, e.g.
//
//   // foo.h
//   #define SEPSIM_DECLARE_FOO(T) extern template struct Foo<T>;
//   SEPSIM_FOR_EACH_SCALAR(SEPSIM_DECLARE_FOO)
//
//   // foo.cc
//   #define SEPSIM_DEFINE_FOO(T) template struct Foo<T>;
//   SEPSIM_FOR_EACH_SCALAR(SEPSIM_DEFINE_FOO)
//
// Components whose Jet code is expensive to compile instantiate double in `foo_double.cc`
// and the Jet types in `foo_jet.cc` (SEPSIM_FOR_EACH_JET_SCALAR), so the two compile side by
// side. The definitions live in `foo_impl.h` (or in `foo.cc` when one file instantiates).
//
// The list: double and ceres::Jet<double, 8> (Jet8, the width the gradient drivers use).
// The CMake option SEPSIM_JET4 (preset `jet4`) adds ceres::Jet<double, 4> to the list; its
// test (tests/scalar_list_test.cc) runs a simulation in Jet4 and compares it with Jet8.
#pragma once

#include "sim/core/scalar.h"

#if defined(SEPSIM_WITH_JET4)
#define SEPSIM_FOR_EACH_JET_SCALAR(X) X(::sepsim::Jet8) X(::sepsim::Jet4)
#else
#define SEPSIM_FOR_EACH_JET_SCALAR(X) X(::sepsim::Jet8)
#endif

#define SEPSIM_FOR_EACH_SCALAR(X) X(double) SEPSIM_FOR_EACH_JET_SCALAR(X)
