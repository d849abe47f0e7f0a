#pragma once
// Framing of cellplan RPC over ZeroMQ, kept apart from the sockets so it is testable alone.
//
//   client DEALER sends        [""][RequestEnvelope]
//   server ROUTER receives     [identity][""][RequestEnvelope]
//   server ROUTER sends        [identity][""][ReplyEnvelope]
//   client DEALER receives     [""][ReplyEnvelope]
//
// The empty delimiter frame is always present (REQ-compatible layout); exactly one protobuf
// message per frame.
#include <cstddef>
#include <string>
#include <vector>

#include "cellplan/v1/rpc.pb.h"
#include "common/status/status.h"

namespace cellplan::rpc {

cellplan::v1::StatusCode ToProtoCode(StatusCode code);
// Codes outside the known range map to kUnknown.
StatusCode FromProtoCode(int code);

// The status a reply carries (code, message, field).
Status StatusFromReply(const cellplan::v1::ReplyEnvelope& reply);
void SetReplyStatus(const Status& status, cellplan::v1::ReplyEnvelope* reply);

// ZMQ_MAXMSGSIZE for a payload limit: twice the limit plus slack, so a payload up to twice the limit
// (e.g. 100 MiB against the default 64 MiB) is still read and answered RESOURCE_EXHAUSTED, while a
// far larger message makes libzmq drop the connection instead of buffering it without bound.
int64_t MaxMessageSize(size_t max_payload_bytes);

// Server side: decodes the frames that follow the ROUTER identity frame. Returns OK and fills
// *out, or the status to reply with (INVALID_ARGUMENT for malformed framing or an unparsable
// envelope, RESOURCE_EXHAUSTED for an oversized payload). When the envelope parses, *out is
// filled even on error so the reply can carry its request id.
Status DecodeRequestFrames(const std::vector<std::string>& frames, size_t max_payload_bytes,
                           cellplan::v1::RequestEnvelope* out);

// Client side: decodes the frames a DEALER receives. Returns false when they are not
// [""][ReplyEnvelope]; *error then says why.
bool DecodeReplyFrames(const std::vector<std::string>& frames, cellplan::v1::ReplyEnvelope* out,
                       std::string* error);

// "cellplan.v1.IkService/SolveWorkpieces" -> "cellplan.v1.IkService"; "" when there is no '/'.
std::string ServiceOfMethod(const std::string& method);

}  // namespace cellplan::rpc
