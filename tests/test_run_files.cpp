// A run's files, read and written safely (lib/handarm/io/files.hpp): run.json, summary.txt and view.html are
// written whole or not at all (a full disk left them empty, and `view` then failed with "not JSON"); the
// readers of run folders read only the run's own regular files (a FIFO hung `view`, a link to /dev/zero ended in
// std::bad_alloc, a directory in "basic_filebuf::underflow", a link to /etc/shadow was followed); and the values a
// message quotes are cut short (io::quoted).
#include <sched.h>
#include <sys/mount.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <optional>
#include <regex>
#include <string>
#include <tuple>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "handarm/io/files.hpp"
#include "handarm/io/quoting.hpp"
#include "run_command.hpp"
#include "test_files.hpp"

namespace handarm::test {
namespace {

namespace fs = std::filesystem;

const std::string kRun = std::string(HANDARM_BIN_DIR) + "/handarm-run";
const std::string kConfigs = HANDARM_CONFIGS_DIR;

std::vector<std::string> namesIn(const fs::path& folder) {
  std::vector<std::string> names;
  for (const fs::directory_entry& entry : fs::directory_iterator(folder)) names.push_back(entry.path().filename());
  std::sort(names.begin(), names.end());
  return names;
}

// A small file system of its own on `folder`, in a mount namespace of this test's process alone (and of the
// programs it starts). Needs root; false (with the reason in `why`) without.
bool mountSmallDisk(const std::string& folder, const char* size, std::string& why) {
  fs::create_directories(folder);
  if (unshare(CLONE_NEWNS) != 0 || mount(nullptr, "/", nullptr, MS_REC | MS_PRIVATE, nullptr) != 0 ||
      mount("tmpfs", folder.c_str(), "tmpfs", 0, (std::string("size=") + size).c_str()) != 0) {
    why = std::string("a small tmpfs needs root: ") + std::strerror(errno);
    return false;
  }
  return true;
}

// Fills the file system of `folder` to its last byte.
void fillDisk(const std::string& folder) {
  std::ofstream filler(folder + "/filler", std::ios::binary);
  const std::string block(4096, 'x');
  while (filler.write(block.data(), static_cast<std::streamsize>(block.size()))) filler.flush();
  filler.clear();
  filler.close();
  std::ofstream last(folder + "/filler_last", std::ios::binary);  // what the blocks left
  while (last.put('x') && last.flush()) {
  }
}

TEST(Quoting, AValueIsQuotedWholeUpToEightyCharactersElseByItsFirstEighty) {
  EXPECT_EQ(io::quoted("tip"), "'tip'");
  const std::string eighty(80, 'n');
  EXPECT_EQ(io::quoted(eighty), "'" + eighty + "'");
  EXPECT_EQ(io::quoted(eighty + "nn"), "'" + eighty + "...' (82 characters)");
  // A path whole, up to PATH_MAX: its end says the most.
  const std::string path = "/" + std::string(200, 'p') + "/run";
  EXPECT_EQ(io::quoted(path, io::kQuotedPathCharacters), "'" + path + "'");
  EXPECT_EQ(io::quoted(std::string(5000, 'p'), io::kQuotedPathCharacters),
            "'" + std::string(4096, 'p') + "...' (5000 characters)");
  // UTF-8: characters, never half of one.
  std::string accented;
  for (int i = 0; i < 100; ++i) accented += "\xc3\xa9";  // é
  EXPECT_EQ(io::quoted(accented), "'" + accented.substr(0, 160) + "...' (100 characters)");
}

TEST(Quoting, AShellWordIsQuotedSoThatNothingInItIsExpanded) {
  EXPECT_EQ(io::shellQuoted("udpm://239.255.76.67:7667?ttl=0"), "'udpm://239.255.76.67:7667?ttl=0'");
  EXPECT_EQ(io::shellQuoted("it's $HOME"), "'it'\\''s $HOME'");
  const CommandResult echoed = runCommand({"/bin/sh", "-c", "printf '%s' " + io::shellQuoted("it's $HOME `x` \"*\"")});
  EXPECT_EQ(echoed.out, "it's $HOME `x` \"*\"");
}

class RunFiles : public ::testing::Test {
 protected:
  const std::string folder_ = temporaryDirectory("run-files");
};

TEST_F(RunFiles, AFileWrittenWholeReplacesTheOldOneAndLeavesNoTemporaryFile) {
  const std::string path = folder_ + "/run.json";
  io::writeFileWhole(path, "{\"old\": 1}\n");
  io::writeFileWhole(path, "{\"new\": 2}\n");
  EXPECT_EQ(readFile(path), "{\"new\": 2}\n");
  EXPECT_EQ(namesIn(folder_), std::vector<std::string>{"run.json"});
  const mode_t mask = umask(0);
  umask(mask);
  struct stat status {};
  ASSERT_EQ(stat(path.c_str(), &status), 0);
  EXPECT_EQ(status.st_mode & 0777, 0644u & ~mask);  // as a file the program creates, not mkstemp's 0600
  try {
    io::writeFileWhole(folder_ + "/no_such_folder/run.json", "{}");
    FAIL() << "wrote into a folder that is not there";
  } catch (const io::FileWriteError& e) {
    EXPECT_EQ(std::string(e.what()), "cannot write " + folder_ + "/no_such_folder/run.json: No such file or directory");
    EXPECT_FALSE(e.diskFull());
  }
}

// The disk is full: the old file stays as it was (or no file, not an empty one) and nothing is left behind.
TEST_F(RunFiles, OnAFullDiskTheOldFileStaysAndNoPartOfTheNewOneIsLeft) {
  const std::string disk = folder_ + "/disk";
  std::string why;
  if (!mountSmallDisk(disk, "64k", why)) GTEST_SKIP() << why;
  io::writeFileWhole(disk + "/summary.txt", "the previous run\n");
  fillDisk(disk);
  const std::vector<std::string> before = namesIn(disk);
  for (const std::string name : {"summary.txt", "run.json"}) {
    try {
      io::writeFileWhole(disk + "/" + name, std::string(100'000, 'y'));
      ADD_FAILURE() << "wrote 100 kB on a full disk";
    } catch (const io::FileWriteError& e) {
      EXPECT_TRUE(e.diskFull()) << e.what();
      EXPECT_EQ(std::string(e.what()), "cannot write " + disk + "/" + name + ": No space left on device");
    }
  }
  EXPECT_EQ(readFile(disk + "/summary.txt"), "the previous run\n");
  EXPECT_EQ(namesIn(disk), before);
  umount(disk.c_str());
}

TEST_F(RunFiles, OnlyTheRunsOwnRegularFilesAreReadWithinTheLimit) {
  const std::string run = folder_ + "/run";
  fs::create_directories(run + "/sub");
  std::ofstream(run + "/state.csv") << "t_s,tick\n0,0\n0.005,1\n";
  std::ofstream(run + "/sub/command.csv") << "t_s,tick\n";
  std::ofstream(folder_ + "/secret") << "root:x:0\n";
  ASSERT_EQ(mkfifo((run + "/fifo.csv").c_str(), 0600), 0);
  fs::create_symlink("/dev/zero", run + "/zero.csv");
  fs::create_directory(run + "/folder.csv");
  fs::create_symlink("../secret", run + "/outside.csv");
  fs::create_symlink("/etc/shadow", run + "/shadow.csv");
  fs::create_symlink("sub/command.csv", run + "/inside.csv");
  fs::create_symlink("nothing.csv", run + "/dangling.csv");

  EXPECT_EQ(io::readRunFile(run, "state.csv", 1000), "t_s,tick\n0,0\n0.005,1\n");
  EXPECT_EQ(io::readRunFile(run, "state.csv", 1000, 9), "0,0\n0.005,1\n");  // from an offset: the rows since
  EXPECT_EQ(io::readRunFile(run, "state.csv", 1000, 100), "");
  EXPECT_EQ(io::readRunFile(run, "inside.csv", 1000), "t_s,tick\n");  // a link within the folder
  EXPECT_EQ(io::readRunFile(run, "missing.csv", 1000), std::nullopt);
  EXPECT_EQ(io::runFilePath(run, "inside.csv"), fs::canonical(run + "/sub/command.csv").string());
  const std::string outside = fs::canonical(folder_ + "/secret").string();
  const std::vector<std::pair<std::string, std::string>> refused = {
      {"fifo.csv", "cannot open the run's file: not a regular file (a FIFO)"},
      {"zero.csv", "cannot open the run's file: a link out of the run folder (to /dev/zero)"},
      {"folder.csv", "cannot open the run's file: not a regular file (a directory)"},
      {"outside.csv", "cannot open the run's file: a link out of the run folder (to " + outside + ")"},
      {"shadow.csv", "cannot open the run's file: a link out of the run folder (to /etc/shadow)"},
      {"dangling.csv", "cannot open the run's file (No such file or directory)"},
      {"state.csv", "the run's file holds more than 10 bytes"}};
  for (const auto& [name, reason] : refused) {
    try {
      io::readRunFile(run, name, 10);
      ADD_FAILURE() << name << " was read";
    } catch (const io::FileReadError& e) {
      EXPECT_EQ(std::string(e.what()), run + "/" + name + ": " + reason);
    }
  }
  EXPECT_THROW(io::runFilePath(run, "fifo.csv"), io::FileReadError);
}

// handarm-run view on a damaged run folder: exit 2 naming the file and why, in time, and no page.
TEST_F(RunFiles, ViewOfADamagedRunFolderIsRefusedNamingTheFileAndWhy) {
  const std::string run = folder_ + "/run";
  const CommandResult made =
      runCommand({kRun, kConfigs + "/planar_line.yaml", "--inproc", "--set", "run.duration=0.5", "--output", run});
  ASSERT_EQ(made.exit_code, 0) << made.out << made.err;
  std::ofstream(folder_ + "/secret.csv") << readFile(run + "/state.csv");  // a table, so that it would show
  const auto damaged = [&](const std::string& name, const std::function<void(const fs::path&)>& damage) {
    const fs::path copy = fs::path(folder_) / name;
    fs::copy(run, copy, fs::copy_options::recursive);
    fs::remove(copy / "view.html");
    damage(copy);
    return copy.string();
  };
  const auto replace = [](const char* file, const std::function<void(const fs::path&)>& make) {
    return [file, make](const fs::path& copy) {
      fs::remove(copy / file);
      make(copy / file);
    };
  };
  const std::string secret = fs::canonical(folder_ + "/secret.csv").string();
  const std::vector<std::tuple<std::string, std::function<void(const fs::path&)>, std::string>> cases = {
      {"fifo", replace("state.csv", [](const fs::path& p) { ASSERT_EQ(mkfifo(p.c_str(), 0600), 0); }),
       "state.csv: cannot open the run's file: not a regular file (a FIFO)"},
      {"zero", replace("state.csv", [](const fs::path& p) { fs::create_symlink("/dev/zero", p); }),
       "state.csv: cannot open the run's file: a link out of the run folder (to /dev/zero)"},
      {"directory", replace("state.csv", [](const fs::path& p) { fs::create_directory(p); }),
       "state.csv: cannot open the run's file: not a regular file (a directory)"},
      {"outside", replace("state.csv", [&](const fs::path& p) { fs::create_symlink(secret, p); }),
       "state.csv: cannot open the run's file: a link out of the run folder (to " + secret + ")"},
      {"outside_command", replace("command.csv", [&](const fs::path& p) { fs::create_symlink(secret, p); }),
       "command.csv: cannot open the run's file: a link out of the run folder (to " + secret + ")"},
      {"outside_record", replace("run.json", [&](const fs::path& p) { fs::create_symlink(secret, p); }),
       "run.json: cannot open the run's file: a link out of the run folder (to " + secret + ")"},
      {"outside_config", replace("run.yaml", [&](const fs::path& p) { fs::create_symlink(secret, p); }),
       "run.yaml: cannot open the run's file: a link out of the run folder (to " + secret + ")"}};
  for (const auto& [name, damage, reason] : cases) {
    const std::string copy = damaged(name, damage);
    // timeout: a FIFO hung the view for ever
    const CommandResult view = runCommand({"/usr/bin/timeout", "20", kRun, "view", copy});
    EXPECT_EQ(view.exit_code, 2) << name << ": " << view.out << view.err;
    EXPECT_EQ(view.err, "handarm-run: " + copy + "/" + reason + "\n") << name;
    EXPECT_FALSE(fs::exists(copy + "/view.html")) << name;
  }
}

// The disk fills during a run with --view: exit 1, the summary's headline and the last line say the disk is full,
// and run.json, summary.txt and view.html are each whole or not there (an empty run.json failed the view).
TEST_F(RunFiles, AFullDiskDuringARunWithViewExits1SayingSoAndLeavesNoEmptyFile) {
  const std::string disk = folder_ + "/disk";
  std::string why;
  if (!mountSmallDisk(disk, "64k", why)) GTEST_SKIP() << why;
  const std::string output = disk + "/run";
  const CommandResult r = runCommand({kRun, kConfigs + "/planar_line.yaml", "--inproc", "--view", "--output", output});
  EXPECT_EQ(r.exit_code, 1) << r.out << r.err;
  EXPECT_TRUE(std::regex_search(r.out, std::regex("\nrun planar_line \\(run id [^)]*\\): FAILED: the disk is full")))
      << r.out;
  EXPECT_TRUE(std::regex_search(r.err, std::regex("handarm-run: the disk is full [^\n]*\n$"))) << r.err;
  for (const std::string name : {"run.json", "summary.txt", "view.html"}) {
    if (!fs::exists(output + "/" + name)) continue;
    EXPECT_GT(fs::file_size(output + "/" + name), 0u) << name;
  }
  if (fs::exists(output + "/run.json")) {
    EXPECT_NO_THROW(nlohmann::json::parse(readFile(output + "/run.json")));
  }
  for (const std::string& name : namesIn(output)) EXPECT_EQ(name.find(".tmp"), std::string::npos) << name;
  umount(disk.c_str());
}

}  // namespace
}  // namespace handarm::test
