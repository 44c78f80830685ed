// The launcher's view of a run on its bus: every IK status, gains, set-point and force goes into the
// run's summary (and the IK status into the progress line); states and commands with the time they
// were handled, for the loop latency.
#pragma once

#include "handarm/node/run_summary.hpp"
#include "handarm/transport/bus.hpp"

namespace handarm::runtime {

class RunMonitor {
 public:
  // The subscriptions must not outlive `bus` nor `summary`.
  RunMonitor(transport::Bus& bus, node::RunSummary& summary);

 private:
  transport::Subscription statuses_, gains_, setpoints_, forces_, states_, commands_;
};

}  // namespace handarm::runtime
