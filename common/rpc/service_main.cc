#include "common/rpc/service_main.h"

#include <spdlog/sinks/stdout_color_sinks.h>
#include <spdlog/spdlog.h>

#include <CLI/CLI.hpp>
#include <exception>

namespace cellplan::rpc {

int RunService(int argc, char** argv, const ServiceDescription& description,
               const std::function<void(CLI::App&)>& add_flags,
               const std::function<void(Server&)>& register_methods) {
  CLI::App app{description.executable + ": serves " + description.service_name +
               " (cellplan.v1 over ZeroMQ)"};
  const std::string& prefix = description.env_prefix;
  std::string endpoint = description.default_endpoint;
  int workers = 0;
  std::string log_level = "info";
  double max_payload_mb = 64;
  int drain_ms = 5000;
  double max_memory_mb = 0;
  std::string curve_secret_key_file, curve_allow_file;
  // envname(): the variable is read only when the flag is absent, so flags win.
  app.add_option("--endpoint", endpoint, "ZeroMQ endpoint to bind (port 0 = ephemeral)")
      ->envname(prefix + "_ENDPOINT")
      ->capture_default_str();
  app.add_option("--workers", workers, "worker threads (0 = hardware threads)")
      ->envname(prefix + "_WORKERS")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--log-level", log_level, "trace, debug, info, warn, error, critical or off")
      ->envname(prefix + "_LOG_LEVEL")
      ->check(CLI::IsMember({"trace", "debug", "info", "warn", "warning", "error", "critical", "off"}))
      ->capture_default_str();
  app.add_option("--max-payload-mb", max_payload_mb, "largest request/reply payload, MiB")
      ->envname(prefix + "_MAX_PAYLOAD_MB")
      ->check(CLI::PositiveNumber)
      ->capture_default_str();
  app.add_option("--drain-timeout-ms", drain_ms, "bound on finishing in-flight work at shutdown")
      ->envname(prefix + "_DRAIN_TIMEOUT_MS")
      ->check(CLI::NonNegativeNumber)
      ->capture_default_str();
  app.add_option("--max-memory-mb", max_memory_mb,
                 "memory budget, MiB, for the large allocations the service plans (requests, cost "
                 "matrices, replies, roadmaps, caches); work over it is refused with "
                 "RESOURCE_EXHAUSTED (0 = unlimited)")
      ->envname(prefix + "_MAX_MEMORY_MB")
      ->check(CLI::Range(0.0, 1048576.0))
      ->capture_default_str();
  app.add_option("--curve-secret-key-file", curve_secret_key_file,
                 "CurveZMQ: this server's secret key file (Z85); with --curve-allow-file only the "
                 "listed client keys may connect (empty = plain ZeroMQ, the loopback default)")
      ->envname(prefix + "_CURVE_SECRET_KEY_FILE");
  app.add_option("--curve-allow-file", curve_allow_file,
                 "CurveZMQ: file of the client public keys allowed to connect, one Z85 key a line")
      ->envname(prefix + "_CURVE_ALLOW_FILE");
  if (add_flags) add_flags(app);
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    return app.exit(e);
  }

  auto logger = spdlog::stderr_color_mt(description.executable);
  spdlog::set_default_logger(logger);
  spdlog::set_level(spdlog::level::from_str(log_level));
  spdlog::set_pattern("%Y-%m-%dT%H:%M:%S.%e %^%l%$ %n[%t] %v");

  try {
    ServerOptions options;
    options.service_name = description.service_name;
    options.endpoint = endpoint;
    options.workers = workers;
    options.max_payload_bytes = static_cast<size_t>(max_payload_mb * (1 << 20));
    options.drain_timeout = std::chrono::milliseconds(drain_ms);
    options.memory_budget = std::make_shared<limits::MemoryBudget>(
        static_cast<uint64_t>(max_memory_mb * (1 << 20)),
        prefix + "_MAX_MEMORY_MB (--max-memory-mb)");
    options.curve_secret_key_file = curve_secret_key_file;
    options.curve_allow_file = curve_allow_file;
    Server server(options);
    if (register_methods) register_methods(server);
    return server.RunUntilSignalled();
  } catch (const std::exception& e) {
    spdlog::error("{}: {}", description.executable, e.what());
    return 2;
  }
}

}  // namespace cellplan::rpc
