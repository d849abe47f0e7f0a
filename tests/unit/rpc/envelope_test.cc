#include "common/rpc/envelope.h"

#include <gtest/gtest.h>

namespace cellplan::rpc {
namespace {

std::string Request(uint64_t id, const std::string& method, const std::string& payload = "") {
  cellplan::v1::RequestEnvelope env;
  env.set_request_id(id);
  env.set_method(method);
  env.set_payload(payload);
  return env.SerializeAsString();
}

TEST(Envelope, DecodesWellFormedRequest) {
  cellplan::v1::RequestEnvelope env;
  Status s = DecodeRequestFrames({"", Request(7, "svc/M", "abc")}, 1024, &env);
  ASSERT_TRUE(s.ok()) << s.ToString();
  EXPECT_EQ(env.request_id(), 7u);
  EXPECT_EQ(env.method(), "svc/M");
  EXPECT_EQ(env.payload(), "abc");
}

TEST(Envelope, MissingDelimiterIsInvalidButKeepsRequestId) {
  cellplan::v1::RequestEnvelope env;
  Status s = DecodeRequestFrames({Request(9, "svc/M")}, 1024, &env);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field, "frames");
  EXPECT_EQ(env.request_id(), 9u);
}

TEST(Envelope, ExtraFramesAreInvalid) {
  cellplan::v1::RequestEnvelope env;
  Status s = DecodeRequestFrames({"", "x", Request(1, "svc/M")}, 1024, &env);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_NE(s.message.find("got 3"), std::string::npos) << s.message;
}

TEST(Envelope, GarbageEnvelopeIsInvalid) {
  cellplan::v1::RequestEnvelope env;
  Status s = DecodeRequestFrames({"", std::string("\xff\xff\xff\xff", 4)}, 1024, &env);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field, "envelope");
  EXPECT_EQ(env.request_id(), 0u);
}

TEST(Envelope, OnlyDelimiterIsInvalid) {
  cellplan::v1::RequestEnvelope env;
  EXPECT_EQ(DecodeRequestFrames({""}, 1024, &env).code, StatusCode::kInvalidArgument);
  EXPECT_EQ(DecodeRequestFrames({}, 1024, &env).code, StatusCode::kInvalidArgument);
}

TEST(Envelope, EmptyMethodIsInvalid) {
  cellplan::v1::RequestEnvelope env;
  Status s = DecodeRequestFrames({"", Request(3, "")}, 1024, &env);
  EXPECT_EQ(s.code, StatusCode::kInvalidArgument);
  EXPECT_EQ(s.field, "method");
}

TEST(Envelope, OversizedPayloadIsResourceExhausted) {
  cellplan::v1::RequestEnvelope env;
  Status s = DecodeRequestFrames({"", Request(4, "svc/M", std::string(1025, 'x'))}, 1024, &env);
  EXPECT_EQ(s.code, StatusCode::kResourceExhausted);
  EXPECT_EQ(s.field, "payload");
  EXPECT_EQ(env.request_id(), 4u);
  EXPECT_TRUE(DecodeRequestFrames({"", Request(4, "svc/M", std::string(1024, 'x'))}, 1024, &env).ok());
}

TEST(Envelope, StatusRoundTripsThroughReply) {
  cellplan::v1::ReplyEnvelope reply;
  SetReplyStatus({StatusCode::kFailedPrecondition, "why", "workpieces[3].grasp_poses[0]"}, &reply);
  EXPECT_EQ(reply.code(), cellplan::v1::FAILED_PRECONDITION);
  Status s = StatusFromReply(reply);
  EXPECT_EQ(s.code, StatusCode::kFailedPrecondition);
  EXPECT_EQ(s.message, "why");
  EXPECT_EQ(s.field, "workpieces[3].grasp_poses[0]");
  for (int c = 0; c <= 16; ++c) {
    EXPECT_EQ(static_cast<int>(ToProtoCode(static_cast<StatusCode>(c))), c);
    EXPECT_EQ(static_cast<int>(FromProtoCode(c)), c);
  }
  EXPECT_EQ(FromProtoCode(99), StatusCode::kUnknown);
}

TEST(Envelope, DecodesReplyFrames) {
  cellplan::v1::ReplyEnvelope reply;
  reply.set_request_id(5);
  reply.set_kind(cellplan::v1::STREAM_ITEM);
  cellplan::v1::ReplyEnvelope out;
  std::string error;
  ASSERT_TRUE(DecodeReplyFrames({"", reply.SerializeAsString()}, &out, &error)) << error;
  EXPECT_EQ(out.request_id(), 5u);
  EXPECT_EQ(out.kind(), cellplan::v1::STREAM_ITEM);
  EXPECT_FALSE(DecodeReplyFrames({reply.SerializeAsString()}, &out, &error));
  EXPECT_FALSE(DecodeReplyFrames({"", std::string("\xff\xff", 2)}, &out, &error));
}

TEST(Envelope, MaxMessageSizeIsAboveThePayloadLimit) {
  EXPECT_GT(MaxMessageSize(64u << 20), int64_t{64} << 20);
  // A 100 MiB payload against the default limit is read and refused, not dropped unanswered.
  EXPECT_GT(MaxMessageSize(64u << 20), int64_t{100} << 20);
  EXPECT_LT(MaxMessageSize(64u << 20), int64_t{200} << 20);
}

TEST(Envelope, ServiceOfMethod) {
  EXPECT_EQ(ServiceOfMethod("cellplan.v1.IkService/SolveWorkpieces"), "cellplan.v1.IkService");
  EXPECT_EQ(ServiceOfMethod("nomethod"), "");
}

}  // namespace
}  // namespace cellplan::rpc
