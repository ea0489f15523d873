// Settings of `evigrid record` (config section `record`, read by tools/config/ldmrs_config.cpp).
// The sensors' own settings live in their sections (ldmrs, camera, can); this says what to record
// and for how long. Command-line flags override it. The CAN bus goes to can/candump.log in the
// log folder (`candump -l` format, drivers/can/candump_log.hpp), which `evigrid replay` decodes.
#pragma once

namespace evigrid::record {

struct RecordConfig {
  double duration_s = 0.0;  // stop after this long; 0: until SIGINT/SIGTERM
  bool ldmrs = true;        // record the LD-MRS (host/port from section ldmrs; --ldmrs overrides)
  bool can = false;         // record the CAN bus (interface from section can; --can overrides)
};

}  // namespace evigrid::record
