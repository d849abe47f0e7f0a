#pragma once
// CurveZMQ for cellplan's sockets: key files, and a ZAP handler that admits only listed client
// public keys. Off unless a key file is named (loopback default); on in deploy/docker-compose.yml.
//
// Key files hold one Z85 key (40 characters) on the first line that is not empty or a '#'
// comment: a secret key file holds the secret key (the public key is derived from it), a public
// key file the public key, an allow file one public key per line.
//
// Thread model: ZapAllowList runs one thread that answers ZAP requests for its context; it is
// started before the first CURVE server socket binds and stopped in the destructor.
#include <atomic>
#include <set>
#include <string>
#include <thread>

#include <zmq.hpp>

namespace cellplan::rpc {

struct CurveKeyPair {
  std::string public_key;  // Z85, 40 characters
  std::string secret_key;
};

// Whether this libzmq was built with CURVE (Debian's is, with libsodium).
bool CurveAvailable();

// Throw std::runtime_error naming the file and what is wrong with it.
CurveKeyPair LoadSecretKeyFile(const std::string& path);
std::string LoadPublicKeyFile(const std::string& path);
std::set<std::string> LoadAllowFile(const std::string& path);

// A fresh key pair (cellplan keygen).
CurveKeyPair GenerateKeyPair();

class ZapAllowList {
 public:
  // Binds inproc://zeromq.zap.01 on `ctx`; CURVE connections whose client key is not in
  // `allowed` are refused during the handshake (the client never gets a reply).
  ZapAllowList(zmq::context_t& ctx, std::set<std::string> allowed);
  ~ZapAllowList();
  ZapAllowList(const ZapAllowList&) = delete;
  ZapAllowList& operator=(const ZapAllowList&) = delete;

 private:
  void Loop();
  zmq::socket_t socket_;  // used by the loop's thread only, after the constructor
  std::set<std::string> allowed_;
  std::atomic<bool> stop_{false};
  std::thread thread_;
};

}  // namespace cellplan::rpc
