// The launcher's view of a run on its bus: every IK status, gains, set-point and force goes into the
// run's summary (and the IK status into the progress line).
#pragma once

#include "handarm/node/run_summary.hpp"
#include "handarm/transport/bus.hpp"

namespace handarm::apps {

class RunMonitor {
 public:
  // The subscriptions must not outlive `bus` nor `summary`.
  RunMonitor(transport::Bus& bus, node::RunSummary& summary);

 private:
  transport::Subscription statuses_, gains_, setpoints_, forces_;
};

}  // namespace handarm::apps
