// SampleTable: rows in one buffer, and the per-thread spare buffer that runs in a loop reuse
// (sample_table.h). The buffer identity is observed through the address of the first row.
#include "sim/dynamics/sample_table.h"

#include <gtest/gtest.h>

#include <thread>
#include <utility>
#include <vector>

namespace sepsim::sim {
namespace {

std::vector<double> Row(double base, size_t width) {
  std::vector<double> r(width);
  for (size_t c = 0; c < width; ++c) r[c] = base + static_cast<double>(c);
  return r;
}

/// Address of the first row: which buffer the table uses.
const double* First(const SampleTable<double>& t) { return t[0].data(); }

void Fill(SampleTable<double>* t, size_t rows, size_t width) {
  for (size_t k = 0; k < rows; ++k) t->push_back(Row(100.0 * k, width));
}

void ExpectRows(const SampleTable<double>& t, size_t rows, size_t width) {
  ASSERT_EQ(t.size(), rows);
  for (size_t k = 0; k < rows; ++k)
    for (size_t c = 0; c < width; ++c) EXPECT_EQ(t[k][c], 100.0 * k + c) << k << " " << c;
}

TEST(SampleTable, ADestroyedTablesBufferIsReusedByTheNextTableOfThisThread) {
  const double* first = nullptr;
  {
    SampleTable<double> a;
    a.reserve(200, 12);
    Fill(&a, 200, 12);
    ExpectRows(a, 200, 12);
    first = First(a);
  }
  // Without the spare the allocator would hand a's freed block to the next request of its
  // size: this one, so b could only get that address through the spare.
  std::vector<double> blocker(200 * 12, 1.0);
  EXPECT_NE(blocker.data(), first);
  SampleTable<double> b;
  b.reserve(150, 12);  // fits in the kept buffer
  Fill(&b, 150, 12);
  EXPECT_EQ(First(b), first);  // the same storage, not a fresh allocation
  ExpectRows(b, 150, 12);         // and nothing of the old rows shows through

  // A table that needs more than the spare holds allocates its own; the spare stays
  // with b's owner (b holds it now), so c cannot be given that address.
  SampleTable<double> c;
  c.reserve(1000, 12);
  Fill(&c, 1000, 12);
  EXPECT_NE(First(c), first);
  ExpectRows(c, 1000, 12);
}

TEST(SampleTable, MovesKeepTheRowsAndCopiesAreIndependent) {
  SampleTable<double> a;
  a.reserve(10, 4);
  Fill(&a, 10, 4);
  const double* p = First(a);
  SampleTable<double> moved(std::move(a));
  EXPECT_EQ(First(moved), p);  // a move takes the buffer, no copy
  ExpectRows(moved, 10, 4);
  SampleTable<double> copy = moved;
  moved.back()[0] = -1.0;
  ExpectRows(copy, 10, 4);
  SampleTable<double> assigned;
  assigned = std::move(copy);
  ExpectRows(assigned, 10, 4);
}

TEST(SampleTable, EachThreadHasItsOwnSpare) {
  const double* main_buffer = nullptr;
  {
    SampleTable<double> a;
    a.reserve(300, 8);
    Fill(&a, 300, 8);
    main_buffer = First(a);
  }  // kept as this thread's spare
  const double* other = nullptr;
  std::thread worker([&] {
    SampleTable<double> t;
    t.reserve(300, 8);
    Fill(&t, 300, 8);
    ExpectRows(t, 300, 8);
    other = First(t);
  });  // the worker's spare is freed at its exit
  worker.join();
  EXPECT_NE(other, main_buffer);  // main's spare is still held, so never handed to the worker
  std::vector<double> blocker(300 * 8, 1.0);  // would take a freed block of that size
  SampleTable<double> b;
  b.reserve(300, 8);
  Fill(&b, 300, 8);
  EXPECT_EQ(First(b), main_buffer);
  ExpectRows(b, 300, 8);
}

}  // namespace
}  // namespace sepsim::sim
