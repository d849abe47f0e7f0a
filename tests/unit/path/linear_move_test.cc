// The path service's linear segments (issue #15): straight TCP lines within 1 mm on one branch,
// timed within the joint limits and the TCP speed limit, with the Cartesian path in the reply.
#include <gtest/gtest.h>

#include <cmath>
#include <optional>

#include "common/collision/collision_model.h"
#include "common/kinematics/cartesian_line.h"
#include "common/kinematics/forward_kinematics.h"
#include "common/kinematics/inverse_kinematics.h"
#include "common/kinematics/robot_proto.h"
#include "common/status/status.h"
#include "services/path/lib/path_service.h"
#include "services/path/lib/query_world.h"
#include "tests/unit/path/demo_util.h"

namespace cellplan::path {
namespace {

using kinematics::Joints;

class LinearSegment : public ::testing::Test {
 protected:
  void SetUp() override {
    file_ = testing::LoadDemoCell();
    robot_ = kinematics::RobotFromProto(file_.robot);
    model_ = collision::CollisionModelFromProto(file_.robot, file_.cell);
    options_.cache_dir = "";  // no roadmap is needed, nor written
    grasp_ = *testing::TopDownConfig(robot_, *model_, 0.40, -0.30, 0.04, 0.3, "", testing::Home());
    const kinematics::LineTrace up = kinematics::TraceLine(
        robot_, grasp_, kinematics::Displaced(robot_, grasp_, Eigen::Vector3d::UnitZ(), 0.05));
    ASSERT_TRUE(up.ok) << up.reason;
    up_ = up.q.back();
  }

  v1::PlanSegmentRequest Request(const Joints& a, const Joints& b, v1::SegmentKind kind,
                                 const std::string& holding, double speed = 0) {
    v1::PlanSegmentRequest req;
    *req.mutable_robot() = file_.robot;
    *req.mutable_cell() = file_.cell;
    kinematics::JointsToProto(a, req.mutable_segment()->mutable_start());
    kinematics::JointsToProto(b, req.mutable_segment()->mutable_goal());
    req.mutable_segment()->set_holding(holding);
    req.mutable_segment()->set_kind(kind);
    req.mutable_segment()->set_linear_speed(speed);
    return req;
  }

  config::CellFile file_;
  kinematics::RobotModel robot_;
  std::unique_ptr<collision::CollisionModel> model_;
  PathServiceOptions options_;
  Joints grasp_, up_;
};

double FromSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const double u = std::clamp((p - a).dot(b - a) / (b - a).squaredNorm(), 0.0, 1.0);
  return (a + u * (b - a) - p).norm();
}

Joints Q(const google::protobuf::RepeatedField<double>& q) {
  Joints j;
  for (int k = 0; k < 6; ++k) j[k] = q[k];
  return j;
}

TEST_F(LinearSegment, RetreatIsStraightWithinAMillimetreTimedAndCollisionFree) {
  PathService service(options_);
  for (const double speed : {0.0, 0.1}) {
    const auto req = Request(grasp_, up_, v1::SEGMENT_KIND_GRASP_RETREAT, "box", speed);
    const auto resp = service.PlanSegment(req);
    // The segment's world: the held piece leaves the tray, touching it within the contact zone.
    const QueryWorld world(*model_, req.segment(), grasp_, up_, "segment");
    ASSERT_EQ(resp.outcome(), v1::SEGMENT_PLANNED) << resp.detail();
    const v1::Segment& s = resp.segment();
    EXPECT_EQ(s.planner(), "linear");
    ASSERT_GE(s.points_size(), 3);
    ASSERT_EQ(s.tcp_path_size(), s.points_size());
    EXPECT_LE(s.max_line_deviation_m(), 0.001);
    EXPECT_EQ(Q(s.points(0).q()), grasp_);
    EXPECT_EQ(Q(s.points(s.points_size() - 1).q()), up_);
    const Eigen::Vector3d a = kinematics::ForwardKinematics(robot_, grasp_).translation();
    const Eigen::Vector3d b = kinematics::ForwardKinematics(robot_, up_).translation();
    const double v_tcp = speed > 0 ? speed : 0.25;
    for (int i = 0; i < s.points_size(); ++i) {
      const auto& p = s.points(i);
      const Joints q = Q(p.q());
      const Eigen::Vector3d tcp = kinematics::ForwardKinematics(robot_, q).translation();
      EXPECT_LE(FromSegment(tcp, a, b), 0.001);
      const Eigen::Isometry3d reported = kinematics::PoseFromProto(s.tcp_path(i), "tcp");
      EXPECT_LT((reported.translation() - tcp).norm(), 1e-9);
      EXPECT_TRUE(world.Check(q).valid) << "point " << i;
      for (int j = 0; j < 6; ++j) {
        EXPECT_LE(std::abs(p.qd(j)), robot_.v_max[j]);
        EXPECT_LE(std::abs(p.qdd(j)), robot_.a_max[j] * 1.05);
      }
      if (i > 0) {
        const auto& prev = s.points(i - 1);
        const Joints dq = q - Q(prev.q());
        EXPECT_LE(dq.cwiseAbs().maxCoeff(), 0.05) << "a joint jumps";
        const double dt = p.t() - prev.t();
        ASSERT_GT(dt, 0);
        const Eigen::Vector3d prev_tcp = kinematics::ForwardKinematics(robot_, Q(prev.q())).translation();
        EXPECT_LE((tcp - prev_tcp).norm() / dt, v_tcp * 1.001);
      }
    }
    // At 0.25 m/s 5 cm take at least 0.2 s.
    EXPECT_GE(s.duration_s(), 0.05 / v_tcp);
  }
}

TEST_F(LinearSegment, AGoalOnAnotherBranchNamesTheGoal) {
  PathService service(options_);
  // The retreat end's pose on another IK branch: the line from start cannot get there.
  std::optional<Joints> other;
  for (const auto& s : kinematics::SolveIk(robot_, kinematics::ForwardKinematics(robot_, up_)).solutions)
    if ((s.q - up_).cwiseAbs().maxCoeff() > 0.1 && model_->IsFree(s.q, "box")) other = s.q;
  ASSERT_TRUE(other.has_value());
  try {
    service.PlanSegment(Request(grasp_, *other, v1::SEGMENT_KIND_GRASP_RETREAT, "box"));
    ADD_FAILURE() << "a goal on another branch was accepted";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().code, StatusCode::kInvalidArgument);
    EXPECT_EQ(e.status().field, "segment.goal") << e.what();
  }
  try {
    service.PlanSegment(Request(grasp_, up_, v1::SEGMENT_KIND_GRASP_RETREAT, "box", 5.0));
    ADD_FAILURE() << "a TCP speed of 5 m/s was accepted";
  } catch (const StatusError& e) {
    EXPECT_EQ(e.status().field, "segment.linear_speed") << e.what();
  }
}

TEST_F(LinearSegment, ALineThroughAnObstacleIsNoPathWithTheBodies) {
  PathService service(options_);
  // Down from the grasp into the tray: the fingers hit it.
  const kinematics::LineTrace down = kinematics::TraceLine(
      robot_, grasp_, kinematics::Displaced(robot_, grasp_, -Eigen::Vector3d::UnitZ(), 0.03));
  ASSERT_TRUE(down.ok) << down.reason;
  const auto resp = service.PlanSegment(
      Request(grasp_, down.q.back(), v1::SEGMENT_KIND_GRASP_APPROACH, ""));
  EXPECT_NE(resp.outcome(), v1::SEGMENT_PLANNED);
  EXPECT_NE(resp.detail().find("tray"), std::string::npos) << resp.detail();
}

}  // namespace
}  // namespace cellplan::path
