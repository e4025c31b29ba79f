#include "optimize/batch.h"

#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cmath>
#include <exception>
#include <limits>
#include <mutex>
#include <thread>

namespace sepsim::optimize {

namespace {

using Clock = std::chrono::steady_clock;

double SecondsSince(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

std::string FormatDuration(double seconds) {
  if (!std::isfinite(seconds)) return "--:--";
  const long total = std::lround(std::max(0.0, seconds));
  char buffer[32];
  std::snprintf(buffer, sizeof buffer, "%ld:%02ld:%02ld", total / 3600, (total / 60) % 60,
                total % 60);
  return buffer;
}

}  // namespace

BatchSummary RunBatch(const std::vector<uint64_t>& indices, const SampleFunction& fn,
                      const BatchOptions& options) {
  const Clock::time_point start = Clock::now();
  int threads = options.threads;
  if (threads <= 0) threads = static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  threads = static_cast<int>(std::min<size_t>(static_cast<size_t>(threads),
                                              std::max<size_t>(1, indices.size())));
  const uint64_t total =
      options.total > 0 ? options.total : options.already_done + indices.size();

  std::atomic<size_t> next{0};
  std::atomic<bool> stop{false};
  std::mutex progress_mutex;  // guards everything below
  uint64_t ran = 0, failed = 0;
  double last_report_s = -std::numeric_limits<double>::infinity();
  std::exception_ptr fatal;

  auto snapshot = [&]() {
    BatchProgress p;
    p.done = options.already_done + ran;
    p.total = total;
    p.failed = failed;
    p.elapsed_s = SecondsSince(start);
    p.rate = (ran > 0 && p.elapsed_s > 0.0) ? static_cast<double>(ran) / p.elapsed_s : 0.0;
    p.eta_s = p.rate > 0.0 ? static_cast<double>(total > p.done ? total - p.done : 0) / p.rate
                           : std::numeric_limits<double>::infinity();
    return p;
  };

  auto worker = [&]() {
    while (!stop.load(std::memory_order_relaxed) &&
           !(options.cancel && options.cancel->load(std::memory_order_relaxed))) {
      const size_t k = next.fetch_add(1, std::memory_order_relaxed);
      if (k >= indices.size()) return;
      const uint64_t index = indices[k];
      SampleRecord record;
      try {
        record = fn(index);
      } catch (const std::exception& e) {
        record = SampleRecord{};
        record.ok = false;
        record.reason = e.what();
      } catch (...) {
        record = SampleRecord{};
        record.ok = false;
        record.reason = "unknown exception";
      }
      if (!record.ok && record.reason.empty()) record.reason = "failed (no reason given)";
      if (!record.ok && record.values.empty() && options.failure_values) {
        try {
          record.values = options.failure_values(index);
        } catch (...) {
          // The failure stays recorded without its values.
        }
      }
      record.index = index;
      try {
        if (options.on_record) options.on_record(record);
      } catch (...) {
        std::lock_guard<std::mutex> lock(progress_mutex);
        if (!fatal) fatal = std::current_exception();
        stop = true;
        return;
      }
      std::lock_guard<std::mutex> lock(progress_mutex);
      ++ran;
      if (!record.ok) ++failed;
      if (options.progress) {
        const double now = SecondsSince(start);
        if (now - last_report_s >= options.progress_interval_s) {
          last_report_s = now;
          options.progress(snapshot());
        }
      }
    }
  };

  std::vector<std::thread> pool;
  for (int t = 1; t < threads; ++t) pool.emplace_back(worker);
  worker();  // the calling thread works too
  for (std::thread& t : pool) t.join();

  if (fatal) std::rethrow_exception(fatal);
  if (options.progress) options.progress(snapshot());
  return BatchSummary{ran, failed, SecondsSince(start)};
}

std::vector<SampleRecord> RunBatch(uint64_t num_samples, int threads, const SampleFunction& fn,
                                   const std::function<void(const BatchProgress&)>& progress) {
  std::vector<uint64_t> indices(num_samples);
  for (uint64_t i = 0; i < num_samples; ++i) indices[i] = i;
  std::vector<SampleRecord> records(num_samples);
  BatchOptions options;
  options.threads = threads;
  options.progress = progress;
  // Each index writes only its own slot: no lock needed.
  options.on_record = [&](const SampleRecord& r) { records[r.index] = r; };
  RunBatch(indices, fn, options);
  return records;
}

std::vector<uint64_t> PendingIndices(uint64_t num_samples, const SampleLog& done, int rank,
                                     int ranks) {
  if (ranks < 1 || rank < 0 || rank >= ranks) {
    throw std::invalid_argument("PendingIndices: need 0 <= rank < ranks");
  }
  std::vector<uint64_t> out;
  for (uint64_t i = static_cast<uint64_t>(rank); i < num_samples;
       i += static_cast<uint64_t>(ranks)) {
    if (!done.IsDone(i)) out.push_back(i);
  }
  return out;
}

std::string FormatProgress(const BatchProgress& p) {
  const double percent =
      p.total > 0 ? 100.0 * static_cast<double>(p.done) / static_cast<double>(p.total) : 100.0;
  char buffer[160];
  std::snprintf(buffer, sizeof buffer, "%8llu/%llu  %5.1f %%  %.1f samples/s  ETA %s",
                static_cast<unsigned long long>(p.done),
                static_cast<unsigned long long>(p.total), percent, p.rate,
                FormatDuration(p.eta_s).c_str());
  std::string s = buffer;
  if (p.failed > 0) s += "  " + std::to_string(p.failed) + " failed";
  return s;
}

ProgressLine::ProgressLine(std::FILE* stream)
    : stream_(stream), enabled_(stream != nullptr && ::isatty(::fileno(stream)) == 1) {}

void ProgressLine::operator()(const BatchProgress& progress) {
  if (!enabled_) return;
  std::fprintf(stream_, "\r%s\x1b[K", FormatProgress(progress).c_str());
  std::fflush(stream_);
  printed_ = true;
}

void ProgressLine::Finish() {
  if (!enabled_ || !printed_) return;
  std::fputc('\n', stream_);
  std::fflush(stream_);
  printed_ = false;
}

}  // namespace sepsim::optimize
