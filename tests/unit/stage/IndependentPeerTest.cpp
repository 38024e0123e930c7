// ModbusStage against an independent Modbus TCP peer (IndependentModbusPeer.h: raw sockets, the
// generic register map implemented from docs/stage.md alone; no libmodbus, no stage simulator on
// the server side). Jogs and moves, then the protocol's legal variations. Synchronisation goes
// through the peer's own events (condition variable), never sleeps.

#include "IndependentModbusPeer.h"
#include "StageRig.h"

#include "core/common/Error.h"
#include "core/io/QscanReader.h"
#include "core/scene/Scene.h"
#include "core/scene/SphereShape.h"
#include "core/session/ScanPlan.h"
#include "core/session/ScanSession.h"
#include "hardware/modbus/ModbusError.h"
#include "hardware/modbus/ModbusStage.h"
#include "hardware/sensorsim/SimulatedLineSensor.h"
#ifdef QS_CLI_PATH
#include "tests/common/CliRunner.h"
#endif

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

using namespace qs;
using qs::test::IndependentModbusPeer;
namespace fs = std::filesystem;

namespace {

// The client side's axis set and deadlines as in the other stage tests (StageRig.h: X, Y linear,
// 100 steps/mm, +-100 mm; A rotary wrapping, 100 steps/deg); the peer itself uses none of our code.
using qs::test::in;
std::vector<StageAxisConfig> peerAxes() { return qs::test::testAxes({"X", "Y", "A"}); }

hw::ModbusStageConfig peerConfig(int port, int slave = 1, double responseTimeoutS = 0.25) {
    hw::ModbusStageConfig c;
    c.transport.kind = hw::ModbusTransport::Kind::Tcp;
    c.transport.host = "127.0.0.1";
    c.transport.port = port;
    c.transport.responseTimeoutS = responseTimeoutS;
    c.profile = hw::loadStageProfile(std::string(QS_RESOURCES_DIR) + "/devices/generic.json");
    c.axes = peerAxes();
    for (int ch = 0; ch < 3; ++ch) c.bindings.push_back({slave, ch});
    c.stallTimeoutS = 0.5;
    return c;
}

struct PeerRig {
    explicit PeerRig(int unitId = 1, int slave = 1, double responseTimeoutS = 0.25) : peer(unitId) {
        stage = std::make_unique<hw::ModbusStage>(peerConfig(peer.port(), slave, responseTimeoutS));
    }
    ~PeerRig() {
        stage.reset();
        peer.stop();
    }
    IndependentModbusPeer peer;
    std::unique_ptr<hw::ModbusStage> stage;

    void moveAndWait(const std::string& axis, double value) {
        stage->moveAbsolute({{axis, value}});
        ASSERT_TRUE(stage->waitInPosition(in(10.0), {axis})) << "axis " << axis << " did not reach " << value;
    }
};

std::string messageOf(const std::function<void()>& f) {
    try {
        f();
    } catch (const std::exception& e) {
        return e.what();
    }
    return "(no exception)";
}

}  // namespace

TEST(IndependentPeer, HomeMovesWrapAndOutputsWork) {
    PeerRig r;
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    r.stage->home();
    ASSERT_TRUE(r.stage->waitInPosition(in(5.0)));
    EXPECT_TRUE(r.peer.channel(0).homed);
    r.moveAndWait("X", 12.5);
    EXPECT_EQ(r.peer.positionSteps(0), 1250);
    EXPECT_NEAR(r.stage->status().axes[0].position, 12.5, 1e-9);
    r.stage->moveRelative({{"X", -2.5}});
    ASSERT_TRUE(r.stage->waitInPosition(in(10.0), {"X"}));
    EXPECT_EQ(r.peer.positionSteps(0), 1000);
    // Rotary wrap: 350 deg, then 10 deg the shortest way is +20 deg (not -340).
    r.moveAndWait("A", 350.0);
    const double before = r.peer.channel(2).pos;
    r.moveAndWait("A", 10.0);
    EXPECT_EQ(r.peer.positionSteps(2), 1000);
    EXPECT_NEAR(r.peer.channel(2).pos - before, 2000.0, 0.5);
    EXPECT_NEAR(r.stage->status().axes[2].position, 10.0, 1e-9);
    // Outputs: the laser is coil 0.
    r.stage->setOutput("laser", true);
    EXPECT_TRUE(r.peer.coil(0));
    r.stage->setOutput("laser", false);
    EXPECT_FALSE(r.peer.coil(0));
    // One move started per command, each with a fresh move id copied to lastMoveId.
    EXPECT_EQ(r.peer.channel(0).movesStarted, 2);
    EXPECT_EQ(r.peer.channel(2).movesStarted, 2);
}

TEST(IndependentPeer, JogRunsWhileKeptAliveAndStopsByTheWatchdog) {
    PeerRig r;
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    ASSERT_TRUE(r.stage->jogCapability().velocityMode);
    r.stage->jogVelocity("Y", 20.0);  // 2000 steps/s
    const auto c1 = r.peer.channel(1);
    EXPECT_TRUE(c1.jogging);
    EXPECT_EQ(c1.jogVelocity, 2000.0);
    EXPECT_EQ(c1.jogMax, 10000.0);  // +100 mm soft limit, in steps
    EXPECT_EQ(c1.jogMin, -10000.0);
    r.stage->jogVelocity("Y", 20.0);  // keep-alive
    EXPECT_EQ(r.peer.channel(1).jogWrites, 2);
    r.stage->stopJog("Y");
    EXPECT_FALSE(r.peer.channel(1).jogging);
    EXPECT_FALSE(r.peer.channel(1).jogTimedOut);
    // Sent once and never again: the PLC's 300 ms watchdog stops it (the driver never re-sends).
    r.stage->jogVelocity("X", -10.0);
    ASSERT_TRUE(r.peer.waitUntil([&] { return !r.peer.channel(0).jogging; }, 5.0));
    const auto c0 = r.peer.channel(0);
    EXPECT_TRUE(c0.jogTimedOut);
    EXPECT_EQ(c0.jogWrites, 1);
    EXPECT_NEAR(c0.pos, -1000.0 * 0.3, 1.0);  // v * 300 ms
}

TEST(IndependentPeer, ResponsesSplitIntoSingleByteSegmentsAreReassembled) {
    IndependentModbusPeer peer;
    hw::ModbusStageConfig c = peerConfig(peer.port());
    c.transport.byteTimeoutS = 0.25;  // a slow serial gateway: generous between bytes (load on this VM)
    hw::ModbusStage stage(c);
    ASSERT_TRUE(stage.waitConnected(in(5.0)));
    peer.setByteByByte(true);
    const auto polls0 = stage.statistics().polls;
    stage.moveAbsolute({{"X", -7.0}, {"Y", 3.0}});
    ASSERT_TRUE(stage.waitInPosition(in(10.0)));
    ASSERT_TRUE(peer.waitUntil([&] { return stage.statistics().polls >= polls0 + 5; }, 10.0));
    EXPECT_EQ(peer.positionSteps(0), -700);
    EXPECT_NEAR(stage.status().axes[0].position, -7.0, 1e-9);
    EXPECT_NEAR(stage.status().axes[1].position, 3.0, 1e-9);
    const auto st = stage.statistics();
    EXPECT_EQ(st.pollFailures, 0u);
    EXPECT_EQ(st.reconnects, 0u);
    EXPECT_EQ(peer.connections(), 1u);
}

TEST(IndependentPeer, PlcMappingOnlyTheDocumentedRegistersIsReadWithoutTheGaps) {
    // The driver reads 0x0000 x21 in one request (mergeGap 8), across 0x0005-0x0007 and
    // 0x000D-0x000F, which the map does not document. A PLC that maps only the documented
    // registers refused every poll with ILLEGAL DATA ADDRESS: the stage never connected.
    IndependentModbusPeer peer;
    peer.setStrictMap(true);
    hw::ModbusStage stage(peerConfig(peer.port()));
    ASSERT_TRUE(stage.waitConnected(in(5.0))) << stage.status().commError;
    stage.moveAbsolute({{"X", 2.0}, {"Y", -1.0}});
    ASSERT_TRUE(stage.waitInPosition(in(10.0)));
    EXPECT_EQ(peer.positionSteps(0), 200);
    EXPECT_NEAR(stage.status().axes[1].position, -1.0, 1e-9);
    EXPECT_EQ(stage.statistics().pollFailures, 0u);
}

TEST(IndependentPeer, SlowAnswersWithinTheTimeoutAreTransparent) {
    PeerRig r(1, 1, 0.5);  // response timeout 0.5 s
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    const auto req0 = r.peer.requests();
    r.peer.delayNext(0, 350, 6);  // the next 6 answers after 0.35 s (70 % of the timeout)
    r.moveAndWait("X", 4.0);
    ASSERT_TRUE(r.peer.waitUntil([&] { return r.peer.requests() >= req0 + 8; }, 10.0));
    EXPECT_EQ(r.peer.positionSteps(0), 400);
    EXPECT_EQ(r.stage->statistics().reconnects, 0u);
    EXPECT_EQ(r.stage->statistics().pollFailures, 0u);
    EXPECT_EQ(r.peer.channel(0).movesStarted, 1);
}

TEST(IndependentPeer, LateMoveAnswerIsRecognisedByTheMoveIdAndNeverResent) {
    PeerRig r;
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    r.peer.delayNext(0x10, 400);  // beyond the 0.25 s timeout: the answer is lost
    r.moveAndWait("Y", -5.0);
    EXPECT_EQ(r.peer.positionSteps(1), -500);
    EXPECT_EQ(r.peer.channel(1).movesStarted, 1);
    EXPECT_GE(r.stage->statistics().reconnects, 1u);
}

TEST(IndependentPeer, ExceptionAnswersNameAxisRegisterAndCode) {
    PeerRig r;
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    // Illegal data address on the move block of Y (0x0100 + 16).
    r.peer.exceptionNext(0x10, 0x0110, 0x02);
    const std::string m = messageOf([&] { r.stage->moveAbsolute({{"Y", 5.0}}); });
    EXPECT_NE(m.find("axis Y"), std::string::npos) << m;
    EXPECT_NE(m.find("slave 1"), std::string::npos) << m;
    EXPECT_NE(m.find("0x0110"), std::string::npos) << m;
    EXPECT_NE(m.find("0x02 ILLEGAL DATA ADDRESS"), std::string::npos) << m;
    EXPECT_EQ(r.peer.channel(1).movesStarted, 0);
    // The stage keeps working after the refusal.
    r.moveAndWait("Y", 5.0);
    EXPECT_EQ(r.peer.positionSteps(1), 500);
}

TEST(IndependentPeer, SlaveBusyIsRetriedAndExecutedOnce) {
    // Exception 0x06 SLAVE DEVICE BUSY: the server did not execute the request and asks the
    // client to send it again later (Modbus application protocol 1.1b3, section 7). A move
    // refused as busy is therefore safe to repeat.
    PeerRig r;
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    r.peer.exceptionNext(0x10, 0x0100, 0x06, 2);
    r.moveAndWait("X", 8.0);
    EXPECT_EQ(r.peer.positionSteps(0), 800);
    EXPECT_EQ(r.peer.channel(0).movesStarted, 1);
    // A poll answered "busy" is retried too: no failed poll, no disconnect.
    const auto failures0 = r.stage->statistics().pollFailures;
    const auto req0 = r.peer.requests();
    r.peer.exceptionNext(0x03, -1, 0x06, 2);
    ASSERT_TRUE(r.peer.waitUntil([&] { return r.peer.requests() >= req0 + 6; }, 10.0));
    EXPECT_EQ(r.stage->statistics().pollFailures, failures0);
    EXPECT_TRUE(r.stage->status().connected);
    // Busy for longer than the retries: a clear error naming axis, register and the code.
    r.peer.exceptionNext(0x10, 0x0100, 0x06, 100);
    const std::string m = messageOf([&] { r.stage->moveAbsolute({{"X", 9.0}}); });
    EXPECT_NE(m.find("axis X"), std::string::npos) << m;
    EXPECT_NE(m.find("0x0100"), std::string::npos) << m;
    EXPECT_NE(m.find("0x06 SLAVE DEVICE BUSY"), std::string::npos) << m;
    EXPECT_EQ(r.peer.channel(0).movesStarted, 1);
}

TEST(IndependentPeer, WrongTransactionIdIsNeverTakenAsTheAnswer) {
    PeerRig r;
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    const auto req0 = r.peer.requests();
    r.peer.wrongTransactionIdNext(0x03);  // a poll
    ASSERT_TRUE(r.peer.waitUntil([&] { return r.peer.requests() >= req0 + 5; }, 10.0));
    EXPECT_TRUE(r.stage->status().connected);
    // On a move: the answer does not count, the move id proves the move ran, not re-sent.
    r.peer.wrongTransactionIdNext(0x10);
    r.moveAndWait("X", 6.0);
    EXPECT_EQ(r.peer.positionSteps(0), 600);
    EXPECT_EQ(r.peer.channel(0).movesStarted, 1);
}

TEST(IndependentPeer, ConnectionClosedAfterAMoveIsReconnectedWithoutRepeatingIt) {
    PeerRig r;
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    r.peer.closeOnNext(0x10);
    r.moveAndWait("Y", 2.0);
    EXPECT_EQ(r.peer.positionSteps(1), 200);
    EXPECT_EQ(r.peer.channel(1).movesStarted, 1);
    EXPECT_GE(r.peer.connections(), 2u);
    // A poll cut off: transparent.
    r.peer.closeOnNext(0x03);
    const auto c0 = r.peer.connections();
    ASSERT_TRUE(r.peer.waitUntil([&] { return r.peer.connections() > c0 && r.stage->status().connected; }, 10.0));
    r.moveAndWait("Y", 1.0);
    EXPECT_EQ(r.peer.positionSteps(1), 100);
}

TEST(IndependentPeer, PeerGoneGivesAClearErrorAndTheStageRecoversWhenItIsBack) {
    PeerRig r;
    ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
    r.peer.refuseConnections(true);
    ASSERT_TRUE(r.peer.waitUntil([&] { return !r.stage->status().connected; }, 10.0));
    const std::string err = r.stage->status().commError;
    EXPECT_NE(err.find("read holding registers"), std::string::npos) << err;
    EXPECT_NE(err.find("slave 1"), std::string::npos) << err;
    const std::string m = messageOf([&] { r.stage->moveAbsolute({{"X", 1.0}}); });
    EXPECT_NE(m.find("no move sent"), std::string::npos) << m;
    EXPECT_EQ(r.peer.channel(0).movesStarted, 0);
    r.peer.refuseConnections(false);
    ASSERT_TRUE(r.stage->waitConnected(in(10.0)));
    r.moveAndWait("X", 1.0);
    EXPECT_EQ(r.peer.positionSteps(0), 100);
}

TEST(IndependentPeer, AnotherUnitIdWorksWhenConfiguredAndIsNamedWhenNot) {
    {
        PeerRig r(17, 17);
        ASSERT_TRUE(r.stage->waitConnected(in(5.0)));
        r.moveAndWait("X", 3.0);
        EXPECT_EQ(r.peer.positionSteps(0), 300);
    }
    PeerRig r(17, 1);  // the PLC answers unit 17 only; the stage asks unit 1
    EXPECT_FALSE(r.stage->waitConnected(in(1.0)));
    const std::string err = r.stage->status().commError;
    EXPECT_NE(err.find("slave 1"), std::string::npos) << err;
    EXPECT_NE(err.find("0x0B GATEWAY TARGET DEVICE FAILED TO RESPOND"), std::string::npos) << err;
}

TEST(IndependentPeer, StageConfigurationFileWithUnitIdDrivesThePeer) {
    IndependentModbusPeer peer(5);
    const fs::path dir = fs::path(testing::TempDir()) / "qs_peer_cfg";
    fs::create_directories(dir);
    const fs::path cfg = dir / "stage.json";
    std::ofstream(cfg) << R"({"transport": {"kind": "tcp", "host": "127.0.0.1", "port": )" << peer.port()
                       << R"(, "responseTimeoutS": 0.25},
 "profile": "generic.json",
 "axes": [{"name": "X", "kind": "linear", "stepsPerUnit": 100, "softMin": -100, "softMax": 100, "maxSpeed": 400, "maxAccel": 8000, "slave": 5, "channel": 0},
          {"name": "Y", "kind": "linear", "stepsPerUnit": 100, "softMin": -100, "softMax": 100, "maxSpeed": 400, "maxAccel": 8000, "slave": 5, "channel": 1}]})";
    hw::ModbusStage stage(hw::loadModbusStageConfig(cfg.string(), std::string(QS_RESOURCES_DIR) + "/devices"));
    ASSERT_TRUE(stage.waitConnected(in(5.0)));
    stage.moveAbsolute({{"Y", -20.0}});
    ASSERT_TRUE(stage.waitInPosition(in(10.0)));
    EXPECT_EQ(peer.positionSteps(1), -2000);
}

// ---------------------------------------------------------------- a scan session on the peer

namespace {

/// A scan rig: ModbusStage on the peer, one simulated sensor looking at a sphere (r 50 mm) on
/// the stage, seeing the stage where the PEER has it (the truth), and a coarse plan.
struct ScanRig {
    explicit ScanRig(IndependentModbusPeer& p) : peer(p) {
        hw::ModbusStageConfig c = peerConfig(peer.port());
        for (auto& a : c.axes)
            if (a.kind == AxisKind::Linear) a.softMin = -400.0, a.softMax = 400.0;
        axes = c.axes;
        stage = std::make_shared<hw::ModbusStage>(c);
        scene = std::make_shared<Scene>();
        scene->add("sphere r50", std::make_shared<SphereShape>(50.0));
        hw::SimSensorConfig sc = hw::SimSensorConfig::standard(0);
        sc.mode = hw::SimOutputMode::Profiles;
        sc.pixelNoisePx = 0.0;
        sensor = std::make_shared<hw::SimulatedLineSensor>(scene, sc);
        IndependentModbusPeer* pp = &peer;
        const std::vector<StageAxisConfig> ax = axes;
        sensor->setTimedPoseSource([pp, ax] {
            hw::SimulatedLineSensor::TimedPose tp;
            tp.pose.xMm = ax[0].fromSteps(pp->positionSteps(0));
            tp.pose.yMm = ax[1].fromSteps(pp->positionSteps(1));
            tp.pose.aDeg = ax[2].fromSteps(pp->positionSteps(2));
            tp.validAtS = std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
            return tp;
        });
        kinematics = sc.truth.stage;
        const double lx = sensor->geometry().laserOrigin.x();
        PlanGeneratorParams g;
        g.rotations = 1;
        g.rotationStepDeg = 0.0;
        g.sweepAxis = "X";
        g.startMm = std::floor(lx - 52.0);
        g.endMm = std::ceil(lx + 52.0);
        g.stepMm = 2.0;
        g.sensors = {0};
        plan = generateScanPlan(g);
    }
    ~ScanRig() { sensor->stop(); }
    SessionDevices devices() const {
        SessionDevices d;
        d.stage = stage;
        d.sensors = {sensor};
        d.kinematics = kinematics;
        return d;
    }
    IndependentModbusPeer& peer;
    std::vector<StageAxisConfig> axes;
    std::shared_ptr<hw::ModbusStage> stage;
    std::shared_ptr<Scene> scene;
    std::shared_ptr<hw::SimulatedLineSensor> sensor;
    StageKinematics kinematics;
    ScanPlan plan;
};

std::string freshDir(const std::string& name) {
    const fs::path p = fs::path(testing::TempDir()) / ("qs_peer_" + name);
    fs::remove_all(p);
    return p.string();
}

/// Every capture 0..n-1 of the journal's only pass, once each, and whether all lie on the sphere.
void expectEveryLineOnce(const std::string& journal, std::size_t n) {
    const QscanReadResult j = readQscan(journal);
    ASSERT_EQ(j.passes.size(), 1u);
    ASSERT_EQ(j.passes[0].lines.size(), n);
    std::size_t onSphere = 0, points = 0;
    for (std::size_t i = 0; i < n; ++i) {
        EXPECT_EQ(j.passes[0].lines[i].id, std::int64_t(i));
        for (const auto& p : j.passes[0].lines[i].points) {
            if (!p.allFinite()) continue;
            ++points;
            if (std::abs(p.cast<double>().norm() - 50.0) < 0.05) ++onSphere;
        }
    }
    EXPECT_GT(points, 1000u);
    EXPECT_EQ(onSphere, points);  // poses from the peer's positions: every point on the sphere
}

}  // namespace

TEST(IndependentPeerScan, ShortScanCompletesAndAConnectionCutMidScanIsTransparent) {
    IndependentModbusPeer peer;
    ScanRig rig(peer);
    SessionParams sp;
    sp.outputDir = freshDir("cut");
    ScanSession session(rig.plan, rig.devices(), sp);
    // The 12th move is executed, then the PLC closes the connection without answering.
    peer.closeOnNext(0x10, 11);
    session.start();
    ASSERT_TRUE(session.waitFinished(in(120)));
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    EXPECT_GE(peer.connections(), 2u);
    const std::size_t n = std::size_t(rig.plan.passes[0].captureCount());
    expectEveryLineOnce(session.journalPath(), n);
    EXPECT_EQ(session.meshes()[0].grid.rows(), int(n));
}

TEST(IndependentPeerScan, PeerGoneMidScanKeepsEveryRecordedLineAndResumeCompletes) {
    const std::string dir = freshDir("gone");
    std::size_t recorded = 0;
    ScanPlan plan;
    {
        IndependentModbusPeer peer;
        ScanRig rig(peer);
        plan = rig.plan;
        SessionParams sp;
        sp.outputDir = dir;
        sp.maxRecoveryAttempts = 2;
        sp.recoveryBackoffS = 0.01;
        ScanSession session(rig.plan, rig.devices(), sp);
        session.start();
        ASSERT_TRUE(peer.waitUntil([&] { return peer.channel(0).movesStarted >= 12; }, 60.0));
        peer.refuseConnections(true);  // switched off for good
        ASSERT_TRUE(session.waitFinished(in(60)));
        ASSERT_EQ(session.state(), SessionState::Faulted);
        const std::string reason = session.transitions().back().reason;
        EXPECT_NE(reason.find("slave 1"), std::string::npos) << reason;
        recorded = readQscan(session.journalPath()).scanlineCount();
        EXPECT_GE(recorded, 10u);
        EXPECT_EQ(recorded, session.progress().scanlinesDone);
        ASSERT_LT(recorded, std::size_t(plan.passes[0].captureCount()));
    }
    // The PLC is back (a new one, unhomed, position 0); a restarted program resumes.
    IndependentModbusPeer peer;
    ScanRig rig(peer);
    SessionParams sp;
    sp.outputDir = dir;
    sp.resume = true;
    ScanSession session(readSessionPlan(dir), rig.devices(), sp);
    EXPECT_EQ(session.recoveredScanlines(), recorded);
    session.start();
    ASSERT_TRUE(session.waitFinished(in(120)));
    ASSERT_EQ(session.state(), SessionState::Completed) << session.transitions().back().reason;
    expectEveryLineOnce(session.journalPath(), std::size_t(plan.passes[0].captureCount()));
}

TEST(IndependentPeer, RtuOverAPseudoTerminalMovesAndNamesAnAbsentUnit) {
    IndependentModbusPeer peer(7);
    const std::string tty = peer.serveRtuOnPty();
    ASSERT_FALSE(tty.empty()) << "openpty failed";
    hw::ModbusStageConfig c = peerConfig(0, 7);
    c.transport.kind = hw::ModbusTransport::Kind::Rtu;
    c.transport.device = tty;
    {
        hw::ModbusStage stage(c);
        ASSERT_TRUE(stage.waitConnected(in(5.0)));
        stage.moveAbsolute({{"X", -3.21}, {"A", 270.0}});
        ASSERT_TRUE(stage.waitInPosition(in(10.0)));
        EXPECT_EQ(peer.positionSteps(0), -321);
        EXPECT_EQ(peer.positionSteps(2), 27000);
        stage.setOutput("laser", true);
        EXPECT_TRUE(peer.coil(0));
        EXPECT_EQ(stage.statistics().pollFailures, 0u);
    }
    // Unit 8 is not on the line: no answer, a timeout that names the slave and the register.
    c.bindings = {{8, 0}, {8, 1}, {8, 2}};
    hw::ModbusStage absent(c);
    ASSERT_TRUE(peer.waitUntil([&] { return !absent.status().commError.empty(); }, 20.0));
    EXPECT_FALSE(absent.status().connected);
    const std::string err = absent.status().commError;
    EXPECT_NE(err.find("slave 8"), std::string::npos) << err;
    EXPECT_NE(err.find("read holding registers (FC 0x03) at register 0x0000"), std::string::npos) << err;
}

// ---------------------------------------------------------------- quadscan-cli scan --devices
#ifdef QS_CLI_PATH

TEST(IndependentPeerCli, ScanWithDevicesJsonThenPeerGoneThenResume) {
    // DEVICES.json: the stage is the independent peer (generic profile, unit id 3), the sensor a
    // replay of recorded frames (dark frames: no laser line, empty profiles, so the stage and
    // the journal are what is tested here).
    IndependentModbusPeer peer(3);
    const fs::path dir = fs::path(testing::TempDir()) / "qs_peer_cli";
    fs::remove_all(dir);
    fs::create_directories(dir / "frames");
    const hw::SensorCalibration cal = hw::SimSensorConfig::standard(0).truth;
    cal.save((dir / "sensor0.json").string());
    for (int k = 0; k < 2; ++k) {
        std::ofstream f(dir / "frames" / ("frame" + std::to_string(k) + ".pgm"), std::ios::binary);
        f << "P5\n" << cal.intrinsics.widthPx << " " << cal.intrinsics.heightPx << "\n255\n";
        f << std::string(std::size_t(cal.intrinsics.widthPx) * std::size_t(cal.intrinsics.heightPx), char(3 + k));
    }
    std::ofstream(dir / "stage.json") << R"({"transport": {"kind": "tcp", "host": "127.0.0.1", "port": )" << peer.port()
                                      << R"(, "responseTimeoutS": 0.25}, "profile": "generic.json", "maxRetries": 1,
 "axes": [{"name": "X", "kind": "linear", "stepsPerUnit": 100, "softMin": -200, "softMax": 200, "maxSpeed": 400, "maxAccel": 8000, "slave": 3, "channel": 0},
          {"name": "Y", "kind": "linear", "stepsPerUnit": 100, "softMin": -200, "softMax": 200, "maxSpeed": 400, "maxAccel": 8000, "slave": 3, "channel": 1},
          {"name": "A", "kind": "rotary", "wrap": true, "stepsPerUnit": 100, "maxSpeed": 720, "maxAccel": 7200, "slave": 3, "channel": 2}]})";
    std::ofstream(dir / "devices.json") << R"({"format": "quadscan devices", "version": 1, "stage": {"config": "stage.json"},
 "sensors": [{"kind": "replay", "path": "frames", "frame_period_s": 0.02, "loop": true, "calibration": "sensor0.json"}]})";
    std::ofstream(dir / "plan.json") << R"({"format": "quadscan scan plan", "version": 1, "name": "peer", "passes": [{"name": "p0",
 "rotation_deg": 0, "sweep_axis": "X", "start_mm": 0, "end_mm": 20, "mode": "step_and_shoot", "step_mm": 2, "sensors": [0]}]})";
    const std::string devices = (dir / "devices.json").string();

    // A short scan: 11 captures, each move exactly once at the planned position.
    const test::CliRun ok = test::runCli("scan --devices " + devices + " --plan " + (dir / "plan.json").string() + " --out " +
                                         (dir / "s1").string());
    ASSERT_EQ(ok.exitCode, 0) << ok.err;
    EXPECT_EQ(readQscan((dir / "s1" / "journal.qscan").string()).scanlineCount(), 11u);
    EXPECT_EQ(peer.positionSteps(0), 2000);
    EXPECT_TRUE(peer.channel(0).homed);

    // The peer answers its 6th move of the next scan and is gone: the scan faults naming the
    // device, the journal keeps every line recorded before, resume continues from there.
    peer.goneAfterMoves(6);
    const test::CliRun gone = test::runCli("scan --devices " + devices + " --plan " + (dir / "plan.json").string() +
                                           " --out " + (dir / "s2").string());
    EXPECT_EQ(gone.exitCode, 1) << gone.err;
    EXPECT_NE(gone.err.find("faulted"), std::string::npos) << gone.err;
    EXPECT_NE(gone.err.find("(slave 3): read holding registers (FC 0x03) at register 0x0000"), std::string::npos) << gone.err;
    const std::size_t recorded = readQscan((dir / "s2" / "journal.qscan").string()).scanlineCount();
    EXPECT_GE(recorded, 4u);
    EXPECT_LE(recorded, 6u);
    peer.refuseConnections(false);
    const test::CliRun resumed = test::runCli("resume " + (dir / "s2").string() + " --devices " + devices);
    ASSERT_EQ(resumed.exitCode, 0) << resumed.err;
    EXPECT_NE(resumed.err.find("recovered " + std::to_string(recorded) + " scanlines"), std::string::npos) << resumed.err;
    const QscanReadResult j = readQscan((dir / "s2" / "journal.qscan").string());
    ASSERT_EQ(j.passes.size(), 1u);
    ASSERT_EQ(j.passes[0].lines.size(), 11u);
    for (std::size_t i = 0; i < 11; ++i) EXPECT_EQ(j.passes[0].lines[i].id, std::int64_t(i));
}
#endif  // QS_CLI_PATH
