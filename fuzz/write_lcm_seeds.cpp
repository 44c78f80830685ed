// Writes one encoded sample of every run message type (the test samples) into the folder given, one
// file per type: the seeds of fuzz_lcm_messages.
#include <cstdio>
#include <fstream>
#include <string>

#include "lcm_samples.hpp"

namespace {

template <class Message>
void write(const std::string& folder, const Message& message) {
  const std::vector<uint8_t> bytes = handarm::test::encoded(message);
  std::ofstream(folder + "/" + Message::getTypeName(), std::ios::binary)
      .write(reinterpret_cast<const char*>(bytes.data()), static_cast<std::streamsize>(bytes.size()));
}

}  // namespace

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: write_lcm_seeds FOLDER\n");
    return 2;
  }
  const std::string folder = argv[1];
  using namespace handarm::test;
  write(folder, sampleJointState(7));
  write(folder, sampleJointCommand(7));
  write(folder, sampleForce(7));
  write(folder, sampleSetpoint(7));
  write(folder, sampleGains(7));
  write(folder, sampleIkStatus(7));
  write(folder, sampleProcessStatus(7));
  write(folder, sampleRunControl(7));
  return 0;
}
