#include "common/rpc/endpoints.h"

#include <arpa/inet.h>
#include <netdb.h>
#include <sys/socket.h>

#include <algorithm>

namespace cellplan::rpc {
namespace {

std::string Trim(const std::string& s) {
  size_t b = s.find_first_not_of(" \t\r\n");
  if (b == std::string::npos) return "";
  size_t e = s.find_last_not_of(" \t\r\n");
  return s.substr(b, e - b + 1);
}

}  // namespace

std::vector<std::string> SplitEndpoints(const std::vector<std::string>& entries) {
  std::vector<std::string> out;
  for (const auto& entry : entries) {
    size_t start = 0;
    while (start <= entry.size()) {
      size_t comma = entry.find(',', start);
      if (comma == std::string::npos) comma = entry.size();
      std::string item = Trim(entry.substr(start, comma - start));
      if (!item.empty()) out.push_back(item);
      start = comma + 1;
    }
  }
  return out;
}

namespace {

// Splits "tcp://HOST:PORT" into host and port; false for anything else.
bool SplitTcp(const std::string& endpoint, std::string* host, std::string* port) {
  static const std::string kPrefix = "tcp://";
  if (endpoint.rfind(kPrefix, 0) != 0) return false;
  std::string rest = endpoint.substr(kPrefix.size());
  size_t colon = rest.rfind(':');
  if (colon == std::string::npos || colon == 0) return false;
  *host = rest.substr(0, colon);
  *port = rest.substr(colon + 1);
  return true;
}

bool IsNumericHost(const std::string& host) {
  if (host == "*" || host.front() == '[') return true;
  in_addr a4;
  in6_addr a6;
  return inet_pton(AF_INET, host.c_str(), &a4) == 1 || inet_pton(AF_INET6, host.c_str(), &a6) == 1;
}

std::vector<std::string> Lookup(const std::string& host, int family) {
  addrinfo hints{};
  hints.ai_family = family;
  hints.ai_socktype = SOCK_STREAM;
  addrinfo* result = nullptr;
  std::vector<std::string> out;
  if (getaddrinfo(host.c_str(), nullptr, &hints, &result) != 0) return out;
  for (addrinfo* p = result; p != nullptr; p = p->ai_next) {
    char buf[INET6_ADDRSTRLEN] = {0};
    const void* addr = p->ai_family == AF_INET
                           ? static_cast<const void*>(&reinterpret_cast<sockaddr_in*>(p->ai_addr)->sin_addr)
                           : static_cast<const void*>(&reinterpret_cast<sockaddr_in6*>(p->ai_addr)->sin6_addr);
    if (inet_ntop(p->ai_family, addr, buf, sizeof buf) == nullptr) continue;
    std::string a = buf;
    if (std::find(out.begin(), out.end(), a) == out.end()) out.push_back(a);
  }
  freeaddrinfo(result);
  return out;
}

}  // namespace

bool NeedsResolution(const std::string& endpoint) {
  std::string host, port;
  return SplitTcp(endpoint, &host, &port) && !IsNumericHost(host);
}

std::vector<std::string> ResolveEndpoints(const std::vector<std::string>& entries) {
  std::vector<std::string> out;
  auto add = [&](std::string e) {
    if (std::find(out.begin(), out.end(), e) == out.end()) out.push_back(std::move(e));
  };
  for (const auto& item : SplitEndpoints(entries)) {
    std::string host, port;
    if (!SplitTcp(item, &host, &port) || IsNumericHost(host)) {
      add(item);
      continue;
    }
    std::vector<std::string> addrs = Lookup(host, AF_INET);
    bool v6 = false;
    if (addrs.empty()) {
      addrs = Lookup(host, AF_INET6);
      v6 = true;
    }
    if (addrs.empty()) {
      add(item);
      continue;
    }
    for (const auto& a : addrs) add(v6 ? "tcp://[" + a + "]:" + port : "tcp://" + a + ":" + port);
  }
  return out;
}

}  // namespace cellplan::rpc
