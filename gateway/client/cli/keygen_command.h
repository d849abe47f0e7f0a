#pragma once
// `cellplan keygen PREFIX` and `cellplan keygen --dir DIR`: CurveZMQ key pairs.
#include <string>

namespace cellplan::client::cli {

// Writes <prefix>.key (secret, mode 0600) and <prefix>.pub (public), Z85; prints the public key.
int RunKeygen(const std::string& prefix);

// The key set of a deployment (deploy/docker-compose.yml), made once; existing files are kept:
// gateway, services, probe and client key pairs; gateway.allow lists the client and probe keys
// (who may call the gateway), services.allow the gateway and probe keys (who may call ik, seq,
// path). The probe key is the operator's: the health checks use it.
int RunKeygenDir(const std::string& dir);

}  // namespace cellplan::client::cli
