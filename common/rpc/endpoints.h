#pragma once
// Turning configured endpoints into replicas.
#include <string>
#include <vector>

namespace cellplan::rpc {

// Splits each entry on commas (trimming blanks) and expands "tcp://HOST:PORT" where HOST is a
// name into one "tcp://ADDR:PORT" per distinct address it resolves to (IPv4 first; IPv6 as
// "tcp://[ADDR]:PORT" only when there is no IPv4 address), so a docker compose service scaled to
// three containers gives three replicas. Numeric hosts, "*", and other transports (ipc://,
// inproc://) pass through unchanged; a name that does not resolve is kept as written (libzmq
// resolves it again when it connects). Duplicates are removed, order is kept.
std::vector<std::string> ResolveEndpoints(const std::vector<std::string>& entries);

// Splits each entry on commas and trims blanks; empty items are dropped.
std::vector<std::string> SplitEndpoints(const std::vector<std::string>& entries);

// True when an entry names a tcp host that is not numeric, i.e. resolving it again later may give
// a different set of replicas.
bool NeedsResolution(const std::string& endpoint);

}  // namespace cellplan::rpc
