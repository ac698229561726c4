// Framing, segments and scenario settings of the bridge: the pieces both sides share.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "hw_bridge/scenario_bridge.h"
#include "hw_bridge/shield.h"
#include "hw_bridge/wire.h"
#include "models/arm/arm_params.h"

namespace ttsim::hwb {
namespace {

Datagram sampleState() {
  Datagram d;
  d.mutable_header()->set_protocol_version(kProtocolVersion);
  d.mutable_header()->set_type(MSG_STATE);
  d.mutable_header()->set_session_id(42);
  d.mutable_header()->set_seq(7);
  for (int i = 0; i < kDof; ++i) d.mutable_state()->add_q_rad(0.1 * i);
  return d;
}

TEST(Wire, RoundTripsAndRefusesEveryDamagedForm) {
  const std::string bytes = encodeDatagram(sampleState());
  Datagram out;
  ASSERT_EQ(decodeDatagram(bytes, out), DecodeStatus::kOk);
  EXPECT_EQ(out.header().seq(), 7u);
  EXPECT_EQ(out.state().q_rad(6), 0.6000000000000001);
  // Every single-bit flip anywhere is refused as corrupt (CRC-32 catches all of them).
  for (std::size_t bit = 0; bit < 8 * bytes.size(); ++bit) {
    std::string b = bytes;
    b[bit / 8] = static_cast<char>(b[bit / 8] ^ (1 << (bit % 8)));
    ASSERT_EQ(decodeDatagram(b, out), DecodeStatus::kCorrupt) << "bit " << bit;
  }
  EXPECT_EQ(decodeDatagram(bytes.substr(0, 7), out), DecodeStatus::kCorrupt);
  EXPECT_EQ(decodeDatagram(std::string(4000, 'x'), out), DecodeStatus::kCorrupt);
  Datagram v = sampleState();
  v.mutable_header()->set_protocol_version(2);
  EXPECT_EQ(decodeDatagram(encodeDatagram(v), out), DecodeStatus::kBadVersion);
  Datagram t = sampleState();
  t.mutable_header()->set_type(MSG_CMD);  // a CMD header on a STATE body
  EXPECT_EQ(decodeDatagram(encodeDatagram(t), out), DecodeStatus::kBadType);
}

TEST(Wire, ControlFramesSplitAnywhereAndOversizeIsRefused) {
  ControlRequest r;
  r.set_id(3);
  r.mutable_hello()->set_client("test");
  const std::string f = frameControl(r) + frameControl(r);
  std::string buf, payload;
  int got = 0;
  for (char c : f) {  // byte by byte, as TCP may deliver it
    buf.push_back(c);
    while (unframeControl(buf, payload)) {
      ControlRequest back;
      ASSERT_TRUE(back.ParseFromString(payload));
      EXPECT_EQ(back.hello().client(), "test");
      ++got;
    }
  }
  EXPECT_EQ(got, 2);
  std::string huge("\xff\xff\xff\x7f", 4);
  EXPECT_THROW(unframeControl(huge, payload), std::runtime_error);
}

TEST(Segment, HermiteReproducesACubicExactly) {
  // q(t) = a + b t + c t^2 + d t^3 per joint: a Hermite segment through its samples is exact.
  const double dt = 0.002;
  auto cubic = [](int j, double t, double& q, double& qd) {
    const double a = 0.1 * j, b = 0.5 - 0.1 * j, c = 2.0, d = -30.0 + j;
    q = a + b * t + c * t * t + d * t * t * t;
    qd = b + 2 * c * t + 3 * d * t * t;
  };
  Segment seg;
  seg.t0_tick = 100;
  seg.dt_ticks = 3;
  seg.n = 4;
  for (int p = 0; p < seg.n; ++p) {
    for (int j = 0; j < kDof; ++j) cubic(j, p * 3 * dt, seg.q[p][j], seg.qd[p][j]);
  }
  for (int k = 100; k <= seg.endTick(); ++k) {
    Vector7d q, qd;
    ASSERT_TRUE(seg.evaluate(k, dt, q, qd));
    for (int j = 0; j < kDof; ++j) {
      double qe, qde;
      cubic(j, (k - 100) * dt, qe, qde);
      EXPECT_NEAR(q[j], qe, 1e-14);
      EXPECT_NEAR(qd[j], qde, 1e-11);
    }
  }
  Vector7d q, qd;
  EXPECT_FALSE(seg.evaluate(seg.endTick() + 1, dt, q, qd));  // past the end: extrapolate
  // Through the protocol and back: the same segment.
  Command c;
  segmentToProto(seg, c);
  Segment back;
  std::string err;
  ASSERT_TRUE(segmentFromProto(c, back, err)) << err;
  EXPECT_EQ(back.endTick(), seg.endTick());
  EXPECT_EQ(back.q[3], seg.q[3]);
  c.set_n_points(9);
  EXPECT_FALSE(segmentFromProto(c, back, err));
  EXPECT_NE(err.find("n_points = 9"), std::string::npos);
}

TEST(ScenarioBridge, LimitsOnlyTightenAndNameTheField) {
  const auto& params = arm::wam7wParams();
  proto::HwBridgeConfig c;
  for (int i = 0; i < kDof; ++i) c.add_qd_max_radps(2.0);
  EXPECT_DOUBLE_EQ(limitsFrom(c, params).qd_max_radps[3], 2.0);
}

TEST(ScenarioBridge, LooseningIsAnErrorNamingFieldValueAndLimit) {
  const auto& params = arm::wam7wParams();
  proto::HwBridgeConfig c;
  for (int i = 0; i < kDof; ++i) c.add_q_max_rad(params.joint(i).q_max_rad());
  c.set_q_max_rad(2, params.joint(2).q_max_rad() + 0.1);
  try {
    limitsFrom(c, params);
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_STREQ(e.what(), "arm.bridge.q_max_rad[2] = 2.9: may only tighten the current 2.8 (<=)");
  }
}

TEST(ScenarioBridge, PortFromAFileOrAClearError) {
  proto::HwBridgeConfig c;
  c.set_control_port(5555);
  EXPECT_EQ(controlPortFrom(c), 5555);
  const std::string f = ::testing::TempDir() + "hwb_port_test";
  std::ofstream(f) << "4242 4343\n";
  c.set_control_port_file(f);
  EXPECT_EQ(controlPortFrom(c), 4242);
  c.set_control_port_file(f + ".missing");
  try {
    controlPortFrom(c);
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(f + ".missing"), std::string::npos) << e.what();
  }
}

}  // namespace
}  // namespace ttsim::hwb
