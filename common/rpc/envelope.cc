#include "common/rpc/envelope.h"

namespace cellplan::rpc {

cellplan::v1::StatusCode ToProtoCode(StatusCode code) {
  int c = static_cast<int>(code);
  return cellplan::v1::StatusCode_IsValid(c) ? static_cast<cellplan::v1::StatusCode>(c)
                                              : cellplan::v1::UNKNOWN;
}

StatusCode FromProtoCode(int code) {
  if (code < 0 || code > static_cast<int>(StatusCode::kUnauthenticated)) return StatusCode::kUnknown;
  return static_cast<StatusCode>(code);
}

Status StatusFromReply(const cellplan::v1::ReplyEnvelope& reply) {
  return {FromProtoCode(reply.code()), reply.message(), reply.field()};
}

void SetReplyStatus(const Status& status, cellplan::v1::ReplyEnvelope* reply) {
  reply->set_code(ToProtoCode(status.code));
  reply->set_message(status.message);
  reply->set_field(status.field);
}

int64_t MaxMessageSize(size_t max_payload_bytes) {
  // 1 MiB of slack covers the envelope's other fields many times over.
  return 2 * static_cast<int64_t>(max_payload_bytes) + (int64_t{1} << 20);
}

Status DecodeRequestFrames(const std::vector<std::string>& frames, size_t max_payload_bytes,
                           cellplan::v1::RequestEnvelope* out) {
  out->Clear();
  if (frames.empty()) {
    return InvalidArgument("frames", "message has no frames after the identity");
  }
  // Recover the request id when the last frame parses, even if the framing is wrong.
  const bool parses = out->ParseFromString(frames.back());
  if (!parses) out->Clear();
  if (frames.size() != 2 || !frames[0].empty()) {
    return InvalidArgument(
        "frames", "expected 2 frames after the identity (empty delimiter, RequestEnvelope), got " +
                      std::to_string(frames.size()) +
                      (frames.size() >= 1 && !frames[0].empty() ? " without an empty delimiter" : ""));
  }
  if (!parses) {
    return InvalidArgument("envelope", "frame of " + std::to_string(frames[1].size()) +
                                           " bytes does not parse as cellplan.v1.RequestEnvelope");
  }
  if (out->method().empty()) return InvalidArgument("method", "method name is empty");
  if (out->payload().size() > max_payload_bytes) {
    return {StatusCode::kResourceExhausted,
            "payload of " + std::to_string(out->payload().size()) + " bytes exceeds the limit of " +
                std::to_string(max_payload_bytes) + " bytes",
            "payload"};
  }
  return Status::Ok();
}

bool DecodeReplyFrames(const std::vector<std::string>& frames, cellplan::v1::ReplyEnvelope* out,
                       std::string* error) {
  if (frames.size() != 2 || !frames[0].empty()) {
    *error = "expected 2 frames (empty delimiter, ReplyEnvelope), got " +
             std::to_string(frames.size());
    return false;
  }
  if (!out->ParseFromString(frames[1])) {
    *error = "frame of " + std::to_string(frames[1].size()) +
             " bytes does not parse as cellplan.v1.ReplyEnvelope";
    return false;
  }
  return true;
}

std::string ServiceOfMethod(const std::string& method) {
  auto slash = method.rfind('/');
  return slash == std::string::npos ? std::string() : method.substr(0, slash);
}

}  // namespace cellplan::rpc
