// The recorded samples of a run: rows of equal width (one value per channel) in ONE
// contiguous buffer, instead of one heap vector per sample.
//
// Why: a Jet8 value is 72 bytes, so a sample of ~100 channels is 7 kB; with one vector per
// sample, recording NESC case 9's 301 samples cost 87 % of a Jet8 run (malloc and the page
// faults of a heap that grows and is trimmed again every run: BENCHMARKS.md). One buffer
// reserved for the expected number of rows is one allocation, reused by the allocator from
// run to run.
//
// The buffer of a destroyed table is kept as this thread's spare (the largest one, up
// to kMaxSpareBytes) and taken by the next table that reserves no more than it holds: runs in
// a loop (Monte Carlo, benchmarks, calibration) then reuse one buffer instead of handing
// ~0.2–2 MB back to the allocator after every run. glibc trims its heap when such a free
// leaves more than its trim threshold on top, and the next run page-faults the memory in
// again: a third of a 1 ms cluster run (BENCHMARKS.md).
//
// Reading looks like std::vector<std::vector<T>>: samples.size(), samples[k][c],
// samples.back()[0], for (const auto& row : samples). A row converts to std::vector<T> when
// a caller needs one (a copy).
#pragma once

#include <cstddef>
#include <iterator>
#include <stdexcept>
#include <string>
#include <vector>

namespace sepsim::sim {

template <typename T>
class SampleTable {
 public:
  /// A read-only view of one row (valid until the table grows).
  class Row {
   public:
    Row(const T* p, size_t n) : p_(p), n_(n) {}
    const T& operator[](size_t c) const { return p_[c]; }
    size_t size() const { return n_; }
    const T* begin() const { return p_; }
    const T* end() const { return p_ + n_; }
    const T* data() const { return p_; }
    operator std::vector<T>() const { return std::vector<T>(p_, p_ + n_); }  // NOLINT

   private:
    const T* p_;
    size_t n_;
  };
  /// A writable view of one row.
  class MutableRow {
   public:
    MutableRow(T* p, size_t n) : p_(p), n_(n) {}
    T& operator[](size_t c) const { return p_[c]; }
    size_t size() const { return n_; }
    T* begin() const { return p_; }
    T* end() const { return p_ + n_; }
    operator Row() const { return Row(p_, n_); }                                // NOLINT
    operator std::vector<T>() const { return std::vector<T>(p_, p_ + n_); }  // NOLINT

   private:
    T* p_;
    size_t n_;
  };
  class const_iterator {
   public:
    using iterator_category = std::random_access_iterator_tag;
    using value_type = Row;
    using difference_type = std::ptrdiff_t;
    using pointer = void;
    using reference = Row;
    const_iterator(const SampleTable* t, size_t k) : t_(t), k_(k) {}
    Row operator*() const { return (*t_)[k_]; }
    const_iterator& operator++() { ++k_; return *this; }
    const_iterator& operator--() { --k_; return *this; }
    const_iterator operator+(difference_type d) const { return {t_, k_ + d}; }
    difference_type operator-(const const_iterator& o) const {
      return static_cast<difference_type>(k_) - static_cast<difference_type>(o.k_);
    }
    bool operator==(const const_iterator& o) const { return k_ == o.k_; }
    bool operator!=(const const_iterator& o) const { return k_ != o.k_; }

   private:
    const SampleTable* t_;
    size_t k_;
  };

  SampleTable() = default;
  /// Rows of `width` values (0: the width of the first row pushed).
  explicit SampleTable(size_t width) : width_(width) {}
  SampleTable(const SampleTable&) = default;
  SampleTable(SampleTable&&) noexcept = default;
  SampleTable& operator=(const SampleTable&) = default;
  SampleTable& operator=(SampleTable&&) noexcept = default;
  ~SampleTable() { KeepAsSpare(&values_); }

  size_t size() const { return rows_; }
  bool empty() const { return rows_ == 0; }
  size_t width() const { return width_; }
  Row operator[](size_t k) const { return Row(values_.data() + k * width_, width_); }
  MutableRow operator[](size_t k) { return MutableRow(values_.data() + k * width_, width_); }
  Row front() const { return (*this)[0]; }
  Row back() const { return (*this)[rows_ - 1]; }
  MutableRow front() { return (*this)[0]; }
  MutableRow back() { return (*this)[rows_ - 1]; }
  const_iterator begin() const { return {this, 0}; }
  const_iterator end() const { return {this, rows_}; }

  /// Room for `rows` rows of the current width (or of `width` if none is set yet).
  void reserve(size_t rows, size_t width = 0) {
    if (width_ == 0) width_ = width;
    const size_t n = rows * width_;
    if (values_.capacity() < n && values_.empty() && spare_ != nullptr && spare_->capacity() >= n) {
      values_.swap(*spare_);  // this thread's spare (emptied when kept); it gets ours (empty)
    }
    values_.reserve(n);
  }
  /// Appends a row; every row has the width of the first.
  /// @throws std::invalid_argument on a row of another width
  template <typename Container>
  void push_back(const Container& row) {
    if (rows_ == 0 && width_ == 0) width_ = row.size();
    if (row.size() != width_)
      throw std::invalid_argument("SampleTable: a row of " + std::to_string(row.size()) +
                                  " values in a table of width " + std::to_string(width_));
    values_.insert(values_.end(), row.begin(), row.end());
    ++rows_;
  }
  void clear() {
    values_.clear();
    rows_ = 0;
  }

 private:
  /// Buffers above this are freed as usual (a long run's table is not held for good).
  static constexpr size_t kMaxSpareBytes = size_t{16} << 20;
  /// Keeps *v's storage as this thread's spare if it is larger than the current one (and
  /// empties *v); does nothing once the thread's spare has been destroyed (thread exit).
  static void KeepAsSpare(std::vector<T>* v) {
    const size_t bytes = v->capacity() * sizeof(T);
    if (bytes == 0 || bytes > kMaxSpareBytes || spare_dead_) return;
    if (spare_ == nullptr) {
      spare_owner_.live = true;  // first use in this thread: constructs the owner
      spare_ = &spare_owner_.buffer;
    }
    if (v == spare_ || v->capacity() <= spare_->capacity()) return;
    v->clear();
    v->swap(*spare_);
  }
  struct SpareOwner {
    std::vector<T> buffer;
    bool live = false;
    ~SpareOwner() {
      spare_ = nullptr;
      spare_dead_ = true;
    }
  };
  // spare_ and spare_dead_ are trivially destructible, so tables destroyed after the
  // thread's thread_local objects (statics at exit) still read them safely.
  static thread_local SpareOwner spare_owner_;
  static thread_local std::vector<T>* spare_;
  static thread_local bool spare_dead_;

  std::vector<T> values_;  ///< row-major: values_[k * width_ + c]
  size_t width_ = 0;
  size_t rows_ = 0;
};

template <typename T>
thread_local typename SampleTable<T>::SpareOwner SampleTable<T>::spare_owner_;
template <typename T>
thread_local std::vector<T>* SampleTable<T>::spare_ = nullptr;
template <typename T>
thread_local bool SampleTable<T>::spare_dead_ = false;

}  // namespace sepsim::sim
