// The writing commands (key, carve, scan, track, export, record to-session) interrupted, then run
// again, leave exactly the files of an uninterrupted run:
// - killed without warning (SIGKILL) at random moments of their run;
// - stopped by a disk that fills up while they write (a small tmpfs in a private mount namespace),
//   with a sentence that says so, and run again once there is room.
// Files are compared byte for byte, JSON files with their timings and creation times left out (they
// differ between any two runs).
#include "folder_contents.h"
#include "../capture/namespace_runner.h"

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/inotify.h>
#include <sys/mount.h>
#include <sys/statvfs.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <cstring>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

namespace hullcap {
namespace {
namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;

std::vector<std::string> Words(const std::string& line) {
  std::vector<std::string> out;
  std::istringstream in(line);
  for (std::string w; in >> w;) out.push_back(w);
  return out;
}

// Starts hullcap with `args`; its standard error goes to `err_file` ("" = nowhere).
pid_t Start(const std::string& args, const std::string& err_file = "") {
  const std::vector<std::string> words = Words(args);
  std::fflush(stdout);  // or the child would print the parent's pending output again
  const pid_t pid = ::fork();
  if (pid == 0) {
    std::vector<char*> argv;
    argv.push_back(const_cast<char*>(HULLCAP_EXE));
    for (const std::string& w : words) argv.push_back(const_cast<char*>(w.c_str()));
    argv.push_back(nullptr);
    std::freopen("/dev/null", "w", stdout);
    std::freopen(err_file.empty() ? "/dev/null" : err_file.c_str(), "w", stderr);
    ::execv(HULLCAP_EXE, argv.data());
    ::_exit(127);
  }
  return pid;
}

// Runs hullcap to the end; the exit code (-1 when it did not exit normally).
int Hullcap(const std::string& args, const std::string& err_file = "") {
  const pid_t pid = Start(args, err_file);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// Starts hullcap and kills it after `delay`; true when the kill interrupted it (false: it had ended).
bool RunAndKill(const std::string& args, std::chrono::microseconds delay) {
  const pid_t pid = Start(args);
  std::this_thread::sleep_for(delay);
  ::kill(pid, SIGKILL);
  int status = 0;
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

std::size_t FileCount(const fs::path& dir) {
  std::size_t n = 0;
  std::error_code ec;
  for (fs::recursive_directory_iterator it(dir, ec), end; !ec && it != end; it.increment(ec))
    n += it->is_regular_file(ec);
  return n;
}

// Starts hullcap and kills it as soon as `dir` holds `files` files; true when the kill interrupted it.
// inotify wakes the watch at once when a file lands in `dir` itself (a command writes a handful of
// export files within a millisecond); files in its subfolders are counted every 100 us.
bool RunAndKillAtFileCount(const std::string& args, const fs::path& dir, std::size_t files) {
  fs::create_directories(dir);
  const int fd = ::inotify_init1(IN_NONBLOCK | IN_CLOEXEC);
  if (fd >= 0) ::inotify_add_watch(fd, dir.c_str(), IN_CREATE | IN_MOVED_TO | IN_CLOSE_WRITE);
  const pid_t pid = Start(args);
  int status = 0;
  bool ended = false;
  char events[4096];
  while (FileCount(dir) < files) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      ended = true;  // it ended first
      break;
    }
    if (fd < 0) {
      std::this_thread::sleep_for(std::chrono::microseconds(100));
      continue;
    }
    pollfd p{fd, POLLIN, 0};
    const timespec wait{0, 100000};
    if (::ppoll(&p, 1, &wait, nullptr) > 0)
      while (::read(fd, events, sizeof events) > 0) {
      }
  }
  if (fd >= 0) ::close(fd);
  if (ended) return false;
  ::kill(pid, SIGKILL);
  ::waitpid(pid, &status, 0);
  return WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL;
}

std::string Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

std::string KillPoint(int k, double at, std::size_t files) {
  return ", kill " + std::to_string(k) + " " +
         (files == 0 ? "after " + std::to_string(at) + " s" : "once " + std::to_string(files) + " files were there") + ": ";
}

// Every file below dir (relative path -> content; JSON without timings).
testing::FolderContents Tree(const fs::path& dir) { return testing::ReadFolderContents(dir, testing::IsTimingField); }

// Copies what is in `from` into the existing folder `to`, keeping modification times: the stages'
// frame records hold their inputs' times.
void CopyContents(const fs::path& from, const fs::path& to) {
  for (const auto& e : fs::directory_iterator(from))
    fs::copy(e.path(), to / e.path().filename(), fs::copy_options::recursive);
  for (const auto& e : fs::recursive_directory_iterator(from))
    if (e.is_regular_file()) fs::last_write_time(to / fs::relative(e.path(), from), e.last_write_time());
}

void CopyTree(const fs::path& from, const fs::path& to) {
  fs::remove_all(to);
  fs::create_directories(to);
  CopyContents(from, to);
}

// Bytes in use on the file system mounted at dir.
std::uintmax_t UsedBytes(const fs::path& dir) {
  struct statvfs st {};
  if (::statvfs(dir.c_str(), &st) != 0) return 0;
  return std::uintmax_t(st.f_blocks - st.f_bfree) * st.f_frsize;
}

std::string FormatKb(std::uintmax_t bytes) { return std::to_string((bytes + 1023) / 1024) + " kB"; }


// The studio, small: an 8-camera 320x240 ring, a 3-frame scan and a 6-frame performance, each stage
// run once so that every command has its inputs ready in a folder of its own. Made once per process,
// when a test first needs it.
class InterruptedCommands : public ::testing::Test {
 protected:
  static void TearDownTestSuite() {
    if (!root_.empty()) fs::remove_all(root_);
  }

  static bool MakeStudio() {
    if (!root_.empty()) return ok_;
    root_ = fs::temp_directory_path() / ("hullcap_interrupted_" + std::to_string(::getpid()));
    fs::remove_all(root_);
    fs::create_directories(root_);
    const std::string r = root_.string();
    ok_ = Hullcap("rig ring --out " + r + "/rig.json --width 320 --height 240 --per-ring 4") == 0 &&
          Hullcap("simulate --rig " + r + "/rig.json --out " + r + "/scan --motion scan --frames 3") == 0 &&
          Hullcap("simulate --rig " + r + "/rig.json --out " + r + "/perf --motion gestures --frames 6") == 0;
    if (!ok_) return false;
    // Inputs of each command: <stage>_in is the folder as the command finds it.
    CopyTree(root_ / "perf", root_ / "key_in");
    ok_ = Hullcap("key " + r + "/perf") == 0 && Hullcap("carve " + r + "/perf") == 0;
    fs::remove_all(root_ / "perf/hulls");
    CopyTree(root_ / "perf", root_ / "carve_in");
    ok_ = ok_ && Hullcap("carve " + r + "/perf") == 0 && Hullcap("key " + r + "/scan") == 0 &&
          Hullcap("carve " + r + "/scan") == 0;
    CopyTree(root_ / "scan", root_ / "scan_in");
    ok_ = ok_ && Hullcap("scan " + r + "/scan") == 0;
    fs::copy_file(root_ / "scan/template/template.json", root_ / "template.json");
    CopyTree(root_ / "perf", root_ / "track_in");
    ok_ = ok_ && Hullcap("track " + r + "/perf --template " + r + "/template.json") == 0;
    CopyTree(root_ / "perf", root_ / "export_in");
    ok_ = ok_ && Hullcap("record --simulated --play " + r + "/perf --rig " + r + "/rig.json --out " + r +
                     "/recording --quiet") == 0;
    return ok_;
  }

  // The command with WORK standing for the folder it works in and ROOT for the studio's folder.
  static std::string Args(const std::string& command) {
    std::string a = command;
    for (std::size_t at; (at = a.find("WORK")) != std::string::npos;) a.replace(at, 4, Work().string());
    for (std::size_t at; (at = a.find("ROOT")) != std::string::npos;) a.replace(at, 4, root_.string());
    return a;
  }
  static fs::path Work() { return root_ / "work"; }
  static fs::path Input(const std::string& stage) { return root_ / (stage + "_in"); }
  // The work folder as the command finds it (its input folder, or nothing).
  static void Reset(const std::string& stage) {
    if (fs::exists(Input(stage))) {
      CopyTree(Input(stage), Work());
    } else {
      fs::remove_all(Work());
      fs::create_directories(Work());
    }
  }

  // The command run uninterrupted, then killed at `points` random moments of its run and run again:
  // every time the folder must end as the uninterrupted run left it.
  // `writes` is the folder below WORK that the command writes into, watched for the kills by file count.
  void KillAtRandomPoints(const std::string& stage, const std::string& command, const std::string& writes,
                          int points, unsigned seed) {
    ASSERT_TRUE(MakeStudio()) << "the small studio could not be prepared";
    const std::string args = Args(command);
    Reset(stage);
    const auto t0 = Clock::now();
    ASSERT_EQ(Hullcap(args), 0) << "hullcap " << args;
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const std::map<std::string, std::string> expected = Tree(Work());
    ASSERT_FALSE(expected.empty());

    // Kill points: even ones at a random moment in each of `points` / 2 equal slices of the run
    // (start-up, reading, planning), odd ones as soon as a random number of its output files exists
    // (in the middle of its writing, wherever in the run that is).
    const std::size_t input_files = fs::exists(Input(stage)) ? Tree(Input(stage)).size() : 0;
    const fs::path watched = writes.empty() ? Work() : Work() / writes;
    const std::size_t watched_before = fs::exists(Input(stage) / writes) ? FileCount(Input(stage) / writes) : 0;
    const std::size_t watched_after = FileCount(watched);
    ASSERT_GT(watched_after, watched_before + 1) << stage << " writes fewer than two files into " << watched;
    std::mt19937 rng(seed);
    std::uniform_real_distribution<double> within(0.0, 1.0);
    int interrupted = 0, partial = 0;
    // One kill at `at` seconds (files == 0) or at the file count, then the command again, which must
    // end with the uninterrupted run's files.
    const auto kill_and_rerun = [&](int k, double at, std::size_t files) {
      Reset(stage);
      const bool killed = files == 0 ? RunAndKill(args, std::chrono::microseconds(long(at * 1e6)))
                                     : RunAndKillAtFileCount(args, watched, files);
      interrupted += killed;
      const std::size_t left = Tree(Work()).size();
      partial += killed && left > input_files && left < expected.size();  // it had written some of it
      ASSERT_EQ(Hullcap(args), 0) << "hullcap " << args << " again after kill " << k;
      for (const std::string& d : testing::Differences(expected, Tree(Work())))
        ADD_FAILURE() << stage << KillPoint(k, at, files) << d << " after the second run";
    };
    for (int k = 0; k < points; ++k) {
      const double at = seconds * (k / 2 + within(rng)) / ((points + 1) / 2);
      // In the first half of its writes: a command that writes its files in one short burst goes on
      // writing between the count being seen and the kill landing (more so on a loaded machine).
      const std::size_t files =
          watched_before + 1 + std::size_t(within(rng) * double(watched_after - watched_before - 1) / 2);
      kill_and_rerun(k, at, k % 2 == 0 ? 0 : files);
    }
    // A burst of writes can outrun every kill aimed at it by chance: further kills at its first file,
    // each checked the same way, until one lands inside it (or these too miss, and the test fails).
    for (int k = points; partial == 0 && k < points + 12; ++k) kill_and_rerun(k, 0, watched_before + 1);
    std::printf("%s: uninterrupted %.2f s, %d files; %d kills interrupted it (%d planned), %d of them half-way "
                "through its writing\n", stage.c_str(), seconds, int(expected.size()), interrupted, points, partial);
    // Kills that came after the end, or before the first file, prove little: some must land mid-write.
    EXPECT_GE(interrupted, points / 2) << stage << " ended before most kills";
    EXPECT_GE(partial, 1) << stage << ": no kill landed while it was writing";
  }

  // The command run uninterrupted for the expected files, then on a disk (a tmpfs mounted over the
  // work folder) with room for its input and `share` of what it writes. The disk had room when the
  // command checked (HULLCAP_FREE_SPACE_BYTES stands in for that check: something else filled the
  // disk meanwhile). It must stop with exit code 2 and a sentence naming the full disk, leave its
  // input untouched, and, run again once the disk has room, end with the uninterrupted run's files.
  void FillTheDisk(const std::string& stage, const std::string& command, const std::vector<double>& shares) {
    ASSERT_TRUE(MakeStudio()) << "the small studio could not be prepared";
    const std::string args = Args(command);
    const std::string err_file = (root_ / "stderr.txt").string();
    // A fresh tmpfs over the work folder holding the command's input; the bytes it uses.
    auto mount_with_input = [&](std::uintmax_t* used) {
      fs::remove_all(Work());
      fs::create_directories(Work());
      if (::mount("tmpfs", Work().c_str(), "tmpfs", 0, "size=1g") != 0) return false;
      if (fs::exists(Input(stage))) CopyContents(Input(stage), Work());
      *used = UsedBytes(Work());
      return true;
    };
    // The uninterrupted run on the same kind of disk: its files, and the bytes it adds.
    std::uintmax_t before = 0;
    ASSERT_TRUE(mount_with_input(&before)) << std::strerror(errno);
    ASSERT_EQ(Hullcap(args), 0) << "hullcap " << args;
    const std::uintmax_t output_bytes = UsedBytes(Work()) - before;
    const std::map<std::string, std::string> expected = Tree(Work());
    ASSERT_EQ(::umount(Work().c_str()), 0) << std::strerror(errno);
    const std::map<std::string, std::string> input =
        fs::exists(Input(stage)) ? Tree(Input(stage)) : std::map<std::string, std::string>{};
    for (double share : shares) {
      std::uintmax_t used = 0;
      ASSERT_TRUE(mount_with_input(&used)) << std::strerror(errno);
      const std::uintmax_t size = (used + std::uintmax_t(share * double(output_bytes))) / 4096 * 4096;
      const std::string options = "size=" + std::to_string(size);
      ASSERT_EQ(::mount("tmpfs", Work().c_str(), "tmpfs", MS_REMOUNT, options.c_str()), 0) << std::strerror(errno);
      ::setenv("HULLCAP_FREE_SPACE_BYTES", "1000000000000", 1);
      const int rc = Hullcap(args, err_file);
      ::unsetenv("HULLCAP_FREE_SPACE_BYTES");
      const std::string said = Slurp(err_file);
      const std::size_t last = said.rfind("hullcap: ");
      std::printf("%s on a disk with room for %.0f%% of its %s output: exit %d, %s", stage.c_str(), share * 100,
                  FormatKb(output_bytes).c_str(), rc,
                  last == std::string::npos ? "nothing said\n" : said.substr(last).c_str());
      EXPECT_EQ(rc, 2) << stage << ": a full disk must stop the command with exit code 2";
      EXPECT_NE(said.find("disk is full"), std::string::npos) << stage << ": the message must say that the disk is full";
      EXPECT_NE(said.find("run the same command again"), std::string::npos) << stage << ": and what to do";
      // What was there before is untouched: every input file as it was.
      const std::map<std::string, std::string> after = Tree(Work());
      for (const auto& [path, content] : input) {
        auto it = after.find(path);
        EXPECT_TRUE(it != after.end() && it->second == content) << stage << ": the full disk damaged " << path;
      }
      // Room again (the same disk, grown): the command finishes the work.
      ASSERT_EQ(::mount("tmpfs", Work().c_str(), "tmpfs", MS_REMOUNT, "size=1g"), 0) << std::strerror(errno);
      EXPECT_EQ(Hullcap(args, err_file), 0) << stage << " again once the disk has room: " << Slurp(err_file);
      for (const std::string& d : testing::Differences(expected, Tree(Work())))
        ADD_FAILURE() << stage << " after a full disk at " << share * 100 << "% of its output: " << d;
      ASSERT_EQ(::umount(Work().c_str()), 0) << std::strerror(errno);
    }
  }

  static fs::path root_;
  static bool ok_;
};

fs::path InterruptedCommands::root_;
bool InterruptedCommands::ok_ = false;

// One test for all commands: they share the small studio, which takes longer to make than to kill
// them all.
TEST_F(InterruptedCommands, EveryWritingCommandEndsAsIfNeverKilled) {
  KillAtRandomPoints("key", "key WORK", "silhouettes", 6, 1);
  KillAtRandomPoints("carve", "carve WORK", "hulls", 6, 2);
  KillAtRandomPoints("scan", "scan WORK", "template", 6, 3);
  KillAtRandomPoints("track", "track WORK --template ROOT/template.json", "tracking", 6, 4);
  KillAtRandomPoints("export", "export WORK", "export", 6, 5);
  KillAtRandomPoints("record_to_session", "record to-session ROOT/recording --out WORK --quiet", "", 6, 6);
}

TEST_F(InterruptedCommands, AFullDiskStopsEveryWritingCommandCleanly) {
  namespace ns = capture::testing;
  if (!ns::InTestNamespace()) {
    const std::string why = ns::NamespaceUnavailableReason("m");
    if (!why.empty()) GTEST_SKIP() << "skipped: " << why;
    EXPECT_EQ(ns::RunCurrentTestInNamespace("m"), 0);
    return;
  }
  const std::vector<double> shares = {0.3, 0.8};
  FillTheDisk("key", "key WORK", shares);
  FillTheDisk("carve", "carve WORK", shares);
  FillTheDisk("scan", "scan WORK", shares);
  FillTheDisk("track", "track WORK --template ROOT/template.json", shares);
  FillTheDisk("export", "export WORK", shares);
  FillTheDisk("record_to_session", "record to-session ROOT/recording --out WORK --quiet", shares);
}

}  // namespace
}  // namespace hullcap
