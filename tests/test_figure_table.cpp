// The figure-shaped table: one row per tick in tick order whatever order the messages come in, x(q)
// from the model, a lost tick skipped (and counted) rather than stalling the table, other runs ignored.
#include <sstream>

#include <gtest/gtest.h>

#include "handarm/config/robot_config.hpp"
#include "handarm/config/scenario.hpp"
#include "handarm/model/kinematics.hpp"
#include "handarm/node/figure_table.hpp"
#include "string_sink.hpp"

namespace handarm::test {
namespace {

class FigureTableTest : public ::testing::Test {
 protected:
  FigureTableTest()
      : scenario_(config::loadScenario(std::string(HANDARM_CONFIGS_DIR) + "/planar_line.yaml")),
        model_(*scenario_.model),
        table_(scenario_, "run", std::make_unique<StringSink>(text_)) {}

  handarm::joint_state_t state(int64_t tick, double q1, const std::string& run_id = "run") const {
    handarm::joint_state_t message;
    message.utime = 0;
    message.run_id = run_id;
    message.tick = tick;
    message.num_joints = 4;
    message.position = {q1, 0.0, 0.0, 0.0};
    message.velocity = message.effort = {0.0, 0.0, 0.0, 0.0};
    return message;
  }
  static handarm::setpoint_t setpoint(int64_t tick) {
    handarm::setpoint_t message;
    message.run_id = "run";
    message.tick = tick;
    message.task_dim = 3;
    message.x_d = {1.0, 0.5, 0.0};
    message.xdot_d = {0.0, 0.0, 0.0};
    message.force_dim = 0;
    return message;
  }
  static handarm::gains_t gains(int64_t tick) {
    handarm::gains_t message;
    message.run_id = "run";
    message.tick = tick;
    message.alpha1 = 1.0;
    message.alpha2 = message.alpha3 = 0.0;
    return message;
  }
  std::vector<std::string> rows() const {
    std::vector<std::string> lines;
    std::istringstream in(text_);
    for (std::string line; std::getline(in, line);) lines.push_back(line);
    return lines;
  }

  std::string text_;
  const config::Scenario scenario_;
  const model::Model& model_;
  node::FigureTable table_;
};

TEST_F(FigureTableTest, HeaderNamesEveryPlottedQuantityWithItsUnit) {
  EXPECT_EQ(rows().at(0),
            "t_s,tick,xd_x_m,xd_y_m,xd_z_m,x_x_m,x_y_m,x_z_m,error_mm,q_joint1_rad,q_joint2_rad,q_joint3_rad,"
            "q_joint4_rad,alpha1_ratio,alpha2_ratio,alpha3_ratio");
}

TEST(FigureTableWholeHand, HeaderHasTheObjectPoseAndTheFingertipDistances) {
  const config::Scenario scenario = config::loadScenario(std::string(HANDARM_CONFIGS_DIR) + "/whole_hand_case1.yaml");
  std::string text;
  const node::FigureTable table(scenario, "run", std::make_unique<StringSink>(text));
  EXPECT_EQ(text.substr(0, text.find(",error_mm")),
            "t_s,tick,xd_x_m,xd_y_m,xd_z_m,xd_rx_rad,xd_ry_rad,xd_rz_rad,xd_d12_m,xd_d23_m,xd_d31_m,"
            "x_x_m,x_y_m,x_z_m,x_rx_rad,x_ry_rad,x_rz_rad,x_d12_m,x_d23_m,x_d31_m");
}

TEST_F(FigureTableTest, RowsComeInTickOrderWithTheTaskPointAtTheMeasuredQ) {
  table_.onSetpoint(setpoint(0));
  table_.onSetpoint(setpoint(1));
  table_.onState(state(1, 0.2));  // tick 1 before tick 0 is complete
  table_.onGains(gains(1));
  EXPECT_EQ(rows().size(), 1u);
  table_.onState(state(0, 0.1));
  table_.onGains(gains(0));
  ASSERT_EQ(rows().size(), 3u);
  EXPECT_EQ(rows()[1].rfind("0,0,1,0.5,0,", 0), 0u) << rows()[1];
  EXPECT_EQ(rows()[2].rfind("0.005,1,1,0.5,0,", 0), 0u) << rows()[2];
  model::Data data(model_);
  model::forwardKinematics(model_, data, Eigen::Vector4d(0.2, 0, 0, 0));
  const Eigen::Vector3d x = data.oMf[static_cast<size_t>(model_.frameIndex("tip"))].translation();
  std::istringstream fields(rows()[2]);
  std::vector<double> values;
  for (std::string field; std::getline(fields, field, ',');) values.push_back(std::stod(field));
  EXPECT_NEAR(values[5], x.x(), 1e-12);
  EXPECT_NEAR(values[6], x.y(), 1e-12);
  EXPECT_NEAR(values[8], (Eigen::Vector3d(1.0, 0.5, 0.0) - x).norm() * 1e3, 1e-9);
  EXPECT_EQ(values[9], 0.2);
}

TEST_F(FigureTableTest, ALostMessageSkipsItsTickOnceAWindowHasPassedAndOtherRunsAreIgnored) {
  table_.onState(state(0, 0.1, "another run"));
  table_.onSetpoint(setpoint(0));
  table_.onGains(gains(0));  // tick 0's state was another run's: tick 0 stays incomplete
  for (int64_t tick = 1; tick <= 8; ++tick) {
    table_.onSetpoint(setpoint(tick));
    table_.onState(state(tick, 0.0));
    table_.onGains(gains(tick));
  }
  EXPECT_EQ(table_.skippedTicks(), 1);
  ASSERT_EQ(rows().size(), 1u + 8u);
  EXPECT_EQ(rows()[1].rfind("0.005,1,", 0), 0u) << rows()[1];
}

}  // namespace
}  // namespace handarm::test
