// The scenario loader on any bytes as a config file: either a Scenario or a ConfigError, never a crash,
// a leak or another exception. loadScenario reads a file and resolves the robot against the file's
// folder, so each input is written to a scratch folder that links robots/ to configs/robots/: inputs
// that start from configs/default.yaml get as far as the checks against the robot model.
#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>

#include "handarm/config/scenario.hpp"

namespace {

std::string scratchConfigPath() {
  char folder[] = "/tmp/handarm-fuzz-scenario-XXXXXX";
  if (mkdtemp(folder) == nullptr) std::abort();
  std::filesystem::create_directory_symlink(HANDARM_ROBOTS_DIR, std::filesystem::path(folder) / "robots");
  return std::string(folder) + "/fuzz.yaml";
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const std::string path = scratchConfigPath();
  {
    std::ofstream file(path, std::ios::binary | std::ios::trunc);
    file.write(reinterpret_cast<const char*>(data), static_cast<std::streamsize>(size));
    if (!file) std::abort();
  }
  try {
    handarm::config::loadScenario(path);
  } catch (const handarm::config::ConfigError&) {
  }
  return 0;
}
