// cellplan-echo-server: a minimal server built on common/rpc, started as a real process by the
// rpc contract test.
#include <chrono>
#include <thread>

#include "common/rpc/service_main.h"
#include "echo.pb.h"

int main(int argc, char** argv) {
  using cellplan::test::EchoRequest;
  using cellplan::test::EchoResponse;
  const cellplan::rpc::ServiceDescription description{
      "cellplan-echo-server", "cellplan.test.EchoService", "tcp://127.0.0.1:5699", "CELLPLAN_ECHO"};
  return cellplan::rpc::RunService(
      argc, argv, description, nullptr, [](cellplan::rpc::Server& server) {
        server.AddUnary<EchoRequest, EchoResponse>(
            "cellplan.test.EchoService/Echo",
            [](cellplan::rpc::CallContext& ctx, const EchoRequest& req, EchoResponse* resp) {
              if (req.until_cancelled()) {
                const auto end = std::chrono::steady_clock::now() +
                                 std::chrono::milliseconds(req.sleep_ms());
                while (std::chrono::steady_clock::now() < end && !ctx.Cancelled())
                  std::this_thread::sleep_for(std::chrono::milliseconds(5));
                if (ctx.Cancelled()) return cellplan::Status{cellplan::StatusCode::kCancelled, "", ""};
              } else {
                std::this_thread::sleep_for(std::chrono::milliseconds(req.sleep_ms()));
              }
              resp->set_text(req.text());
              return cellplan::Status::Ok();
            });
        server.AddStreaming<EchoRequest>(
            "cellplan.test.EchoService/EchoStream",
            [](cellplan::rpc::CallContext& ctx, const EchoRequest& req) {
              for (uint32_t i = 0; i < req.repeat(); ++i) {
                if (req.until_cancelled()) {
                  if (ctx.Cancelled()) return cellplan::Status{cellplan::StatusCode::kCancelled, "", ""};
                  std::this_thread::sleep_for(std::chrono::milliseconds(10));
                }
                EchoResponse item;
                item.set_text(req.text());
                item.set_sequence(i);
                ctx.Write(item);
              }
              return cellplan::Status::Ok();
            });
      });
}
