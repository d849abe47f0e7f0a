#pragma once
// The common main() of every cellplan service: flags and environment, logging, Health, signals.
#include <functional>
#include <string>

#include "common/rpc/server.h"

namespace CLI {
class App;
}

namespace cellplan::rpc {

struct ServiceDescription {
  std::string executable;        // "cellplan-ik"
  std::string service_name;      // "cellplan.v1.IkService"
  std::string default_endpoint;  // "tcp://127.0.0.1:5601"
  std::string env_prefix;        // "CELLPLAN_IK": reads CELLPLAN_IK_ENDPOINT, _WORKERS, _LOG_LEVEL
};

// Parses --endpoint, --workers, --log-level, --max-payload-mb (flags win over environment), lets
// `add_flags` add service-specific flags, builds the Server, lets `register_methods` add the
// service's methods, then serves until SIGINT/SIGTERM. Returns the exit code for main().
int RunService(int argc, char** argv, const ServiceDescription& description,
               const std::function<void(CLI::App&)>& add_flags,
               const std::function<void(Server&)>& register_methods);

}  // namespace cellplan::rpc
