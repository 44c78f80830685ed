// The run-description message (run_description_t, channel DESCRIPTION): what the supervisor sends when
// the run starts, so that a log names its joints; and the table labels it gives a reader of the log.
#pragma once

#include <string>

#include "handarm/config/scenario.hpp"
#include "handarm/model/model.hpp"
#include "handarm/node/message_columns.hpp"
#include "handarm/run_description_t.hpp"

namespace handarm::node {

// The run's description; its utime and tick are the sender's to set. `config_sha256`: the hash of
// the validated config's bytes (io::sha256Hex).
handarm::run_description_t describeRun(const config::Scenario& scenario, const std::string& run_id,
                                       const std::string& config_sha256);

// The columns' names a description gives: its joints and its period.
TableLabels tableLabels(const handarm::run_description_t& description);

}  // namespace handarm::node
