// The in-process mutation driver: runs a fuzz target (fuzz_targets.h) on its seed corpus
// and on mutations of it, with any compiler (the sanitizer build uses it; libFuzzer needs
// clang). It has no coverage instrumentation; instead it keeps every mutated input whose
// outcome (the reader's first message without its numbers and names, or "accepted") is new,
// so inputs that reach new errors and new accepted shapes become seeds in turn.
//
//   sepsim_fuzz TARGET [--runs N] [--seconds S] [--seed K] [--timeout S] [--corpus DIR]
//                      [--artifacts DIR]
//
// A crash (under ASan/UBSan: their report), a finding of the target (an error without a
// location) or an input that takes longer than --timeout (10 s of CPU time, all threads:
// a loaded machine does not make an input a hang; 6 times as long in wall time ends one
// that waits without computing) writes the input to
// ARTIFACTS/TARGET-crash.input or TARGET-hang.input and ends the process with a non-zero
// status. Otherwise it prints its figures and exits 0.
#include <fcntl.h>
#include <signal.h>
#include <sys/time.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#if defined(__SANITIZE_ADDRESS__)
#include <sanitizer/common_interface_defs.h>
#endif

#include "tests/fuzz/fuzz_targets.h"

namespace {

namespace fs = std::filesystem;
using sepsim::fuzz::Counts;
using sepsim::fuzz::Target;

// The input being run and where to keep it if it does not come back (signal-safe writes).
std::string g_current;
char g_crash_path[4096];
char g_hang_path[4096];

void Keep(const char* path) {
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  const char* p = g_current.data();
  size_t left = g_current.size();
  while (left > 0) {
    const ssize_t n = ::write(fd, p, left);
    if (n <= 0) break;
    p += n;
    left -= static_cast<size_t>(n);
  }
  ::close(fd);
  const char note[] = "\n==sepsim-fuzz== the input is in ";
  (void)!::write(2, note, sizeof note - 1);
  (void)!::write(2, path, std::strlen(path));
  (void)!::write(2, "\n", 1);
}

void OnCrash() { Keep(g_crash_path); }

void OnSignal(int number) {
  if (number == SIGALRM || number == SIGPROF) {
    const char note[] = "\n==sepsim-fuzz== an input ran longer than the timeout\n";
    (void)!::write(2, note, sizeof note - 1);
    Keep(g_hang_path);
    ::_exit(71);
  }
  Keep(g_crash_path);
  ::signal(number, SIG_DFL);
  ::raise(number);
}

// CPU time of the process (every thread) [s].
double CpuSeconds() {
  timespec t{};
  ::clock_gettime(CLOCK_PROCESS_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

// SIGPROF after `seconds` of CPU time, SIGALRM after 6 × `seconds` of wall time (0: off).
void SetTimers(unsigned seconds) {
  itimerval cpu{};
  cpu.it_value.tv_sec = seconds;
  ::setitimer(ITIMER_PROF, &cpu, nullptr);
  ::alarm(6 * seconds);
}

std::string ReadFile(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

// Values that break readers: limits of double and long, non-numbers, signs, tiny steps.
const std::vector<std::string> kNumbers = {
    "0", "-0", "1", "-1", "1e308", "-1e308", "1e-308", "4.9e-324", "1e309", "nan", "inf", "-inf",
    ".nan", ".inf", "9223372036854775807", "9223372036854775808", "-9223372036854775809",
    "2147483648", "1e19", "1e-300", "0x10", "1e", "--1", "1.7976931348623157e308", "3e12"};
// Tokens of the YAML, XML and CSV the readers see, and pieces of unit expressions.
const std::vector<std::string> kTokens = {
    ":", ": ", "\n", "\n  ", "- ", "[", "]", "{", "}", ",", "#", "&a ", "*a", "!!str ", "|", ">",
    "\"", "'", "~", "null", "true", " deg", " rad", " ft", " m", " kg", " slug", " lbm", " s",
    " m/s", " deg/s", " kg*m^2", " slug*ft^2", " psf", " %", "^2", "^-1", "*", "/", "(", ")",
    "=", "1:2:0.5", ":0:", "<", ">", "</", "/>", "<![CDATA[", "]]>", "&amp;", "&#0;", "&#xD800;",
    "<!--", "-->", "\xff", "\xc0\x80", "\xed\xa0\x80", "\xe2\x82", "\t", "\r\n", ";", "{s}"};

class Mutator {
 public:
  Mutator(uint64_t seed, const std::vector<std::string>& seeds) : random_(seed) {
    // Words of the seeds (keys, names, element names) as extra tokens.
    std::set<std::string> words;
    for (const std::string& s : seeds) {
      std::string w;
      for (char c : s + " ") {
        if (std::isalnum(static_cast<unsigned char>(c)) || c == '_') {
          w += c;
        } else {
          if (w.size() >= 2 && words.size() < 4000) words.insert(w);
          w.clear();
        }
      }
    }
    words_.assign(words.begin(), words.end());
  }

  std::string Mutate(const std::string& input, const std::vector<std::string>& corpus) {
    std::string s = input;
    const int n = 1 + static_cast<int>(Below(4));
    for (int i = 0; i < n; ++i) Once(&s, corpus);
    return s;
  }

  uint64_t Below(uint64_t n) { return n == 0 ? 0 : random_() % n; }

 private:
  const std::string& Pick(const std::vector<std::string>& v) { return v[Below(v.size())]; }

  void Once(std::string* s, const std::vector<std::string>& corpus) {
    const size_t size = s->size();
    const size_t at = Below(size + 1);
    switch (Below(10)) {
      case 0:  // flip a bit
        if (size) (*s)[Below(size)] ^= static_cast<char>(1u << Below(8));
        break;
      case 1:  // a byte
        if (size) (*s)[Below(size)] = static_cast<char>(Below(256));
        break;
      case 2: {  // delete a range
        if (!size) break;
        const size_t from = Below(size);
        s->erase(from, 1 + Below(std::min<size_t>(32, size - from)));
        break;
      }
      case 3: {  // duplicate a range elsewhere
        if (!size) break;
        const size_t from = Below(size);
        const std::string piece = s->substr(from, 1 + Below(64));
        s->insert(Below(size + 1), piece);
        break;
      }
      case 4:  // a token
        s->insert(at, Pick(kTokens));
        break;
      case 5:  // a word of the seeds
        if (!words_.empty()) s->insert(at, Pick(words_));
        break;
      case 6:
      case 7: {  // a number replaced by one that breaks things
        std::vector<size_t> starts;
        for (size_t i = 0; i < size; ++i) {
          const bool digit = std::isdigit(static_cast<unsigned char>((*s)[i]));
          if (digit && (i == 0 || !std::isalnum(static_cast<unsigned char>((*s)[i - 1])))) starts.push_back(i);
        }
        if (starts.empty()) {
          s->insert(at, Pick(kNumbers));
          break;
        }
        const size_t from = starts[Below(starts.size())];
        size_t to = from;
        while (to < size && (std::isalnum(static_cast<unsigned char>((*s)[to])) || (*s)[to] == '.' ||
                             (*s)[to] == '-' || (*s)[to] == '+'))
          ++to;
        s->replace(from, to - from, Pick(kNumbers));
        break;
      }
      case 8: {  // splice in a piece of another input
        const std::string& other = Pick(corpus);
        if (other.empty()) break;
        const size_t from = Below(other.size());
        s->insert(at, other.substr(from, 1 + Below(256)));
        break;
      }
      default: {  // swap two lines
        std::vector<std::string> lines;
        std::istringstream in(*s);
        std::string line;
        while (std::getline(in, line)) lines.push_back(line);
        if (lines.size() < 2) break;
        std::swap(lines[Below(lines.size())], lines[Below(lines.size())]);
        std::string out;
        for (const std::string& l : lines) out += l + "\n";
        *s = out;
      }
    }
  }

  std::mt19937_64 random_;
  std::vector<std::string> words_;
};

int Usage() {
  std::cerr << "usage: sepsim_fuzz TARGET [--runs N] [--seconds S] [--seed K] [--timeout S]\n"
               "                   [--corpus DIR] [--artifacts DIR]\ntargets:";
  for (const Target& t : sepsim::fuzz::Targets()) std::cerr << " " << t.name;
  std::cerr << " all\n";
  return 2;
}

struct Options {
  uint64_t runs = 10000;
  double seconds = 0.0;  ///< 0: no limit
  uint64_t seed = 1;
  unsigned timeout = 10;
  std::string corpus;  ///< default: tests/fuzz/corpus/<target>
  std::string artifacts = ".";
};

int Fuzz(const Target& target, const Options& o) {
  std::snprintf(g_crash_path, sizeof g_crash_path, "%s/%s-crash.input", o.artifacts.c_str(), target.name);
  std::snprintf(g_hang_path, sizeof g_hang_path, "%s/%s-hang.input", o.artifacts.c_str(), target.name);
  const fs::path dir = o.corpus.empty() ? fs::path(SEPSIM_SOURCE_DIR) / "tests" / "fuzz" / "corpus" / target.seeds
                                        : fs::path(o.corpus);
  std::vector<std::string> corpus;
  std::vector<fs::path> files;
  if (fs::is_directory(dir))
    for (const auto& e : fs::directory_iterator(dir))
      if (e.is_regular_file()) files.push_back(e.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& f : files) corpus.push_back(ReadFile(f));
  if (corpus.empty()) {
    std::cerr << target.name << ": no seeds in " << dir.string() << "\n";
    return 2;
  }
  size_t max_len = 0;
  for (const std::string& s : corpus) max_len = std::max(max_len, s.size());
  max_len = std::max<size_t>(2 * max_len, 4096);

  Mutator mutator(o.seed, corpus);
  Counts counts;
  std::set<std::string> outcomes;
  const auto start = std::chrono::steady_clock::now();
  double slowest = 0.0;
  auto run = [&](const std::string& input) {
    g_current = input;
    const double t0 = CpuSeconds();
    SetTimers(o.timeout);
    target.run(input, &counts);
    SetTimers(0);
    slowest = std::max(slowest, CpuSeconds() - t0);
    ++counts.inputs;
    return outcomes.insert(sepsim::fuzz::LastOutcome()).second;
  };
  const size_t seeds = corpus.size();
  for (size_t i = 0; i < seeds; ++i) run(corpus[i]);
  const Counts on_seeds = counts;
  while (counts.inputs < o.runs) {
    if (o.seconds > 0.0 &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > o.seconds)
      break;
    std::string input = mutator.Mutate(corpus[mutator.Below(corpus.size())], corpus);
    if (input.size() > max_len) input.resize(max_len);
    if (run(input) && corpus.size() < 5000) corpus.push_back(std::move(input));
  }
  const double elapsed = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("%-12s %8llu inputs in %7.1f s: %llu accepted and run (%llu of the %zu seeds), %llu rejected with a "
              "location, %llu refused by the model; %zu outcomes, corpus %zu; slowest input %.2f s of CPU\n",
              target.name, static_cast<unsigned long long>(counts.inputs), elapsed,
              static_cast<unsigned long long>(counts.accepted),
              static_cast<unsigned long long>(on_seeds.accepted), seeds,
              static_cast<unsigned long long>(counts.rejected),
              static_cast<unsigned long long>(counts.model_errors), outcomes.size(), corpus.size(), slowest);
  std::fflush(stdout);
  return 0;
}

}  // namespace

int main(int argc, char** argv) {
  if (argc < 2) return Usage();
  const std::string name = argv[1];
  Options o;
  for (int i = 2; i < argc; ++i) {
    const std::string a = argv[i];
    if (i + 1 >= argc) return Usage();
    const char* v = argv[++i];
    if (a == "--runs") o.runs = std::strtoull(v, nullptr, 10);
    else if (a == "--seconds") o.seconds = std::strtod(v, nullptr);
    else if (a == "--seed") o.seed = std::strtoull(v, nullptr, 10);
    else if (a == "--timeout") o.timeout = static_cast<unsigned>(std::strtoul(v, nullptr, 10));
    else if (a == "--corpus") o.corpus = v;
    else if (a == "--artifacts") o.artifacts = v;
    else return Usage();
  }
  ::signal(SIGALRM, OnSignal);
  ::signal(SIGPROF, OnSignal);
  ::signal(SIGABRT, OnSignal);
#if defined(__SANITIZE_ADDRESS__)
  // ASan reports SIGSEGV and SIGFPE itself (with the stack); it calls back to keep the input.
  __sanitizer_set_death_callback(OnCrash);
#else
  ::signal(SIGSEGV, OnSignal);
  ::signal(SIGFPE, OnSignal);
#endif
  (void)&OnCrash;
  if (name == "all") {
    if (!o.corpus.empty()) return Usage();
    for (const Target& t : sepsim::fuzz::Targets())
      if (const int rc = Fuzz(t, o)) return rc;
    return 0;
  }
  const Target* t = sepsim::fuzz::FindTarget(name);
  if (!t) return Usage();
  return Fuzz(*t, o);
}
