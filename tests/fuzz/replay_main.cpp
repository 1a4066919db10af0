// The fuzz targets' driver in the normal build (no libFuzzer): runs a target's
// LLVMFuzzerTestOneInput on every file of its corpus folders, then on seeded
// random mutations of them (bit flips, byte changes, truncations, insertions,
// deletions, duplicated runs, splices of two files). The same seed gives the
// same inputs on every machine (common/rng.hpp), so a failure replays.
//
//   fuzz_X [--mutations N] [--seed S] [--max-seconds T] [--crash-dir D] CORPUS_DIR_OR_FILE...
//
// Exit 0 when every input returned; on an exception escaping the target, or a
// crash signal, the input is written to D/crash-<target>-<n> (D = the working
// directory by default), the cause printed, and the exit status is 1 (or the
// signal's). --max-seconds stops the mutations early (the count run is printed).
#include <algorithm>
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
#include <iterator>
#include <string>
#include <typeinfo>
#include <vector>

#include <fcntl.h>
#include <unistd.h>

#include "common/rng.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size);

namespace {

namespace fs = std::filesystem;

// The input being run, for the crash handlers.
const std::string* g_current = nullptr;
char g_crash_path[4096] = "";

void write_crash_input() {
  if (g_current == nullptr || g_crash_path[0] == '\0') return;
  const int fd = ::open(g_crash_path, O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) return;
  std::size_t done = 0;
  while (done < g_current->size()) {
    const ssize_t n = ::write(fd, g_current->data() + done, g_current->size() - done);
    if (n <= 0) break;
    done += static_cast<std::size_t>(n);
  }
  ::close(fd);
}

extern "C" void on_crash_signal(int sig) {
  write_crash_input();
  const char msg[] = "replay: crash signal; the input is in the crash file named above\n";
  (void)!::write(2, msg, sizeof msg - 1);
  std::signal(sig, SIG_DFL);
  std::raise(sig);
}

std::string read_bytes(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

// Bytes a mutation likes to write: boundaries of integer widths, JSON and
// number syntax, and the IEEE specials' leading bytes.
constexpr unsigned char kInteresting[] = {0x00, 0x01, 0x02, 0x03, 0x07, 0x08, 0x10, 0x20, 0x40, 0x7f, 0x80, 0x81,
                                          0xfe, 0xff, '"',  ',',  ':',  '[',  ']',  '{',  '}',  '-',  'e',  '9',
                                          '.',  '0',  '\\', 'n',  0x7f, 0xc0, 0xf8};

// One random edit of `s`, using `other` for splices.
void mutate_once(std::string& s, const std::string& other, privflock::Rng& rng) {
  auto pick = [&](std::size_t n) { return static_cast<std::size_t>(rng.below(n)); };
  switch (rng.below(8)) {
    case 0:  // flip one bit
      if (!s.empty()) s[pick(s.size())] ^= static_cast<char>(1u << rng.below(8));
      break;
    case 1:  // set one byte to an interesting or random value
      if (!s.empty())
        s[pick(s.size())] = static_cast<char>(rng.below(2) ? kInteresting[pick(sizeof kInteresting)] : rng.below(256));
      break;
    case 2:  // truncate
      if (!s.empty()) s.resize(pick(s.size()));
      break;
    case 3: {  // insert 1..8 bytes
      const std::size_t at = pick(s.size() + 1), n = 1 + pick(8);
      std::string ins;
      for (std::size_t i = 0; i < n; ++i)
        ins += static_cast<char>(rng.below(2) ? kInteresting[pick(sizeof kInteresting)] : rng.below(256));
      s.insert(at, ins);
      break;
    }
    case 4:  // delete a run
      if (!s.empty()) {
        const std::size_t at = pick(s.size());
        s.erase(at, 1 + pick(std::min<std::size_t>(16, s.size() - at)));
      }
      break;
    case 5:  // duplicate a run
      if (!s.empty()) {
        const std::size_t at = pick(s.size()), n = 1 + pick(std::min<std::size_t>(32, s.size() - at));
        s.insert(pick(s.size() + 1), s.substr(at, n));
      }
      break;
    case 6:  // splice: a prefix of s, then a suffix of `other`
      if (!other.empty()) s = s.substr(0, pick(s.size() + 1)) + other.substr(pick(other.size()));
      break;
    default: {  // overwrite 1, 2, 4 or 8 bytes with a boundary integer (little-endian)
      const std::size_t width = std::size_t{1} << rng.below(4);
      if (s.size() >= width) {
        const std::uint64_t values[] = {0, 1, 0x7f, 0x80, 0xff, 0x7fff, 0xffff, 0x7fffffff, 0xffffffff,
                                        0x7fffffffffffffffull, ~0ull};
        std::uint64_t v = values[pick(std::size(values))];
        const std::size_t at = pick(s.size() - width + 1);
        for (std::size_t i = 0; i < width; ++i, v >>= 8) s[at + i] = static_cast<char>(v & 0xff);
      }
      break;
    }
  }
}

[[noreturn]] void usage(const char* why) {
  std::cerr << "replay: " << why
            << "\nusage: FUZZ_TARGET [--mutations N] [--seed S] [--max-seconds T] [--crash-dir D] CORPUS...\n";
  std::exit(2);
}

}  // namespace

int main(int argc, char** argv) {
  std::uint64_t mutations = 1000, seed = 1;
  double max_seconds = 1e9;
  std::string crash_dir = ".";
  std::vector<fs::path> inputs;
  for (int i = 1; i < argc; ++i) {
    const std::string a = argv[i];
    auto value = [&]() -> std::string {
      if (i + 1 >= argc) usage(("missing value after " + a).c_str());
      return argv[++i];
    };
    if (a == "--mutations") {
      mutations = std::strtoull(value().c_str(), nullptr, 10);
    } else if (a == "--seed") {
      seed = std::strtoull(value().c_str(), nullptr, 10);
    } else if (a == "--max-seconds") {
      max_seconds = std::strtod(value().c_str(), nullptr);
    } else if (a == "--crash-dir") {
      crash_dir = value();
    } else if (a.rfind("--", 0) == 0) {
      usage(("unknown option " + a).c_str());
    } else if (fs::is_directory(a)) {
      for (const auto& e : fs::directory_iterator(a))
        if (e.is_regular_file()) inputs.push_back(e.path());
    } else if (fs::is_regular_file(a)) {
      inputs.push_back(a);
    } else {
      usage(("no such corpus file or folder: " + a).c_str());
    }
  }
  if (inputs.empty()) usage("the corpus is empty");
  std::sort(inputs.begin(), inputs.end());  // directory order is not deterministic
  std::vector<std::string> corpus;
  for (const auto& p : inputs) corpus.push_back(read_bytes(p));

  const std::string target = fs::path(argv[0]).filename().string();
  for (int sig : {SIGSEGV, SIGBUS, SIGFPE, SIGILL, SIGABRT}) std::signal(sig, on_crash_signal);

  std::uint64_t count = 0;
  auto run = [&](const std::string& input, const std::string& what) {
    const std::string path = crash_dir + "/crash-" + target + "-" + std::to_string(count);
    std::snprintf(g_crash_path, sizeof g_crash_path, "%s", path.c_str());
    g_current = &input;
    try {
      LLVMFuzzerTestOneInput(reinterpret_cast<const std::uint8_t*>(input.data()), input.size());
    } catch (const std::exception& e) {
      write_crash_input();
      std::cerr << "replay: " << target << ": " << what << " threw " << typeid(e).name() << ": " << e.what()
                << "\nreplay: the input is in " << path << "\n";
      std::exit(1);
    } catch (...) {
      write_crash_input();
      std::cerr << "replay: " << target << ": " << what << " threw a non-std exception\nreplay: the input is in "
                << path << "\n";
      std::exit(1);
    }
    g_current = nullptr;
    ++count;
  };

  const auto start = std::chrono::steady_clock::now();
  for (std::size_t i = 0; i < corpus.size(); ++i) run(corpus[i], "corpus file " + inputs[i].string());
  privflock::Rng rng(seed);
  std::uint64_t done = 0;
  for (; done < mutations; ++done) {
    const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
    if (elapsed.count() > max_seconds) break;
    std::string s = corpus[rng.below(corpus.size())];
    const std::string& other = corpus[rng.below(corpus.size())];
    const std::uint64_t edits = 1 + rng.below(4);
    for (std::uint64_t k = 0; k < edits; ++k) mutate_once(s, other, rng);
    run(s, "mutation " + std::to_string(done) + " (seed " + std::to_string(seed) + ")");
  }
  const std::chrono::duration<double> elapsed = std::chrono::steady_clock::now() - start;
  std::cout << target << ": " << corpus.size() << " corpus files and " << done << " mutations (seed " << seed
            << ") in " << elapsed.count() << " s" << (done < mutations ? ", stopped by --max-seconds" : "") << "\n";
  return 0;
}
