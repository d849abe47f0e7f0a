#include "common/rpc/curve.h"

#include <spdlog/spdlog.h>

#include <array>
#include <chrono>
#include <fstream>
#include <stdexcept>
#include <vector>
#include <zmq_addon.hpp>

namespace cellplan::rpc {
namespace {

std::vector<std::string> KeyLines(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw std::runtime_error("CURVE key file " + path + ": cannot be opened");
  std::vector<std::string> keys;
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    ++n;
    const size_t a = line.find_first_not_of(" \t\r");
    if (a == std::string::npos || line[a] == '#') continue;
    const size_t b = line.find_last_not_of(" \t\r");
    std::string key = line.substr(a, b - a + 1);
    uint8_t raw[32];
    if (key.size() != 40 || zmq_z85_decode(raw, key.c_str()) == nullptr) {
      throw std::runtime_error("CURVE key file " + path + ":" + std::to_string(n) +
                               ": not a 40-character Z85 key");
    }
    keys.push_back(std::move(key));
  }
  if (keys.empty()) throw std::runtime_error("CURVE key file " + path + ": no key in it");
  return keys;
}

}  // namespace

bool CurveAvailable() { return zmq_has("curve") != 0; }

CurveKeyPair LoadSecretKeyFile(const std::string& path) {
  if (!CurveAvailable()) throw std::runtime_error("this libzmq has no CURVE support");
  CurveKeyPair k;
  k.secret_key = KeyLines(path).front();
  char pub[41];
  if (zmq_curve_public(pub, k.secret_key.c_str()) != 0) {
    throw std::runtime_error("CURVE key file " + path + ": no public key derives from it");
  }
  k.public_key = pub;
  return k;
}

std::string LoadPublicKeyFile(const std::string& path) { return KeyLines(path).front(); }

std::set<std::string> LoadAllowFile(const std::string& path) {
  const std::vector<std::string> keys = KeyLines(path);
  return {keys.begin(), keys.end()};
}

CurveKeyPair GenerateKeyPair() {
  char pub[41], sec[41];
  if (zmq_curve_keypair(pub, sec) != 0) throw std::runtime_error("this libzmq has no CURVE support");
  return {pub, sec};
}

ZapAllowList::ZapAllowList(zmq::context_t& ctx, std::set<std::string> allowed)
    : socket_(ctx, zmq::socket_type::rep), allowed_(std::move(allowed)) {
  socket_.set(zmq::sockopt::linger, 0);
  socket_.bind("inproc://zeromq.zap.01");
  thread_ = std::thread([this] { Loop(); });
}

ZapAllowList::~ZapAllowList() {
  // The loop polls with a timeout and checks the flag: the socket is only ever touched by it.
  stop_ = true;
  if (thread_.joinable()) thread_.join();
}

void ZapAllowList::Loop() {
  while (!stop_) {
    zmq::pollitem_t item{socket_.handle(), 0, ZMQ_POLLIN, 0};
    try {
      zmq::poll(&item, 1, std::chrono::milliseconds(100));
    } catch (const zmq::error_t&) {
      return;
    }
    if (!(item.revents & ZMQ_POLLIN)) continue;
    std::vector<zmq::message_t> req;
    try {
      if (!zmq::recv_multipart(socket_, std::back_inserter(req))) continue;
    } catch (const zmq::error_t&) {
      return;
    }
    // ZAP 1.0 (RFC 27): version, request id, domain, address, identity, mechanism, credentials.
    std::string status = "400", text = "client key not allowed";
    std::string key;
    if (req.size() >= 7 && req[5].to_string() == "CURVE" && req[6].size() == 32) {
      char z85[41];
      zmq_z85_encode(z85, static_cast<const uint8_t*>(req[6].data()), 32);
      key = z85;
      if (allowed_.count(key)) status = "200", text = "OK";
    }
    if (status != "200") {
      spdlog::warn("rpc: CURVE client refused (key {}, address {})", key.empty() ? "none" : key,
                   req.size() >= 4 ? req[3].to_string() : "?");
    }
    const std::string version = "1.0", request_id = req.size() > 1 ? req[1].to_string() : std::string();
    std::array<zmq::const_buffer, 6> reply = {zmq::buffer(version), zmq::buffer(request_id),
                                              zmq::buffer(status),  zmq::buffer(text),
                                              zmq::buffer(key),     zmq::const_buffer()};
    try {
      zmq::send_multipart(socket_, reply);
    } catch (const zmq::error_t&) {
      return;
    }
  }
}

}  // namespace cellplan::rpc
