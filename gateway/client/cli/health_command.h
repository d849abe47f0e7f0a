#pragma once
// `cellplan health ENDPOINT [--service NAME] [--timeout-ms N]`: probes a service's Health.
#include <string>

#include "gateway/client/cli/curve_args.h"

namespace cellplan::client::cli {

// `service` empty: tries the gateway, IK, sequencing and path names in turn (any may live at the
// endpoint); a bare name gets the "cellplan.v1." prefix. Exit 0 when SERVING.
int RunHealth(const std::string& endpoint, const std::string& service, int timeout_ms,
              const CurveArgs& curve);

}  // namespace cellplan::client::cli
