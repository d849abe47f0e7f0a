#include "gateway/client/cli/keygen_command.h"

#include <sys/stat.h>
#include <unistd.h>

#include <cstdio>
#include <exception>

#include "common/rpc/curve.h"
#include "gateway/client/cli/exit_status.h"
#include "gateway/client/cli/write_file.h"

namespace cellplan::client::cli {

int RunKeygen(const std::string& prefix) {
  try {
    const rpc::CurveKeyPair k = rpc::GenerateKeyPair();
    if (!WriteFile(prefix + ".key", "# cellplan CurveZMQ secret key (keep private)\n" + k.secret_key + "\n") ||
        !WriteFile(prefix + ".pub", k.public_key + "\n"))
      return kExitOther;
    ::chmod((prefix + ".key").c_str(), 0600);
    std::printf("%s\n", k.public_key.c_str());
    return kExitOk;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellplan: keygen: %s\n", e.what());
    return kExitOther;
  }
}

int RunKeygenDir(const std::string& dir) {
  const auto exists = [](const std::string& p) { return ::access(p.c_str(), F_OK) == 0; };
  for (const char* name : {"gateway", "services", "probe", "client"}) {
    const std::string prefix = dir + "/" + name;
    if (exists(prefix + ".key") && exists(prefix + ".pub")) continue;
    if (RunKeygen(prefix) != kExitOk) return kExitOther;
  }
  try {
    const auto pub = [&](const char* name) { return rpc::LoadPublicKeyFile(dir + "/" + name + ".pub") + "\n"; };
    if (!exists(dir + "/gateway.allow") && !WriteFile(dir + "/gateway.allow", pub("client") + pub("probe")))
      return kExitOther;
    if (!exists(dir + "/services.allow") && !WriteFile(dir + "/services.allow", pub("gateway") + pub("probe")))
      return kExitOther;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "cellplan: keygen: %s\n", e.what());
    return kExitOther;
  }
  return kExitOk;
}

}  // namespace cellplan::client::cli
