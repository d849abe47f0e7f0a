#include "common/rpc/endpoints.h"

#include <gtest/gtest.h>

namespace cellplan::rpc {
namespace {

using Endpoints = std::vector<std::string>;

TEST(Endpoints, SplitsCommaListsAndTrims) {
  EXPECT_EQ(ResolveEndpoints({" tcp://127.0.0.1:1 , tcp://127.0.0.1:2,", "tcp://127.0.0.1:3"}),
            (Endpoints{"tcp://127.0.0.1:1", "tcp://127.0.0.1:2", "tcp://127.0.0.1:3"}));
}

TEST(Endpoints, RemovesDuplicatesKeepingOrder) {
  EXPECT_EQ(ResolveEndpoints({"tcp://127.0.0.1:2,tcp://127.0.0.1:1,tcp://127.0.0.1:2"}),
            (Endpoints{"tcp://127.0.0.1:2", "tcp://127.0.0.1:1"}));
}

TEST(Endpoints, LocalhostResolvesToOneIpv4Replica) {
  // localhost has both 127.0.0.1 and ::1 on most machines; that is one server, not two.
  EXPECT_EQ(ResolveEndpoints({"tcp://localhost:5601"}), (Endpoints{"tcp://127.0.0.1:5601"}));
  EXPECT_EQ(ResolveEndpoints({"tcp://localhost:5601,tcp://127.0.0.1:5601"}),
            (Endpoints{"tcp://127.0.0.1:5601"}));
  EXPECT_TRUE(NeedsResolution("tcp://localhost:5601"));
}

TEST(Endpoints, NumericHostsAndOtherTransportsPassThrough) {
  EXPECT_EQ(ResolveEndpoints({"tcp://10.1.2.3:7", "tcp://[::1]:8", "ipc:///tmp/x", "inproc://y",
                              "tcp://*:9"}),
            (Endpoints{"tcp://10.1.2.3:7", "tcp://[::1]:8", "ipc:///tmp/x", "inproc://y",
                       "tcp://*:9"}));
  EXPECT_FALSE(NeedsResolution("tcp://10.1.2.3:7"));
  EXPECT_FALSE(NeedsResolution("ipc:///tmp/x"));
}

TEST(Endpoints, UnresolvableNameIsKeptAsWritten) {
  EXPECT_EQ(ResolveEndpoints({"tcp://no-such-host.invalid:5603"}),
            (Endpoints{"tcp://no-such-host.invalid:5603"}));
}

TEST(Endpoints, EmptyInputGivesNoReplicas) {
  EXPECT_TRUE(ResolveEndpoints({}).empty());
  EXPECT_TRUE(ResolveEndpoints({"", " , "}).empty());
  EXPECT_EQ(SplitEndpoints({"a, b"}), (Endpoints{"a", "b"}));
}

}  // namespace
}  // namespace cellplan::rpc
