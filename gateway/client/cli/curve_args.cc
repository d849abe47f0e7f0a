#include "gateway/client/cli/curve_args.h"

namespace cellplan::client::cli {

void CurveArgs::Apply(rpc::ClientOptions* o) const {
  o->curve_secret_key_file = secret_key_file;
  o->curve_server_key_file = server_key_file;
}

void CurveArgs::AddTo(CLI::App* app) {
  app->add_option("--curve-secret-key-file", secret_key_file, "CurveZMQ: this client's secret key file")
      ->envname("CELLPLAN_CURVE_SECRET_KEY_FILE");
  app->add_option("--curve-server-key-file", server_key_file, "CurveZMQ: the server's public key file")
      ->envname("CELLPLAN_CURVE_SERVER_KEY_FILE");
}

}  // namespace cellplan::client::cli
