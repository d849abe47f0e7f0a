#pragma once
// The CurveZMQ options of `plan` and `health`.
#include <CLI/CLI.hpp>
#include <string>

#include "common/rpc/client.h"

namespace cellplan::client::cli {

// CurveZMQ towards the gateway (or the probed service): this client's secret key and the
// server's public key; both empty = plain ZeroMQ.
struct CurveArgs {
  std::string secret_key_file, server_key_file;
  void Apply(rpc::ClientOptions* o) const;
  void AddTo(CLI::App* app);
};

}  // namespace cellplan::client::cli
