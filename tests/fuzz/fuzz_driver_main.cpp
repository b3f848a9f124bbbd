// Runs a fuzz target without libFuzzer (the normal build, docs/reliability.md "Fuzzing"): every file
// of its seed corpus, then a fixed number of deterministic mutations of those seeds. A target lets
// through only what is not a documented refusal, so any exception reaching this driver is a finding;
// so is an input that runs too long (a hang) or needs more memory than the cap (std::bad_alloc).
//
//   fuzz_<name> <corpus folder or file>... [--mutations N] [--seed S] [--timeout SECONDS]
//               [--max-memory-mb MB] [--artifact-prefix PREFIX]
//
// Each failing input is written to <PREFIX><name>-<n> (-hang, -crash) so it can be rerun (give the file instead of
// the folder) and added to the corpus. Exit status: 0 when every input passed, 1 otherwise.
#include <fcntl.h>
#include <sys/resource.h>
#include <unistd.h>

#include <algorithm>
#include <cctype>
#include <chrono>
#include <csignal>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <exception>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <random>
#include <sstream>
#include <string>
#include <typeinfo>
#include <vector>

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);
extern "C" __attribute__((weak)) int LLVMFuzzerInitialize(int* argc, char*** argv);

// Whether a sanitizer is built in (gcc says so with a macro, clang through __has_feature).
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
constexpr bool kUnderSanitizer = true;
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer)
constexpr bool kUnderSanitizer = true;
#else
constexpr bool kUnderSanitizer = false;
#endif
#else
constexpr bool kUnderSanitizer = false;
#endif

namespace {

namespace fs = std::filesystem;
using Bytes = std::string;

struct Seed {
  std::string name;
  Bytes bytes;
};

// The mutations libFuzzer's own mutator starts from, drawn from a seeded std::mt19937 with plain modulo
// (not std::uniform_int_distribution, whose output differs between standard libraries) so every build
// runs exactly the same inputs.
class Mutator {
 public:
  explicit Mutator(std::uint32_t seed) : rng_(seed) {}

  Bytes Mutate(const std::vector<Seed>& seeds, std::size_t max_len) {
    Bytes b = seeds[Below(seeds.size())].bytes;
    const int ops = 1 + int(Below(4));
    for (int i = 0; i < ops; ++i) Apply(&b, seeds);
    if (b.size() > max_len) b.resize(max_len);
    return b;
  }

 private:
  std::size_t Below(std::size_t n) { return n == 0 ? 0 : std::size_t(rng_()) % n; }

  void Apply(Bytes* b, const std::vector<Seed>& seeds) {
    static const char kBytes[] = {0, 1, 0x7f, char(0x80), char(0xff), '0', '9', '-', '.', 'e', '"', ',', '[',
                                  ']', '{', '}', ':', '=', '\n', ' ', '#', '\\', 'n'};
    static const char* const kNumbers[] = {"0",          "-1",         "1e309",     "-1e309",
                                           "2147483648", "4294967295", "-2147483649", "18446744073709551616",
                                           "99999999999999999999999999", "nan", "1e-320", "65536", "1.5", "1e9"};
    static const std::uint32_t kWords[] = {0, 1, 0x7fffffffu, 0x80000000u, 0xffffffffu, 0xfffffffeu, 0x10000u, 4096};
    const std::size_t n = b->size();
    switch (Below(9)) {
      case 0:  // flip one bit
        if (n) (*b)[Below(n)] ^= char(1u << Below(8));
        break;
      case 1:  // one byte set to a value parsers treat specially
        if (n) (*b)[Below(n)] = kBytes[Below(sizeof kBytes)];
        break;
      case 2: {  // insert a few bytes
        const std::size_t k = 1 + Below(8);
        Bytes ins;
        for (std::size_t i = 0; i < k; ++i) ins += Below(2) ? char(rng_()) : kBytes[Below(sizeof kBytes)];
        b->insert(Below(n + 1), ins);
        break;
      }
      case 3:  // delete a range
        if (n) {
          const std::size_t at = Below(n);
          b->erase(at, 1 + Below(std::min<std::size_t>(16, n - at)));
        }
        break;
      case 4:  // truncate
        b->resize(Below(n + 1));
        break;
      case 5: {  // splice: this input's head, another seed's tail
        const Bytes& other = seeds[Below(seeds.size())].bytes;
        *b = b->substr(0, Below(n + 1)) + other.substr(Below(other.size() + 1));
        break;
      }
      case 6:  // copy a chunk elsewhere (repeats a record, an array element)
        if (n) {
          const std::size_t from = Below(n), len = 1 + Below(std::min<std::size_t>(64, n - from));
          b->insert(Below(n + 1), b->substr(from, len));
        }
        break;
      case 7: {  // a run of digits replaced by a number at a type's edge
        std::vector<std::size_t> starts;
        for (std::size_t i = 0; i < n; ++i)
          if (std::isdigit(static_cast<unsigned char>((*b)[i])) && (i == 0 || !std::isdigit(static_cast<unsigned char>((*b)[i - 1]))))
            starts.push_back(i);
        const char* num = kNumbers[Below(sizeof kNumbers / sizeof kNumbers[0])];
        if (starts.empty()) {
          b->insert(Below(n + 1), num);
          break;
        }
        const std::size_t at = starts[Below(starts.size())];
        std::size_t end = at;
        while (end < n && (std::isdigit(static_cast<unsigned char>((*b)[end])) || (*b)[end] == '.')) ++end;
        b->replace(at, end - at, num);
        break;
      }
      default: {  // a little-endian 32-bit word set to a count or size at a type's edge
        if (n < 4) break;
        const std::uint32_t w = kWords[Below(sizeof kWords / sizeof kWords[0])];
        const std::size_t at = Below(n - 3);
        for (int i = 0; i < 4; ++i) (*b)[at + i] = char((w >> (8 * i)) & 0xff);
        break;
      }
    }
  }

  std::mt19937 rng_;
};

std::string g_target;
std::string g_artifact_prefix = "fuzz-failure-";
int g_failures = 0;
// The input being run, for the hang report written from the alarm handler.
const Bytes* g_current = nullptr;
char g_current_label[256];

std::string WriteArtifact(const Bytes& input) {
  const std::string path = g_artifact_prefix + g_target + "-" + std::to_string(g_failures);
  std::ofstream(path, std::ios::binary).write(input.data(), std::streamsize(input.size()));
  return path;
}

// A hang (SIGALRM) or a crash (SIGSEGV, SIGABRT, ...): the input is written and the driver leaves.
// Only async-signal-safe calls here.
void OnFatalSignal(int sig) {
  const bool hang = sig == SIGALRM;
  char path[512];
  std::snprintf(path, sizeof path, "%s%s-%s", g_artifact_prefix.c_str(), g_target.c_str(), hang ? "hang" : "crash");
  const int fd = ::open(path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd >= 0 && g_current) {
    if (::write(fd, g_current->data(), g_current->size()) < 0) {
    }
    ::close(fd);
  }
  const char* what = hang ? "FAIL: an input ran past the timeout (a hang); written to "
                          : "FAIL: an input crashed the reader (a fatal signal); written to ";
  if (::write(2, what, std::strlen(what)) < 0 || ::write(2, path, std::strlen(path)) < 0 || ::write(2, " (", 2) < 0 ||
      ::write(2, g_current_label, std::strlen(g_current_label)) < 0 || ::write(2, ")\n", 2) < 0) {
  }
  ::_exit(1);
}

double RunOne(const Bytes& input, const std::string& label, unsigned timeout_s) {
  g_current = &input;
  std::snprintf(g_current_label, sizeof g_current_label, "%s", label.c_str());
  ::alarm(timeout_s);
  const auto t0 = std::chrono::steady_clock::now();
  std::string failure;
  try {
    LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
  } catch (const std::exception& e) {
    failure = std::string(typeid(e).name()) + ": " + e.what();
  } catch (...) {
    failure = "an exception that is not a std::exception";
  }
  ::alarm(0);
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  if (!failure.empty()) {
    ++g_failures;
    const std::string path = WriteArtifact(input);
    std::cerr << "FAIL (" << label << "): escaped " << failure << "\n  input written to " << path << "\n";
  }
  return seconds;
}

bool ReadBytes(const fs::path& p, Bytes* out) {
  std::ifstream in(p, std::ios::binary);
  if (!in) return false;
  std::ostringstream ss;
  ss << in.rdbuf();
  *out = ss.str();
  return true;
}

}  // namespace

int main(int argc, char** argv) {
  g_target = fs::path(argv[0]).filename().string();
  std::vector<std::string> inputs;
  long mutations = 0;
  std::uint32_t seed = 1;
  unsigned timeout_s = 10;
  long max_memory_mb = 4096;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) {
        std::cerr << g_target << ": " << a << " needs a value\n";
        std::exit(2);
      }
      return argv[++i];
    };
    if (a == "--mutations") mutations = std::stol(value());
    else if (a == "--seed") seed = std::uint32_t(std::stoul(value()));
    else if (a == "--timeout") timeout_s = unsigned(std::stoul(value()));
    else if (a == "--max-memory-mb") max_memory_mb = std::stol(value());
    else if (a == "--artifact-prefix") g_artifact_prefix = value();
    else inputs.push_back(a);
  }
  if (inputs.empty()) {
    std::cerr << "usage: " << g_target
              << " <corpus folder or file>... [--mutations N] [--seed S] [--timeout SECONDS] [--max-memory-mb MB]"
                 " [--artifact-prefix PREFIX]\n";
    return 2;
  }
  if (LLVMFuzzerInitialize) LLVMFuzzerInitialize(&argc, &argv);

  std::vector<Seed> seeds;
  for (const std::string& in : inputs) {
    std::vector<fs::path> files;
    if (fs::is_directory(in)) {
      for (const auto& e : fs::directory_iterator(in))
        if (e.is_regular_file()) files.push_back(e.path());
      std::sort(files.begin(), files.end());  // directory order differs between file systems
    } else {
      files.push_back(in);
    }
    for (const fs::path& f : files) {
      Seed s{f.filename().string(), {}};
      if (!ReadBytes(f, &s.bytes)) {
        std::cerr << g_target << ": cannot read " << f << "\n";
        return 2;
      }
      seeds.push_back(std::move(s));
    }
  }
  if (seeds.empty()) {
    std::cerr << g_target << ": no seed files in";
    for (const std::string& in : inputs) std::cerr << " " << in;
    std::cerr << "\n";
    return 2;
  }

  // A claimed size must not turn into gigabytes: with the address space capped, such an allocation
  // fails as std::bad_alloc, which the target lets through and this driver reports. Under a
  // sanitizer the cap would refuse the sanitizer's own shadow memory; its allocator reports
  // oversized allocations instead.
  if (max_memory_mb > 0 && !kUnderSanitizer) {
    rlimit lim{};
    lim.rlim_cur = lim.rlim_max = rlim_t(max_memory_mb) << 20;
    setrlimit(RLIMIT_AS, &lim);
  }
  for (int sig : {SIGALRM, SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, OnFatalSignal);

  std::size_t longest = 0;
  for (const Seed& s : seeds) longest = std::max(longest, s.bytes.size());
  const std::size_t max_len = std::max<std::size_t>(4096, 2 * longest);

  double slowest = 0;
  std::string slowest_label;
  auto track = [&](double seconds, const std::string& label) {
    if (seconds > slowest) slowest = seconds, slowest_label = label;
  };
  const auto t0 = std::chrono::steady_clock::now();
  for (const Seed& s : seeds) track(RunOne(s.bytes, "seed " + s.name, timeout_s), "seed " + s.name);
  Mutator mutator(seed);
  for (long m = 0; m < mutations; ++m) {
    const Bytes input = mutator.Mutate(seeds, max_len);
    const std::string label = "mutation " + std::to_string(m) + " of seed " + std::to_string(seed);
    track(RunOne(input, label, timeout_s), label);
  }
  const double total = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  std::cout << g_target << ": " << seeds.size() << " seeds and " << mutations << " mutations in " << total
            << " s, slowest " << slowest << " s (" << slowest_label << "), " << g_failures << " failing\n";
  return g_failures == 0 ? 0 : 1;
}
