// The logger's floor per tick: one row into each table of a planar_line run, through io::FileLineSink (a
// write(2) per row, so that a row survives a crash of the logger as soon as it is written). No formatting, no
// messages: what the kernel charges for the writes alone, the part of a tick that no code of ours can remove
// while every row reaches the kernel in its tick. The files go to a fresh folder under the system's temporary
// directory and are removed afterwards.
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include <benchmark/benchmark.h>
#include <unistd.h>

#include "handarm/io/csv.hpp"

namespace handarm::bench {
namespace {

namespace fs = std::filesystem;

// planar_line's tick tables and their mean row lengths (bytes) in a 10 s run at 1 kHz of this tree.
struct Table {
  const char* file;
  size_t row_bytes;
};
constexpr Table kPlanarTables[] = {{"state.csv", 264}, {"figure.csv", 195},  {"command.csv", 171},
                                   {"force.csv", 163}, {"setpoint.csv", 66}, {"ik_status.csv", 49},
                                   {"gains.csv", 39}};

void tickTableWrites(benchmark::State& state) {
  const fs::path folder = fs::temp_directory_path() / ("handarm-bench-logging-" + std::to_string(::getpid()));
  fs::create_directories(folder);
  {
    std::vector<std::unique_ptr<io::FileLineSink>> sinks;
    std::vector<std::string> rows;
    for (const Table& table : kPlanarTables) {
      sinks.push_back(std::make_unique<io::FileLineSink>((folder / table.file).string()));
      rows.push_back(std::string(table.row_bytes - 1, '1') + '\n');
    }
    for (auto _ : state) {
      for (size_t i = 0; i < sinks.size(); ++i) sinks[i]->writeLine(rows[i]);
    }
    state.counters["tables"] = static_cast<double>(sinks.size());
  }
  fs::remove_all(folder);
}

// A 60 s run's worth of ticks at 1 kHz (its files reach the sizes of such a run, about 57 MB).
BENCHMARK(tickTableWrites)->Name("tick_table_writes/planar_line")->Iterations(60000)->Unit(benchmark::kMicrosecond);

}  // namespace
}  // namespace handarm::bench

BENCHMARK_MAIN();
