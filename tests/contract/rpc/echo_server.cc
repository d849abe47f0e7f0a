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
            [](cellplan::rpc::CallContext&, const EchoRequest& req, EchoResponse* resp) {
              std::this_thread::sleep_for(std::chrono::milliseconds(req.sleep_ms()));
              resp->set_text(req.text());
              return cellplan::Status::Ok();
            });
        server.AddStreaming<EchoRequest>(
            "cellplan.test.EchoService/EchoStream",
            [](cellplan::rpc::CallContext& ctx, const EchoRequest& req) {
              for (uint32_t i = 0; i < req.repeat(); ++i) {
                EchoResponse item;
                item.set_text(req.text());
                item.set_sequence(i);
                ctx.Write(item);
              }
              return cellplan::Status::Ok();
            });
      });
}
